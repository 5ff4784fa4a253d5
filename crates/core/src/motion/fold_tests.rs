//! The two sheets of a case-1 slice joined at the fold (cos θA = 0).

use nalgebra::{Rotation3, Vector3};

use super::ContinuityBound;
use super::plane::{PlanePoint, PlaneSpace};
use super::rrt::{Budget, RrtOptions, rrt_connect};
use super::space::Space;
use crate::kinematics::{Branch, Case, Decision, d};
use crate::robot::Robot;
use crate::structure::Structure;

/// The perpendicular-faces slice (R = Rx(90°), p_z = −40 cm) on σ1 = +1,
/// σ2 = +1, over both sheets.
fn perpendicular<'a>(robot: &'a Robot, structure: &'a Structure) -> PlaneSpace<'a> {
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), 90f64.to_radians());
    PlaneSpace::new(
        robot,
        structure,
        &r,
        Branch::all(Case::One)[0],
        [[-80.0, 80.0], [-30.0, 100.0], [-40.0, -40.0]],
        0.5,
        ContinuityBound::default_step(),
    )
    .with_both_sheets()
}

/// A valid configuration on each sheet at one (p, φ1B), `offset` cm of ψB
/// inside the fold sin θA = ±1: the first found on a fixed scan.
fn across_the_fold(space: &PlaneSpace, robot: &Robot, offset: f64) -> (PlanePoint, PlanePoint) {
    let t = robot.geometry.t;
    for ix in -12..=12 {
        for iy in 0..=18 {
            for k in 0..72 {
                let p = Vector3::new(5.0 * ix as f64, 5.0 * iy as f64, -40.0);
                let phi = (5.0 * k as f64 - 180.0).to_radians();
                let r = Rotation3::from_axis_angle(&Vector3::x_axis(), 90f64.to_radians());
                let w_z = (r * d(phi)).z;
                if w_z.abs() < 0.1 {
                    continue;
                }
                for s0 in [-1.0, 1.0] {
                    let psi = -(t * s0 + p.z) / w_z + s0 * w_z.signum() * offset;
                    let dv = Decision {
                        phi1_b: phi,
                        psi_b: psi,
                        alpha_b: 0.0,
                    };
                    let a = space.point(p, 0.0, dv);
                    let b = PlanePoint { sigma2: -1, ..a };
                    if space.is_valid(&a) && space.is_valid(&b) {
                        return (a, b);
                    }
                }
            }
        }
    }
    panic!("no configuration near the fold valid on both sheets");
}

#[test]
fn the_sheets_meet_at_the_fold_in_one_posture() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = perpendicular(&robot, &structure);
    let (a, b) = across_the_fold(&space, &robot, 0.05);
    assert_eq!(space.branch_of(&a).sigma2(), 1);
    assert_eq!(space.branch_of(&b).sigma2(), -1);
    let (fa, fb) = space
        .fold_between(&a, &b)
        .expect("a fold between the sheets");
    assert_eq!((fa.sigma2, fb.sigma2), (1, -1));
    assert_eq!(fa.position, fb.position);
    let (qa, qb) = (space.posture(&fa).unwrap(), space.posture(&fb).unwrap());
    let bound = ContinuityBound::default_step();
    assert!(bound.posture_distance(&qa, &qb) < 1e-3, "one posture");
    let off = (qa.theta_a.abs() - std::f64::consts::FRAC_PI_2).abs();
    assert!(off < 1e-4, "θA {off} rad off ±90°");
    // Walked backwards, the same fold.
    assert_eq!(space.fold_between(&b, &a), Some((fb, fa)));
    // The straight edge ends where it starts and ends, crossing once.
    let (s, e) = (
        space.interpolate(&a, &b, 0.0),
        space.interpolate(&a, &b, 1.0),
    );
    assert!((s.decision.psi_b - a.decision.psi_b).abs() < 1e-9);
    assert!((e.decision.psi_b - b.decision.psi_b).abs() < 1e-9);
    assert_eq!((s.sigma2, e.sigma2), (1, -1));
    assert!(space.continuous(&a, &b));
    // Either side of the fold, the two are within one step (θA's change
    // through the fold, not the sheets' distance).
    assert!(space.distance(&a, &b) < 1.0);
}

#[test]
fn an_edge_between_the_sheets_of_parallel_planes_has_no_fold() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = PlaneSpace::new(
        &robot,
        &structure,
        &Rotation3::identity(),
        Branch::all(Case::Two)[0],
        [[-80.0, 80.0], [-50.0, 80.0], [0.0, 0.0]],
        0.5,
        ContinuityBound::default_step(),
    )
    .with_both_sheets();
    let dv = Decision {
        phi1_b: 0.3,
        psi_b: 60.0,
        alpha_b: 0.5,
    };
    let a = space.point(Vector3::new(40.0, 20.0, 0.0), 0.0, dv);
    let b = PlanePoint { sigma2: -1, ..a };
    assert!(space.fold_between(&a, &b).is_none());
    assert!(!space.is_valid(&space.interpolate(&a, &b, 0.5)));
    assert!(!space.continuous(&a, &b));
}

#[test]
fn a_connection_across_the_fold_changes_sheet_with_every_joint_within_the_bound() {
    let (robot, structure) = (Robot::default(), Structure::none());
    let space = perpendicular(&robot, &structure);
    let (a, b) = across_the_fold(&space, &robot, 0.3);
    let options = RrtOptions {
        seed: 3,
        budget: Budget {
            max_iterations: 3000,
            time_limit: None,
        },
        extend: 4.0,
        resolution: 1.0,
        shortcut_attempts: 50,
    };
    let path = rrt_connect(&space, &[a], &[b], &options)
        .unwrap()
        .outcome
        .expect("a path across the fold")
        .path;
    let bound = ContinuityBound::default_step();
    let mut changes = 0;
    for w in path.windows(2) {
        assert!(space.continuous(&w[0], &w[1]));
        let (q0, q1) = (space.posture(&w[0]).unwrap(), space.posture(&w[1]).unwrap());
        if w[0].sigma2 != w[1].sigma2 {
            changes += 1;
            let (fa, fb) = space.fold_between(&w[0], &w[1]).unwrap();
            let (qa, qb) = (space.posture(&fa).unwrap(), space.posture(&fb).unwrap());
            assert!(bound.posture_distance(&q0, &qa) <= 1.0 + 1e-9);
            assert!(bound.posture_distance(&qb, &q1) <= 1.0 + 1e-9);
        } else {
            assert!(bound.posture_distance(&q0, &q1) <= 1.0 + 1e-9);
        }
    }
    assert_eq!(changes % 2, 1, "an odd number of sheet changes");
}
