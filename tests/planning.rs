//! Plans over slices and stacks: found plans re-checked step by step, the
//! reasons of missing ones, stacks of one layer and of a full turn, and
//! the branch changes the plans use.

use hyrecro::feasibility::assess_in;
use hyrecro::kinematics::wrap_angle;
use hyrecro::planning::{self, Plan, PlanOptions, PlanOutcome, PlanRequest, StepKind, Target};
use hyrecro::workspace::Sweep;
use hyrecro::{Branch, InverseKinematics, Posture, Robot, Scene, Workspace, compute, forward};
use nalgebra::Vector3;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// The continuity bound of the default 0.5 cm step: 10° and 1 cm.
const ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;
const PSI: f64 = 1.0;

fn workspace(example: u8, nx: usize, ny: usize, sweep: Option<Sweep>) -> (Scene, Workspace) {
    let mut scene = Scene::example(example).unwrap();
    scene.slice.grid.axes[0].n = nx;
    scene.slice.grid.axes[1].n = ny;
    scene.slice = scene.slice.with_sweep(sweep);
    let ws = compute(&Robot::default(), &scene.slice, &scene.options()).unwrap();
    (scene, ws)
}

fn scene_file(path: &str) -> Result<Scene, hyrecro::Error> {
    Scene::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path.trim_start_matches('/')),
    )
}

fn plan(ws: &Workspace, from: Target, to: Target, branch: Option<Branch>) -> Plan {
    let request = PlanRequest::new(ws, from, to, branch, 0.5, "").unwrap();
    planning::plan(&Robot::default(), ws, &request, &PlanOptions::default()).unwrap()
}

fn at(p: Vector3<f64>, gamma_deg: Option<f64>) -> Target {
    Target {
        position: p,
        gamma_deg,
    }
}

/// Max-norm over (φ1B, αB, ψB) against the bound, recomputed from the
/// postures.
fn decision_jump(a: &Posture, b: &Posture) -> f64 {
    let alpha = |q: &Posture| q.phi1_b + q.phi2_b;
    (wrap_angle(a.phi1_b - b.phi1_b).abs() / ANGLE)
        .max(wrap_angle(alpha(a) - alpha(b)).abs() / ANGLE)
        .max((a.psi_b - b.psi_b).abs() / PSI)
}

/// Max-norm over every joint against the bound.
fn joint_jump(a: &Posture, b: &Posture) -> f64 {
    let angles = [
        a.phi1_a - b.phi1_a,
        a.phi2_a - b.phi2_a,
        a.theta_a - b.theta_a,
        a.phi1_b - b.phi1_b,
        a.phi2_b - b.phi2_b,
        a.theta_b - b.theta_b,
    ];
    let angle = angles
        .iter()
        .map(|d| wrap_angle(*d).abs())
        .fold(0.0, f64::max);
    (angle / ANGLE).max((a.psi_a - b.psi_a).abs().max((a.psi_b - b.psi_b).abs()) / PSI)
}

/// Every step of a found plan: FK(posture) is the step's pose, the
/// posture keeps the limits and meets neither itself nor the structure,
/// lies on the step's branch, and is within the bound of the previous one.
fn check_plan(ws: &Workspace, plan: &Plan, goal: &Vector3<f64>) {
    let robot = Robot::default();
    assert!(plan.is_found(), "{:?}", plan.outcome);
    for (k, s) in plan.steps.iter().enumerate() {
        let pose = forward(&robot, &s.posture);
        assert!(
            (pose.translation.vector - s.position).norm() < 1e-9,
            "step {k}: FK position"
        );
        assert!(
            (pose.rotation.matrix() - s.rotation.matrix()).abs().max() < 1e-9,
            "step {k}: FK rotation"
        );
        assert!(s.posture.check_limits(&robot).is_ok(), "step {k}: limits");
        assert!(
            assess_in(&robot, &s.posture, &ws.structure).is_feasible(),
            "step {k}: interference"
        );
        // A posture with cos θA = 0 is on both branches of a pair.
        if s.posture.theta_a.cos().abs() > 1e-9 {
            assert_eq!(
                Branch::of_posture(&s.posture, ws.case),
                s.branch,
                "step {k}"
            );
        }
        if k > 0 {
            let prev = &plan.steps[k - 1];
            // Every joint, whatever the step (the follower bounds only the
            // decision variables; a plan bounds all eight coordinates).
            if s.kind == StepKind::BranchChange {
                assert!((s.position - prev.position).norm() < 1e-12);
            } else {
                assert_eq!(s.branch, prev.branch, "step {k}: branch kept");
                assert!(decision_jump(&prev.posture, &s.posture) <= 1.0 + 1e-9);
            }
            let jump = joint_jump(&prev.posture, &s.posture);
            assert!(jump <= 1.0 + 1e-9, "step {k} jumps {jump}");
            assert!(
                (s.position - prev.position).norm() <= 0.5 + 1e-9,
                "step {k}: step length"
            );
        }
    }
    let last = plan.steps.last().unwrap();
    assert!((last.position - goal).norm() < 1e-9, "ends at the goal");
}

/// Interior nodes (reachable, not boundary) of the largest component of
/// branch `b`.
fn interior(ws: &Workspace, b: usize) -> Vec<usize> {
    let bw = &ws.branches[b];
    bw.reachable
        .iter()
        .filter(|&i| bw.component(i) == Some(1) && !bw.boundary.contains(i))
        .collect()
}

fn random_pairs_are_found(example: u8) {
    let (_, ws) = workspace(example, 81, 51, None);
    let mut rng = SmallRng::seed_from_u64(7);
    for pair in 0..50 {
        let b = pair % ws.branches.len();
        let nodes = interior(&ws, b);
        let (i, j) = (
            nodes[rng.random_range(0..nodes.len())],
            nodes[rng.random_range(0..nodes.len())],
        );
        let (p, q) = (ws.slice.grid.position(i), ws.slice.grid.position(j));
        let plan = plan(&ws, at(p, None), at(q, None), Some(ws.branches[b].branch));
        check_plan(&ws, &plan, &q);
    }
}

#[test]
fn fifty_random_pairs_in_one_component_are_found_on_example_1() {
    random_pairs_are_found(1);
}

#[test]
fn fifty_random_pairs_in_one_component_are_found_on_example_2() {
    random_pairs_are_found(2);
}

#[test]
fn goals_on_the_other_branch_of_example_1_have_no_path_and_say_why() {
    let (_, ws) = workspace(1, 81, 51, None);
    assert!(
        ws.branch_changes.is_empty(),
        "the plane has no branch change"
    );
    let only = |b: usize| -> Vec<usize> {
        let other = &ws.branches[1 - b].reachable;
        interior(&ws, b)
            .into_iter()
            .filter(|&i| !other.contains(i))
            .collect()
    };
    let (right, left) = (only(0), only(1));
    let mut rng = SmallRng::seed_from_u64(3);
    for _ in 0..10 {
        let i = right[rng.random_range(0..right.len())];
        let j = left[rng.random_range(0..left.len())];
        let plan = plan(
            &ws,
            at(ws.slice.grid.position(i), None),
            at(ws.slice.grid.position(j), None),
            Some(Branch::CASE2[0]),
        );
        let PlanOutcome::NoPath { reason } = &plan.outcome else {
            panic!("found a plan across the branches of a plane");
        };
        // The grid has no route (the typed reason), in words.
        assert!(
            matches!(reason, hyrecro::planning::NoPlan::NoRoute(_)),
            "{reason:?}"
        );
        let reason = reason.to_string();
        assert!(reason.contains("only on other branches"), "{reason}");
        assert!(reason.contains("no branch change"), "{reason}");
        assert!(
            reason.contains("sigma2=-1") && reason.contains("nodes"),
            "{reason}"
        );
        assert!(plan.steps.is_empty());
    }
}

#[test]
fn a_one_layer_stack_gives_the_slices_answer() {
    let (_, slice) = workspace(1, 61, 41, None);
    let sweep = Sweep::new(Vector3::z(), 0.0, 10.0, 1, "sweep").unwrap();
    let (_, stack) = workspace(1, 61, 41, Some(sweep));
    for (a, b) in slice.branches.iter().zip(&stack.branches) {
        assert_eq!(a.reachable, b.reachable);
        assert_eq!(a.barrier, b.barrier);
    }
    let (p, q) = (Vector3::new(40.0, 20.0, 0.0), Vector3::new(10.0, 35.0, 0.0));
    let on_slice = plan(&slice, at(p, None), at(q, None), Some(Branch::CASE2[0]));
    let on_stack = plan(
        &stack,
        at(p, Some(0.0)),
        at(q, Some(0.0)),
        Some(Branch::CASE2[0]),
    );
    check_plan(&stack, &on_stack, &q);
    assert_eq!(on_slice.route, on_stack.route);
    assert_eq!(on_slice.steps.len(), on_stack.steps.len());
    assert!((on_slice.length_cm() - on_stack.length_cm()).abs() < 1e-9);
    // Across the branches: the same reason.
    let r = Vector3::new(-40.0, 20.0, 0.0);
    let a = plan(&slice, at(p, None), at(r, None), Some(Branch::CASE2[0]));
    let b = plan(&stack, at(p, None), at(r, None), Some(Branch::CASE2[0]));
    assert!(matches!(a.outcome, PlanOutcome::NoPath { .. }));
    assert_eq!(a.outcome, b.outcome);
}

#[test]
fn a_full_turn_wraps_round_180_degrees() {
    let sweep = Sweep::new(Vector3::z(), -180.0, 180.0, 36, "sweep").unwrap();
    let (_, ws) = workspace(1, 41, 26, Some(sweep));
    let grid = ws.slice.grid;
    // Layers of γ = 170°, −180° and −170°: 35, 0, 1.
    let layers = [35usize, 0, 1];
    let bw = &ws.branches[0];
    let node = (0..grid.layer_len())
        .find(|&i| {
            layers.iter().all(|&k| {
                let n = i + k * grid.layer_len();
                bw.reachable.contains(n) && !bw.boundary.contains(n)
            })
        })
        .expect("a node reachable through ±180°");
    let p = grid.position(node);
    let plan = plan(
        &ws,
        at(p, Some(-170.0)),
        at(p, Some(170.0)),
        Some(bw.branch),
    );
    check_plan(&ws, &plan, &p);
    assert!(
        plan.rotation_deg() < 40.0,
        "the short way round: {}°",
        plan.rotation_deg()
    );
    let crosses = plan
        .steps
        .windows(2)
        .any(|w| (w[1].gamma_deg - w[0].gamma_deg).abs() > 300.0 || w[1].gamma_deg.abs() >= 179.9);
    assert!(crosses, "the route passes γ = ±180°");
    for s in &plan.steps {
        assert!(
            (-180.0..180.0).contains(&s.gamma_deg),
            "γ = {} in [−180°, 180°)",
            s.gamma_deg
        );
    }
}

/// Each branch change: both postures solve the node's pose on their
/// branch, keep the limits, meet nothing, and lie within the bound.
fn check_branch_changes(ws: &Workspace) -> usize {
    let robot = Robot::default();
    for c in &ws.branch_changes {
        let pose = ws.pose(c.node);
        let ik = InverseKinematics::new(&robot, &pose);
        let [qa, qb] = c
            .branches
            .map(|b| ik.branch(ws.branches[b].branch).solve(&c.decision).unwrap());
        for (q, b) in [(qa, c.branches[0]), (qb, c.branches[1])] {
            let fk = forward(&robot, &q);
            assert!((fk.translation.vector - pose.translation.vector).norm() < 1e-9);
            assert!((fk.rotation.matrix() - pose.rotation.matrix()).abs().max() < 1e-9);
            assert!(q.check_limits(&robot).is_ok());
            assert!(assess_in(&robot, &q, &ws.structure).is_feasible());
            if q.theta_a.cos().abs() > 1e-9 {
                assert_eq!(Branch::of_posture(&q, ws.case), ws.branches[b].branch);
            }
        }
        assert!(joint_jump(&qa, &qb) <= 1.0 + 1e-9);
    }
    ws.branch_changes.len()
}

#[test]
fn branch_changes_are_valid_on_both_branches_and_within_the_bound() {
    let lift = scene_file("/assets/scenes/example1_lift.toml").unwrap();
    let mut slice = lift.slice.clone();
    slice.grid.axes[0].n = 41;
    slice.grid.axes[1].n = 26;
    slice.grid.axes[2].n = 9;
    let ws = compute(&Robot::default(), &slice, &lift.options()).unwrap();
    let n = check_branch_changes(&ws);
    assert!(
        n > 100,
        "the layers p_z = ±t are full of branch changes: {n}"
    );
    for c in &ws.branch_changes {
        let z = ws.slice.grid.position(c.node).z;
        assert!((z.abs() - 15.6).abs() < 1e-9, "only at p_z = ±t: {z}");
    }
    let sweep = scene_file("/assets/scenes/perpendicular_sweep_x.toml").unwrap();
    let mut slice = sweep.slice.clone();
    slice.grid.axes[0].n = 41;
    slice.grid.axes[1].n = 33;
    let ws = compute(&Robot::default(), &slice, &sweep.options()).unwrap();
    assert!(check_branch_changes(&ws) > 100);
}

#[test]
fn the_lifted_example_1_plans_through_a_branch_change() {
    let lift = scene_file("/assets/scenes/example1_lift.toml").unwrap();
    let ws = compute(&Robot::default(), &lift.slice, &lift.options()).unwrap();
    let spec = lift.plan.unwrap();
    let plan = plan(&ws, spec.from, spec.to, spec.branch);
    check_plan(&ws, &plan, &spec.to.position);
    assert!(plan.branch_changes() >= 1);
    assert_eq!(plan.steps[0].branch.sigma2(), 1);
    assert_eq!(plan.steps.last().unwrap().branch.sigma2(), -1);
}

#[test]
fn gamma_on_a_plain_slice_is_refused_naming_the_field() {
    let (_, ws) = workspace(1, 21, 21, None);
    let p = Vector3::new(40.0, 20.0, 0.0);
    let err = PlanRequest::new(&ws, at(p, Some(10.0)), at(p, None), None, 0.5, "--").unwrap_err();
    assert!(err.to_string().contains("--from"), "{err}");
    let err = PlanRequest::new(&ws, at(p, None), at(p, None), None, 0.0, "--").unwrap_err();
    assert!(err.to_string().contains("--step"), "{err}");
}

/// On `perpendicular_sweep_x`, turning foot B from γ = 125° to 60° at
/// nearly one position needs the hip to flip (σ2 = +1 → −1) somewhere off
/// the grid's branch changes: the joint-space search over both sheets of
/// σ1 = +1 finds it (before, every route the grid offered blocked), and
/// the plan passes the step-by-step check; its branch change is at one
/// pose, between postures with θA within the bound of ±90°.
#[test]
fn a_stack_plan_flips_the_hip_where_the_grid_has_no_branch_change() {
    let scene = scene_file("/assets/scenes/perpendicular_sweep_x.toml").unwrap();
    let ws = compute(&Robot::default(), &scene.slice, &scene.options()).unwrap();
    let from = at(Vector3::new(24.70, 39.02, -40.0), Some(125.0));
    let to = Vector3::new(25.40, 37.01, -40.0);
    let plan = plan(&ws, from, at(to, Some(60.0)), None);
    check_plan(&ws, &plan, &to);
    assert_eq!(plan.steps[0].branch.sigma2(), 1);
    assert_eq!(plan.steps.last().unwrap().branch.sigma2(), -1);
    let flips: Vec<&planning::PlanStep> = plan
        .steps
        .iter()
        .filter(|s| s.kind == StepKind::BranchChange)
        .collect();
    assert!(!flips.is_empty());
    for s in flips {
        let off = (s.posture.theta_a.abs() - std::f64::consts::FRAC_PI_2).abs();
        assert!(off <= ANGLE / 2.0, "θA {:.3}° off ±90°", off.to_degrees());
    }
    let last = plan.steps.last().unwrap();
    assert!((last.gamma_deg - 60.0).abs() < 1e-9);
}
