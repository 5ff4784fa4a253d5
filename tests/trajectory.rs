//! Trajectory attempts at constant orientation (paper Fig. 5).

use hyrecro::motion::FollowerOptions;
use hyrecro::trajectory::{self, Outcome, blocked_at_barrier};
use hyrecro::{Branch, Robot, Scene, TrajectoryRequest, Workspace, compute, forward};
use std::f64::consts::PI;

use hyrecro::feasibility::assess_in;
use hyrecro::kinematics::{Case, Posture};
use nalgebra::Vector3;

fn example1() -> Workspace {
    let s = Scene::example(1).unwrap();
    compute(&Robot::default(), &s.slice, &s.options()).unwrap()
}

/// Foot B from `from` to `to` on σ2 = +1 of Example 1, default step.
fn request(from: (f64, f64), to: (f64, f64)) -> TrajectoryRequest {
    TrajectoryRequest::new(
        vec![
            Vector3::new(from.0, from.1, 0.0),
            Vector3::new(to.0, to.1, 0.0),
        ],
        Branch::CASE2[0],
        TrajectoryRequest::DEFAULT_STEP,
        "",
    )
    .unwrap()
}

/// Every feasible step re-checked from its posture alone (not from what the
/// follower stored): FK gives the step's pose, the reference test finds the
/// posture within limits, free of interference and of the beams, on the
/// trajectory's branch; and consecutive postures are within the continuity
/// bound (20° per cm of φ1B and αB = φ1B + φ2B, 2 cm per cm of ψB), the jump
/// recomputed from the two postures.
fn check_continuous_and_valid(traj: &trajectory::Trajectory, ws: &Workspace) {
    let robot = Robot::default();
    let step_cm = TrajectoryRequest::DEFAULT_STEP;
    let (angle, psi) = ((20.0 * step_cm).to_radians(), 2.0 * step_cm);
    let wrap = |a: f64| (a + PI).rem_euclid(2.0 * PI) - PI;
    let mut prev: Option<Posture> = None;
    let mut checked = 0;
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
        let a = assess_in(&robot, &q, &ws.structure);
        assert!(a.is_feasible(), "step {k}: {:?}", a.collisions());
        assert_eq!(Branch::of_posture(&q, Case::Two), traj.branch);
        if let Some(p) = prev {
            let jump = (wrap(q.phi1_b - p.phi1_b).abs() / angle)
                .max(wrap(q.phi1_b + q.phi2_b - p.phi1_b - p.phi2_b).abs() / angle)
                .max((q.psi_b - p.psi_b).abs() / psi);
            assert!(jump <= 1.0 + 1e-9, "step {k} jumps {jump}");
        }
        prev = Some(q);
        checked += 1;
    }
    assert!(checked > 10, "only {checked} feasible steps");
}

#[test]
fn figure5_segment_is_blocked_at_the_barrier() {
    let ws = example1();
    let traj = trajectory::attempt(
        &Robot::default(),
        &ws,
        &request((40.0, 20.0), (-40.0, 20.0)),
        &FollowerOptions::default(),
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
    // The model's explanation (docs/model.md, "What the paper's examples
    // look like"): body A against body B.
    assert!(reason.starts_with("blocked: "), "{reason}");
    assert!(
        reason.contains("legs interfere: body_a/body_b"),
        "the block is explained by body A against body B: {reason}"
    );
    let blocked = traj.steps.last().unwrap();
    let pairs = &blocked
        .assessment
        .as_ref()
        .unwrap()
        .interference
        .intersecting;
    assert!(
        pairs.iter().any(|p| p.name() == "body_a/body_b"),
        "the logged blocked posture has body A against body B: {pairs:?}"
    );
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
        &request((40.0, 20.0), (10.0, 20.0)),
        &FollowerOptions::default(),
    );
    assert_eq!(traj.outcome, Outcome::Reached);
    assert_eq!(traj.steps.len(), 61);
    check_continuous_and_valid(&traj, &ws);
}
