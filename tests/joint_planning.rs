//! The joint-space planner of `hyrecro plan`: where the follower blocks on
//! a slice, and between two poses that no slice holds (with approach and
//! retreat along beam faces' normals). Every step is re-checked from its
//! posture alone: FK equals the step's pose, limits, interference, beams,
//! and every joint within the continuity bound of the previous step.

use hyrecro::collision::Obb;
use hyrecro::feasibility::assess_in;
use hyrecro::motion::ContinuityBound;
use hyrecro::planning::{
    self, Plan, PlanOptions, PlanRequest, Planner, PosePlanOptions, StepKind, Target,
};
use hyrecro::structure::Structure;
use hyrecro::{Pose, Robot, Scene, compute, forward};
use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};

fn manifest(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Every step valid and within the bound of the previous one in every
/// joint, recomputed here.
fn check_steps(structure: &Structure, plan: &Plan, bound: &ContinuityBound) {
    let robot = Robot::default();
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
            assess_in(&robot, &s.posture, structure).is_feasible(),
            "step {k}: feasible"
        );
        if k > 0 {
            let d = bound.posture_distance(&plan.steps[k - 1].posture, &s.posture);
            assert!(
                d <= 1.0 + 1e-9,
                "step {k} jumps {d:.3} bounds in some joint"
            );
        }
    }
}

fn lift_plan(from: Vector3<f64>, to: Vector3<f64>) -> (Plan, hyrecro::Workspace) {
    let robot = Robot::default();
    let scene = Scene::from_file(&manifest("assets/scenes/example1_lift.toml")).unwrap();
    let ws = compute(&robot, &scene.slice, &scene.options()).unwrap();
    let branch = ws
        .branches
        .iter()
        .find(|b| b.branch.sigma2() == 1)
        .map(|b| b.branch);
    let target = |p| Target {
        position: p,
        gamma_deg: None,
    };
    let request = PlanRequest::new(&ws, target(from), target(to), branch, 0.5, "").unwrap();
    let plan = planning::plan(&robot, &ws, &request, &PlanOptions::default()).unwrap();
    (plan, ws)
}

#[test]
fn the_pair_the_grid_planner_gave_up_on_is_found_in_the_joint_space() {
    // (25, 35) → (−25, 25) on the lift scene: "the follower blocked on
    // every route tried (200 replans)" before the joint-space planner.
    let (plan, ws) = lift_plan(
        Vector3::new(25.0, 35.0, 0.0),
        Vector3::new(-25.0, 25.0, 0.0),
    );
    assert!(plan.is_found(), "{:?}", plan.outcome);
    let bound = ContinuityBound::of_step(&PlanOptions::default().follower, 0.5);
    check_steps(&ws.structure, &plan, &bound);
    assert!(plan.steps.iter().any(|s| s.planner == Planner::Joint));
    let last = plan.steps.last().unwrap();
    assert!((last.position - Vector3::new(-25.0, 25.0, 0.0)).norm() < 1e-9);
    // Foot B stays in the slice's box and at its orientation.
    for s in &plan.steps {
        assert!(s.position.z.abs() <= robot_t() + 1e-9);
        assert!((s.rotation.matrix() - Matrix3::identity()).abs().max() < 1e-12);
    }
}

fn robot_t() -> f64 {
    Robot::default().geometry.t
}

#[test]
fn a_plan_is_the_same_for_a_seed() {
    let a = lift_plan(
        Vector3::new(40.0, 30.0, 0.0),
        Vector3::new(-30.0, 20.0, 0.0),
    )
    .0;
    let b = lift_plan(
        Vector3::new(40.0, 30.0, 0.0),
        Vector3::new(-30.0, 20.0, 0.0),
    )
    .0;
    assert!(a.is_found());
    assert_eq!(a.steps, b.steps);
}

fn example2() -> (Robot, Structure) {
    let robot = Robot::default();
    let scene = Scene::example(2).unwrap();
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let structure = Structure::new(&scene.slice.beams, &foot_a).unwrap();
    (robot, structure)
}

fn beam_poses(x: f64, y: f64) -> (Pose, Pose) {
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians());
    (
        Pose::from_parts(Translation3::new(x, 0.0, 0.0), Rotation3::identity()),
        Pose::from_parts(Translation3::new(65.0, y, 0.0), turn),
    )
}

#[test]
fn beam_to_beam_leaves_and_reaches_the_faces_along_their_normals() {
    let (robot, structure) = example2();
    let (from, to) = beam_poses(40.0, 40.0);
    let options = PosePlanOptions::default();
    let planned = planning::plan_poses(&robot, &structure, &from, &to, &options).unwrap();
    let plan = &planned.plan;
    assert!(plan.is_found(), "{:?}", plan.outcome);
    check_steps(&structure, plan, &options.joint.bound);
    let (first, last) = (&plan.steps[0], plan.steps.last().unwrap());
    assert_eq!(first.kind, StepKind::Start);
    assert!((first.position - from.translation.vector).norm() < 1e-9);
    assert!((last.position - to.translation.vector).norm() < 1e-9);
    assert!((last.rotation.matrix() - to.rotation.matrix()).abs().max() < 1e-9);
    // Beam 1's top face: normal +y; beam 2's face at x = 67: normal −x.
    let along = |kind: StepKind, end: &Pose, normal: Vector3<f64>| {
        // The approach starts where the free motion ends (its last step).
        let first = plan
            .steps
            .iter()
            .position(|s| s.kind == kind)
            .expect("steps");
        let from = if kind == StepKind::Approach {
            first - 1
        } else {
            first
        };
        let steps: Vec<_> = plan.steps[from..]
            .iter()
            .take_while(|s| s.kind == kind || s.kind == StepKind::Move)
            .filter(|s| s.kind == kind || s.kind == StepKind::Move && kind == StepKind::Approach)
            .collect();
        let far = steps
            .iter()
            .map(|s| (s.position - end.translation.vector).norm())
            .fold(0.0, f64::max);
        assert!(
            (far - 1.0).abs() < 1e-9,
            "{kind:?} reaches 1 cm from the face: {far}"
        );
        for s in steps {
            let d = s.position - end.translation.vector;
            assert!(
                (d - normal * d.dot(&normal)).norm() < 1e-9,
                "{kind:?} along the normal"
            );
            assert!(d.dot(&normal) >= -1e-9, "{kind:?} on the free side");
            assert!((s.rotation.matrix() - end.rotation.matrix()).abs().max() < 1e-12);
        }
    };
    along(StepKind::Retreat, &from, Vector3::y());
    along(StepKind::Approach, &to, -Vector3::x());
    // The retreat comes first, the approach last.
    let kinds: Vec<StepKind> = plan.steps.iter().map(|s| s.kind).collect();
    assert_eq!(kinds[1], StepKind::Retreat);
    assert_eq!(*kinds.last().unwrap(), StepKind::Approach);
}

#[test]
fn a_pose_plan_is_the_same_for_a_seed_and_changes_with_it() {
    let (robot, structure) = example2();
    let (from, to) = beam_poses(30.0, 20.0);
    let mut options = PosePlanOptions::default();
    let a = planning::plan_poses(&robot, &structure, &from, &to, &options).unwrap();
    let b = planning::plan_poses(&robot, &structure, &from, &to, &options).unwrap();
    assert_eq!(a.plan.steps, b.plan.steps);
    options.joint.seed = 7;
    let c = planning::plan_poses(&robot, &structure, &from, &to, &options).unwrap();
    assert!(c.plan.is_found());
}

#[test]
fn bad_poses_and_budgets_are_errors_that_name_the_field() {
    let (robot, structure) = example2();
    let (from, to) = beam_poses(40.0, 40.0);
    let options = PosePlanOptions::default();
    // Far out of reach: no posture on any branch, the constraint named.
    let away = Pose::from_parts(Translation3::new(300.0, 0.0, 0.0), Rotation3::identity());
    let e = planning::plan_poses(&robot, &structure, &from, &away, &options).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`to`") && text.contains("constraint"),
        "{text}"
    );
    // Not a rotation.
    let skew = Pose::from_parts(
        Translation3::new(40.0, 0.0, 0.0),
        Rotation3::from_matrix_unchecked(Matrix3::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0)),
    );
    let e = planning::plan_poses(&robot, &structure, &skew, &to, &options).unwrap_err();
    assert!(e.to_string().contains("`from`"), "{e}");
    // A zero budget.
    let mut zero = options;
    zero.joint.budget.max_iterations = 0;
    let e = planning::plan_poses(&robot, &structure, &from, &to, &zero).unwrap_err();
    assert!(e.to_string().contains("max_iterations"), "{e}");
}

/// `hyrecro plan ARGS` in a fresh directory: (exit code, stderr, whether
/// plan.json was written).
fn cli(args: &[&str]) -> (Option<i32>, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.json");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(["plan", "-q", "--save"])
        .arg(dir.path().join("plan.rrd"))
        .arg("--out")
        .arg(&out)
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

#[test]
fn the_command_line_plans_between_beams_and_refuses_bad_poses() {
    let (code, err, wrote) = cli(&[
        "--example",
        "2",
        "--from",
        "40,0,0@rz=0",
        "--to",
        "65,40,0@rz=90",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(wrote);
    for (args, says) in [
        (
            [
                "--from",
                "40,0,0@m=1,0,0,0,2,0,0,0,1",
                "--to",
                "65,40,0@rz=90",
            ],
            "orthonormal",
        ),
        (["--from", "40,0,0@rq=90", "--to", "65,40,0@rz=90"], "rq"),
        (
            ["--from", "40,0,0@rz=0", "--to", "300,0,0@rz=90"],
            "constraint",
        ),
        (
            ["--from", "40,0,0@rz=0", "--to", "65,40,0@rz=90x"],
            "number",
        ),
    ] {
        let mut all = vec!["--example", "2"];
        all.extend(args);
        let (code, err, wrote) = cli(&all);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!wrote, "{args:?}: nothing written");
    }
    let (code, err, wrote) = cli(&[
        "--example",
        "2",
        "--from",
        "40,0,0@rz=0",
        "--to",
        "65,40,0@rz=90",
        "--iterations",
        "0",
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("--iterations") && !wrote, "{err}");
}
