//! Trajectory attempts at constant orientation (paper Fig. 5).

use hyrecro::Robot;
use hyrecro::kinematics::{Branch, forward};
use hyrecro::trajectory::{self, Outcome, TrajectoryOptions, blocked_at_barrier};
use hyrecro::workspace::scene::Scene;
use hyrecro::workspace::{self, Options, Workspace};
use nalgebra::Vector3;

fn example1() -> Workspace {
    let s = Scene::example(1).unwrap();
    workspace::compute(&Robot::default(), &s.slice, &Options::default()).unwrap()
}

fn check_continuous_and_valid(traj: &trajectory::Trajectory, ws: &Workspace) {
    let robot = Robot::default();
    for (k, step) in traj.steps.iter().enumerate().filter(|(_, s)| s.feasible) {
        let q = step.posture.unwrap();
        let pose = forward(&robot, &q);
        assert!(
            (pose.translation.vector - step.position).norm() < 1e-9,
            "step {k}"
        );
        assert!(
            (pose.rotation.matrix() - ws.slice.rotation.matrix())
                .abs()
                .max()
                < 1e-9
        );
        assert!(step.assessment.as_ref().unwrap().is_feasible(), "step {k}");
        assert!(step.jump <= 1.0 + 1e-12, "step {k} jumps {}", step.jump);
        assert_eq!(Branch::of_posture(&q, true), traj.branch);
    }
}

#[test]
fn figure5_segment_is_blocked_at_the_barrier() {
    let ws = example1();
    let traj = trajectory::attempt(
        &Robot::default(),
        &ws,
        Branch::new(0, 1),
        &[
            Vector3::new(40.0, 20.0, 0.0),
            Vector3::new(-40.0, 20.0, 0.0),
        ],
        &TrajectoryOptions::default(),
    );
    check_continuous_and_valid(&traj, &ws);
    let Outcome::Blocked {
        step,
        reason,
        last_feasible,
    } = &traj.outcome
    else {
        panic!("not blocked: {:?}", traj.outcome);
    };
    assert!(*step > 10);
    assert!(
        last_feasible.x < 0.0 && last_feasible.x > -35.0,
        "{last_feasible}"
    );
    assert!(reason.starts_with("blocked: "), "{reason}");
    assert!(
        blocked_at_barrier(&ws, &traj),
        "last feasible {last_feasible}"
    );
}

#[test]
fn segment_inside_one_component_is_not_blocked() {
    let ws = example1();
    let traj = trajectory::attempt(
        &Robot::default(),
        &ws,
        Branch::new(0, 1),
        &[Vector3::new(40.0, 20.0, 0.0), Vector3::new(10.0, 20.0, 0.0)],
        &TrajectoryOptions::default(),
    );
    assert_eq!(traj.outcome, Outcome::Reached);
    assert_eq!(traj.steps.len(), 61);
    check_continuous_and_valid(&traj, &ws);
}
