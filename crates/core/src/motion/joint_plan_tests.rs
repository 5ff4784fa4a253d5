//! The joint-space planner on the robot: found paths re-checked step by
//! step from their postures alone (forward kinematics, `assess_in`,
//! continuity and the sweep recomputed), determinism for a seed whatever
//! the thread count, budgets, poses without a posture, and plans that must
//! go around something.

use std::time::Duration;

use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};

use super::joint_plan::{
    JointOutcome, JointPath, JointPlan, JointPlanOptions, NoJointPath, Start, plan_postures,
};
use super::{ContinuityBound, StanceSpace, straight_motion_is_valid};
use crate::collision::{Obb, Part, RobotBoxes};
use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Case, Pose, Posture, forward};
use crate::robot::Robot;
use crate::scene::Scene;
use crate::structure::{Beam, Structure};

pub(super) fn structure_of(robot: &Robot, beams: &[Beam]) -> Structure {
    let foot_a = Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity());
    Structure::new(beams, &foot_a).unwrap()
}

pub(super) fn example_structure(robot: &Robot, n: u8) -> Structure {
    structure_of(robot, &Scene::example(n).unwrap().slice.beams)
}

/// Example 2's beams and a wall across beam 1 between x = 33 and 37, 15 cm
/// high, 60 cm deep (z): foot B must step over it.
pub(super) fn walled(robot: &Robot) -> Structure {
    let mut beams = Scene::example(2).unwrap().slice.beams;
    beams.push(Beam {
        name: "wall".into(),
        centre: Vector3::new(35.0, 5.5, 0.0),
        size: Vector3::new(4.0, 15.0, 60.0),
        rotation: Rotation3::identity(),
        collide: true,
        support: false,
    });
    structure_of(robot, &beams)
}

pub(super) fn pose(p: [f64; 3], about_z_deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        Rotation3::from_axis_angle(&Vector3::z_axis(), about_z_deg.to_radians()),
    )
}

fn corners(b: &Obb) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    for s in 0..8 {
        let sign = |k: usize| if s >> k & 1 == 1 { 1.0 } else { -1.0 };
        let local = Vector3::new(
            sign(0) * b.half_extents.x,
            sign(1) * b.half_extents.y,
            sign(2) * b.half_extents.z,
        );
        out.push(b.centre + b.axes * local);
    }
    out
}

/// The largest displacement of a corner of the robot's boxes from `a` to `b` (cm).
fn corner_motion(robot: &Robot, a: &Posture, b: &Posture) -> f64 {
    let (ba, bb) = (RobotBoxes::new(robot, a), RobotBoxes::new(robot, b));
    Part::ALL
        .iter()
        .flat_map(|&p| {
            corners(ba.part(p))
                .into_iter()
                .zip(corners(bb.part(p)))
                .map(|(x, y)| (x - y).norm())
        })
        .fold(0.0, f64::max)
}

fn same_pose(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-9
        && (a.rotation.matrix() - b.rotation.matrix()).abs().max() < 1e-9
}

/// Re-checks a path from its postures alone: the stored pose is the
/// forward kinematics, the stored branch that of the posture, the posture
/// feasible by `assess_in`, consecutive postures within the bound in
/// every joint and their boxes' corners within the sweep; the ends at the
/// start pose (if given) and the goal pose.
pub(super) fn recheck(
    robot: &Robot,
    structure: &Structure,
    path: &JointPath,
    options: &JointPlanOptions,
    start: Option<&Pose>,
    goal: &Pose,
) {
    assert!(path.steps.len() >= 2);
    for (k, s) in path.steps.iter().enumerate() {
        let fk = forward(robot, &s.posture);
        assert!(
            same_pose(&fk, &s.pose),
            "step {k}: stored pose is not the FK"
        );
        let case = Case::of_rotation(fk.rotation.matrix());
        assert_eq!(s.case, case, "step {k}");
        assert_eq!(s.branch, Branch::of_posture(&s.posture, case), "step {k}");
        let a = assess_in(robot, &s.posture, structure);
        assert!(a.is_feasible(), "step {k}: {:?}", a);
    }
    let bound: ContinuityBound = options.bound;
    for (k, w) in path.steps.windows(2).enumerate() {
        let d = bound.posture_distance(&w[0].posture, &w[1].posture);
        assert!(d <= options.resolution, "step {k} → {}: {d} bounds", k + 1);
        if let Some(sweep) = options.sweep {
            let m = corner_motion(robot, &w[0].posture, &w[1].posture);
            assert!(m <= sweep, "step {k}: a corner moves {m} cm > {sweep}");
        }
    }
    if let Some(start) = start {
        assert!(
            same_pose(start, &path.steps[0].pose),
            "first step is not the start"
        );
    }
    let last = path.steps.last().unwrap();
    assert!(same_pose(goal, &last.pose), "last step is not the goal");
}

pub(super) fn found(plan: &JointPlan) -> &JointPath {
    match &plan.outcome {
        JointOutcome::Found(p) => p,
        JointOutcome::NotFound(why) => panic!("not found: {why}"),
    }
}

/// Foot B from beam 1's top (R = I) to beam 2's face (R = Rz(90°)) in
/// Example 2: a change of orientation that no constant-orientation slice
/// holds; every step re-checked, through intermediate orientations.
#[test]
fn beam_1_to_beam_2_every_step_rechecks() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 2);
    let (start, goal) = (pose([40.0, 0.5, 0.0], 0.0), pose([63.0, 40.0, 0.0], 90.0));
    let options = JointPlanOptions::default();
    let plan = plan_postures(&robot, &structure, &Start::Pose(start), &goal, &options).unwrap();
    let path = found(&plan);
    recheck(&robot, &structure, path, &options, Some(&start), &goal);
    // The orientation turns through the quarter turn.
    let turn = |s: &super::JointStep| {
        s.pose.rotation.matrix()[(1, 0)].atan2(s.pose.rotation.matrix()[(0, 0)])
    };
    let mid = turn(&path.steps[path.steps.len() / 2]).to_degrees();
    assert!(mid > 1.0 && mid < 89.0, "{mid}°");
    assert_eq!(path.start, path.start.min(plan.start_set.len() - 1));
    assert!(path.length <= path.tree_length + 1e-9);
}

/// The wall across beam 1: no straight motion joins any start posture to
/// any goal posture, and the plan steps foot B over the wall.
#[test]
fn foot_b_steps_over_a_wall() {
    let robot = Robot::default();
    let structure = walled(&robot);
    let (start, goal) = (pose([20.0, 0.5, 0.0], 0.0), pose([50.0, 0.5, 0.0], 0.0));
    let options = JointPlanOptions::default();
    let plan = plan_postures(&robot, &structure, &Start::Pose(start), &goal, &options).unwrap();
    let space = StanceSpace::new(&robot, &structure, options.bound).with_sweep(options.sweep);
    for s in &plan.start_set {
        for g in &plan.goal_set {
            assert!(!straight_motion_is_valid(
                &space, &s.posture, &g.posture, 1.0
            ));
        }
    }
    let path = found(&plan);
    recheck(&robot, &structure, path, &options, Some(&start), &goal);
    assert!(plan.stats.iterations > 0);
    // Over the wall's top (y = 13): the sole (2 cm under the pivot) above it.
    let top = path
        .steps
        .iter()
        .map(|s| s.pose.translation.y)
        .fold(f64::MIN, f64::max);
    assert!(top - 2.0 > 13.0, "foot B's highest pivot {top}");
}

/// Example 1's internal barrier (paper Fig. 5: (40, 20) → (−40, 20) at
/// R = I blocks at constant orientation) is crossed in the joint space.
#[test]
fn example_1_barrier_is_crossed_in_the_joint_space() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 1);
    let (start, goal) = (pose([40.0, 20.0, 0.0], 0.0), pose([-40.0, 20.0, 0.0], 0.0));
    let options = JointPlanOptions::default();
    let plan = plan_postures(&robot, &structure, &Start::Pose(start), &goal, &options).unwrap();
    recheck(
        &robot,
        &structure,
        found(&plan),
        &options,
        Some(&start),
        &goal,
    );
}

/// The same seed gives the same plan, on one thread or four (the planner
/// is sequential; the pose sets and the search draw from seeded streams).
#[test]
fn the_same_seed_gives_the_same_plan_whatever_the_thread_count() {
    let robot = Robot::default();
    let structure = walled(&robot);
    let (start, goal) = (pose([20.0, 0.5, 0.0], 0.0), pose([50.0, 0.5, 0.0], 0.0));
    let run = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let options = JointPlanOptions {
            seed,
            ..JointPlanOptions::default()
        };
        pool.install(|| plan_postures(&robot, &structure, &Start::Pose(start), &goal, &options))
            .unwrap()
    };
    let (a, b) = (run(1, 7), run(4, 7));
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(a.goal_set, b.goal_set);
    assert_eq!(a.stats.iterations, b.stats.iterations);
    assert_eq!(a.stats.checks, b.stats.checks);
    assert_ne!(a.outcome, run(1, 8).outcome);
}

/// Given start postures; an infeasible one is an error naming it.
#[test]
fn a_plan_from_given_postures_and_bad_starts() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 2);
    let options = JointPlanOptions::default();
    let from = pose([40.0, 0.5, 0.0], 0.0);
    let first = plan_postures(&robot, &structure, &Start::Pose(from), &from, &options).unwrap();
    let q = first.start_set[0].posture;
    let goal = pose([63.0, 30.0, 0.0], 90.0);
    let plan = plan_postures(
        &robot,
        &structure,
        &Start::Postures(vec![q]),
        &goal,
        &options,
    )
    .unwrap();
    let path = found(&plan);
    assert_eq!(path.steps[0].posture, q);
    recheck(&robot, &structure, path, &options, None, &goal);
    let mut bad = q;
    bad.psi_a = 200.0;
    let e = plan_postures(
        &robot,
        &structure,
        &Start::Postures(vec![q, bad]),
        &goal,
        &options,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`start[1]`") && e.contains("leg A"), "{e}");
    let e = plan_postures(
        &robot,
        &structure,
        &Start::Postures(vec![]),
        &goal,
        &options,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`start`"), "{e}");
}

/// Zero budgets and bad options are errors naming the field; a budget
/// too small and a time limit report why nothing was found, with numbers.
#[test]
fn budgets_zero_and_exhausted() {
    let robot = Robot::default();
    let structure = walled(&robot);
    let (start, goal) = (
        Start::Pose(pose([20.0, 0.5, 0.0], 0.0)),
        pose([50.0, 0.5, 0.0], 0.0),
    );
    let plan = |o: &JointPlanOptions| plan_postures(&robot, &structure, &start, &goal, o);
    let base = JointPlanOptions::default();
    let cases: Vec<(&str, JointPlanOptions)> = vec![
        ("max_iterations", {
            let mut o = base;
            o.budget.max_iterations = 0;
            o
        }),
        ("time_limit", {
            let mut o = base;
            o.budget.time_limit = Some(Duration::ZERO);
            o
        }),
        ("pose_set.size", {
            let mut o = base;
            o.pose_set.size = 0;
            o
        }),
        ("pose_set.draws_per_branch", {
            let mut o = base;
            o.pose_set.draws_per_branch = 0;
            o
        }),
        (
            "sweep",
            JointPlanOptions {
                sweep: Some(-1.0),
                ..base
            },
        ),
        ("bound.angle", {
            let mut o = base;
            o.bound.angle = 0.0;
            o
        }),
    ];
    for (field, o) in cases {
        let e = plan(&o).unwrap_err().to_string();
        assert!(e.contains(&format!("`{field}`")), "{field}: {e}");
    }
    let mut o = base;
    o.budget.max_iterations = 1;
    match plan(&o).unwrap().outcome {
        JointOutcome::NotFound(w @ NoJointPath::Iterations { iterations: 1, .. }) => {
            assert!(w.to_string().contains("1 iterations"), "{w}")
        }
        other => panic!("{other:?}"),
    }
    o.budget = super::Budget {
        max_iterations: 1_000_000,
        time_limit: Some(Duration::from_nanos(1)),
    };
    assert!(matches!(
        plan(&o).unwrap().outcome,
        JointOutcome::NotFound(NoJointPath::TimeLimit { .. })
    ));
    let bad_goal = Pose::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), Rotation3::identity());
    let e = plan_postures(&robot, &structure, &start, &bad_goal, &base).unwrap_err();
    assert!(e.to_string().contains("`goal`"), "{e}");
}

/// A goal pose without a posture names the constraint that stops every
/// decision point: out of reach (leg A's length), foot B inside beam 2.
#[test]
fn a_pose_without_a_posture_names_the_constraint() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 2);
    let options = JointPlanOptions::default();
    let start = Start::Pose(pose([40.0, 0.5, 0.0], 0.0));
    for (goal, label) in [
        (
            pose([200.0, 0.0, 0.0], 0.0),
            "leg A: ψA outside its actuators' range",
        ),
        (pose([72.0, 40.0, 0.0], 90.0), "foot_b in beam 2"),
    ] {
        let plan = plan_postures(&robot, &structure, &start, &goal, &options).unwrap();
        match &plan.outcome {
            JointOutcome::NotFound(NoJointPath::NoGoalPosture(e)) => {
                assert_eq!(e.label, label);
                assert!(
                    e.to_string().contains(label) && e.to_string().contains("goal"),
                    "{e}"
                );
                assert!(e.counts.iter().all(|c| c.0 <= e.deepest));
            }
            other => panic!("{other:?}"),
        }
    }
    let far = Start::Pose(pose([0.0, 0.0, 0.0], 0.0));
    let plan = plan_postures(
        &robot,
        &structure,
        &far,
        &pose([40.0, 0.5, 0.0], 0.0),
        &options,
    )
    .unwrap();
    assert!(
        matches!(&plan.outcome, JointOutcome::NotFound(NoJointPath::NoStartPosture(e)) if e.label.starts_with("collision")),
        "{:?}",
        plan.outcome
    );
}
