//! The IK manifold of a slice: configurations on the slice, postures by
//! the closed-form IK, continuity in every joint.

use nalgebra::{Rotation3, Vector3};
use rand::SeedableRng;
use rand::rngs::SmallRng;

use super::ContinuityBound;
use super::plane::{PlanePoint, PlaneSpace, Turn};
use super::rrt::{Budget, RrtOptions, rrt_connect};
use super::space::Space;
use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Case, forward};
use crate::robot::Robot;
use crate::structure::Structure;

const BOX: [[f64; 2]; 3] = [[-80.0, 80.0], [-50.0, 80.0], [0.0, 0.0]];

fn space<'a>(robot: &'a Robot, structure: &'a Structure) -> PlaneSpace<'a> {
    let branch = Branch::all(Case::Two)[0];
    let r = Rotation3::identity();
    PlaneSpace::new(
        robot,
        structure,
        &r,
        branch,
        BOX,
        0.5,
        ContinuityBound::default_step(),
    )
}

/// Valid configurations drawn from `seed`.
fn valid_points(space: &PlaneSpace, n: usize, seed: u64) -> Vec<PlanePoint> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let c = space.sample(&mut rng);
        if space.is_valid(&c) {
            out.push(c);
        }
    }
    out
}

#[test]
fn samples_stay_on_the_slice_and_valid_ones_are_feasible_postures_there() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = space(&robot, &structure);
    for c in valid_points(&space, 200, 1) {
        assert_eq!(c.position.z, 0.0);
        let q = space.posture(&c).unwrap();
        let pose = forward(&robot, &q);
        assert!((pose.translation.vector - c.position).norm() < 1e-9);
        assert!(assess_in(&robot, &q, &structure).is_feasible());
    }
}

#[test]
fn far_apart_postures_are_not_continuous() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = space(&robot, &structure);
    let points = valid_points(&space, 50, 2);
    let bound = ContinuityBound::default_step();
    for w in points.windows(2) {
        let (qa, qb) = (space.posture(&w[0]).unwrap(), space.posture(&w[1]).unwrap());
        let d = bound.posture_distance(&qa, &qb);
        assert_eq!(
            space.continuous(&w[0], &w[1]),
            d <= 1.0 + 1e-9,
            "distance {d}"
        );
    }
}

#[test]
fn a_connection_keeps_foot_b_on_the_slice_and_every_joint_within_the_bound() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = space(&robot, &structure);
    let ends = valid_points(&space, 2, 3);
    let options = RrtOptions {
        seed: 5,
        budget: Budget {
            max_iterations: 5000,
            time_limit: None,
        },
        extend: 4.0,
        resolution: 1.0,
        shortcut_attempts: 50,
    };
    let search = rrt_connect(&space, &ends[..1], &ends[1..], &options).unwrap();
    let path = search
        .outcome
        .expect("a path on one branch of Example 1's plane")
        .path;
    let bound = ContinuityBound::default_step();
    let postures: Vec<_> = path.iter().map(|c| space.posture(c).unwrap()).collect();
    for (k, w) in postures.windows(2).enumerate() {
        assert!(
            bound.posture_distance(&w[0], &w[1]) <= 1.0 + 1e-9,
            "step {k}"
        );
        assert!((path[k + 1].position - path[k].position).norm() <= 0.5 + 1e-9);
    }
    assert!(path.iter().all(|c| c.position.z == 0.0));
}

#[test]
fn with_a_turn_the_orientation_follows_gamma_within_its_range() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let turn = Turn {
        axis: Vector3::z_axis(),
        base: Rotation3::identity(),
        range: Some([-30.0, 30.0]),
        step_deg: 1.0,
    };
    let space = space(&robot, &structure).with_turn(0.0, turn);
    for c in valid_points(&space, 100, 4) {
        assert!((-30.0..=30.0).contains(&c.gamma_deg));
        let q = space.posture(&c).unwrap();
        let r = forward(&robot, &q).rotation;
        assert!(
            (r.matrix() - turn.rotation(c.gamma_deg).matrix())
                .abs()
                .max()
                < 1e-9
        );
    }
}
