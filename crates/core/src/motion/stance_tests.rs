//! The stance's configuration space (sampling within limits, the metric,
//! interpolation, the sweep bound against the boxes' real motion) and the
//! postures of a pose (forward kinematics, feasibility, branches, spread),
//! with the classification of failures (`feasibility::first_failure`, the
//! one `hyrecro node` uses).

use std::f64::consts::PI;

use nalgebra::Vector3;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::joint_plan_tests::{example_structure, pose};
use super::{ContinuityBound, PoseSetOptions, StanceSpace, pose_postures};
use crate::collision::{Obb, Part, RobotBoxes};
use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Case, forward};
use crate::motion::Space;
use crate::robot::Robot;

#[test]
fn samples_are_within_limits_and_the_metric_bounds_the_continuity_distance() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 2);
    let bound = ContinuityBound::default_step();
    let space = StanceSpace::new(&robot, &structure, bound);
    let mut rng = SmallRng::seed_from_u64(3);
    let mut valid = 0;
    for _ in 0..5000 {
        let (a, b) = (space.sample(&mut rng), space.sample(&mut rng));
        assert!(a.check_limits(&robot).is_ok(), "{a:?}");
        assert!(a.theta_a > -PI && a.theta_a <= PI && a.theta_b > -PI && a.theta_b <= PI);
        let d = space.distance(&a, &b);
        assert!(d + 1e-12 >= bound.posture_distance(&a, &b));
        assert!((d - space.distance(&b, &a)).abs() < 1e-9);
        assert_eq!(space.interpolate(&a, &b, 0.0), a);
        let end = space.interpolate(&a, &b, 1.0);
        assert!(space.distance(&end, &b) < 1e-9);
        let f = rng.random_range(0.0..1.0);
        let m = space.interpolate(&a, &b, f);
        assert!((space.distance(&a, &m) - f * d).abs() < 1e-6 * (1.0 + d));
        valid += usize::from(space.is_valid(&a));
    }
    // Most of the stance's samples are free (the planner needs that).
    assert!(valid > 1000 && valid < 5000, "{valid}");
}

fn corners(b: &Obb) -> [Vector3<f64>; 8] {
    std::array::from_fn(|s| {
        let sign = |k: usize| if s >> k & 1 == 1 { 1.0 } else { -1.0 };
        b.centre
            + b.axes
                * Vector3::new(
                    sign(0) * b.half_extents.x,
                    sign(1) * b.half_extents.y,
                    sign(2) * b.half_extents.z,
                )
    })
}

/// The sweep bound is at least the motion of every corner of every box
/// along the edge (the boxes are convex: their corners move the most),
/// summed over 64 sub-steps.
#[test]
fn the_sweep_bound_holds_the_motion_of_every_box() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 2);
    let space = StanceSpace::new(&robot, &structure, ContinuityBound::default_step());
    let mut rng = SmallRng::seed_from_u64(11);
    let mut tightest: f64 = 0.0;
    for k in 0..400 {
        let a = space.sample(&mut rng);
        let far = space.sample(&mut rng);
        // Short and long edges.
        let b = space.interpolate(&a, &far, if k % 2 == 0 { 0.05 } else { 1.0 });
        let bound = space.sweep_bound(&a, &b);
        let n = 64;
        let mut path = [0.0f64; 5 * 8];
        let mut prev = RobotBoxes::new(&robot, &a);
        for i in 1..=n {
            let q = space.interpolate(&a, &b, i as f64 / n as f64);
            let now = RobotBoxes::new(&robot, &q);
            for (j, part) in Part::ALL.iter().enumerate() {
                let (c0, c1) = (corners(prev.part(*part)), corners(now.part(*part)));
                for c in 0..8 {
                    path[8 * j + c] += (c1[c] - c0[c]).norm();
                }
            }
            prev = now;
        }
        let moved = path.iter().fold(0.0f64, |m, x| m.max(*x));
        assert!(moved <= bound + 1e-9, "{moved} > {bound}");
        tightest = tightest.max(moved / bound);
    }
    // Not vacuous: within a factor of 3 somewhere.
    assert!(tightest > 0.33, "{tightest}");
}

/// The postures of a pose: each at the pose, feasible, on its branch,
/// spread at least `min_distance` apart; both branches where both reach;
/// the same for the same seed.
#[test]
fn the_postures_of_a_pose_are_at_it_feasible_and_spread() {
    let robot = Robot::default();
    let structure = example_structure(&robot, 1);
    let space = StanceSpace::new(&robot, &structure, ContinuityBound::default_step());
    let options = PoseSetOptions::default();
    // In the strip around p_x = 0 both σ2 branches reach (docs/model.md).
    let at = pose([0.0, 30.0, 0.0], 0.0);
    let set = pose_postures(&space, &at, &options, 4, "goal").unwrap();
    assert!(set.len() > 2 && set.len() <= options.size);
    for p in &set {
        let fk = forward(&robot, &p.posture);
        assert!((fk.translation.vector - at.translation.vector).norm() < 1e-9);
        assert!((fk.rotation.matrix() - at.rotation.matrix()).abs().max() < 1e-9);
        assert!(assess_in(&robot, &p.posture, &structure).is_feasible());
        assert_eq!(Branch::of_posture(&p.posture, Case::Two), p.branch);
    }
    for (i, a) in set.iter().enumerate() {
        for b in &set[i + 1..] {
            assert!(space.distance(&a.posture, &b.posture) >= options.min_distance);
        }
    }
    let branches: Vec<Branch> = set.iter().map(|p| p.branch).collect();
    assert!(
        Branch::CASE2.iter().all(|b| branches.contains(b)),
        "{branches:?}"
    );
    let again = pose_postures(&space, &at, &options, 4, "goal").unwrap();
    assert_eq!(set, again);
}
