//! Interference of the robot's boxes: hand-built cases, and the crate's box
//! test and parry's against an independent separating-axis test.

use crate::Robot;
use crate::collision::{Obb, Pair, Part, RobotBoxes};
use crate::kinematics::Posture;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use parry3d_f64::query::details::intersection_test_cuboid_cuboid;
use parry3d_f64::shape::Cuboid;
use proptest::prelude::*;

/// Independent separating-axis test of two boxes (15 axes), touching = intersecting.
fn sat_intersects(a: &Obb, b: &Obb) -> bool {
    super::projection_overlaps(a, b, 1e-9)
        .iter()
        .all(|&overlap| overlap >= 0.0)
}

/// Whether growing or shrinking `b` by 1e-6 cm changes the independent
/// SAT's answer: the band where rounding decides.
fn at_edge_of_touching(a: &Obb, b: &Obb) -> bool {
    let grown = Obb {
        half_extents: b.half_extents.add_scalar(1e-6),
        ..*b
    };
    let shrunk = Obb {
        half_extents: b.half_extents.add_scalar(-1e-6),
        ..*b
    };
    sat_intersects(a, &grown) != sat_intersects(a, &shrunk)
}

fn oriented_box(c: (f64, f64, f64), rot: (f64, f64, f64), h: (f64, f64, f64)) -> Obb {
    let q = UnitQuaternion::from_euler_angles(rot.0, rot.1, rot.2);
    Obb {
        centre: Vector3::new(c.0, c.1, c.2),
        axes: q.to_rotation_matrix().into_inner(),
        half_extents: Vector3::new(h.0, h.1, h.2),
    }
}

/// parry's own cuboid test on the pair (no margin).
fn parry_intersects(a: &Obb, b: &Obb) -> bool {
    let pos12 = a.isometry().inv_mul(&b.isometry());
    intersection_test_cuboid_cuboid(
        &pos12,
        &Cuboid::new(a.half_extents),
        &Cuboid::new(b.half_extents),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    /// parry's `intersection_test_cuboid_cuboid` (the test the crate falls
    /// back on near contact) agrees with an independent SAT, except in a
    /// 1e-6 band around touching where rounding decides.
    #[test]
    fn parry_agrees_with_independent_sat(
        c in (-6.0..6.0f64, -6.0..6.0f64, -6.0..6.0f64),
        r1 in (-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64),
        r2 in (-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64),
        h1 in (0.2..4.0f64, 0.2..4.0f64, 0.2..4.0f64),
        h2 in (0.2..4.0f64, 0.2..4.0f64, 0.2..4.0f64),
    ) {
        let a = oriented_box((0.0, 0.0, 0.0), r1, h1);
        let b = oriented_box(c, r2, h2);
        prop_assert!(parry_intersects(&a, &b) == sat_intersects(&a, &b) || at_edge_of_touching(&a, &b));
    }

    /// The crate's box test (its own 15-axis SAT, parry within 1e-7 cm of
    /// contact) agrees with the independent SAT (same 1e-6 band); the
    /// distance is 0 iff the boxes intersect.
    #[test]
    fn box_test_agrees_with_independent_sat(
        c in (-6.0..6.0f64, -6.0..6.0f64, -6.0..6.0f64),
        r1 in (-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64),
        r2 in (-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64),
        h1 in (0.2..4.0f64, 0.2..4.0f64, 0.2..4.0f64),
        h2 in (0.2..4.0f64, 0.2..4.0f64, 0.2..4.0f64),
    ) {
        let a = oriented_box((0.0, 0.0, 0.0), r1, h1);
        let b = oriented_box(c, r2, h2);
        let ours = a.intersects(&b);
        prop_assert!(ours == sat_intersects(&a, &b) || at_edge_of_touching(&a, &b));
        let dist = a.distance(&b);
        if ours { prop_assert!(dist <= 1e-9) } else { prop_assert!(dist > 0.0) }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    /// Boxes turned about z only take the planar form of the test: it agrees
    /// with the independent 15-axis SAT too (same 1e-6 band), including boxes
    /// whose z extents just meet.
    #[test]
    fn planar_test_agrees_with_independent_sat(
        c in (-6.0..6.0f64, -6.0..6.0f64, -3.0..3.0f64),
        g1 in -3.2..3.2f64,
        g2 in -3.2..3.2f64,
        h1 in (0.2..4.0f64, 0.2..4.0f64, 0.2..2.0f64),
        h2 in (0.2..4.0f64, 0.2..4.0f64, 0.2..2.0f64),
        meet in proptest::bool::ANY,
    ) {
        let a = oriented_box((0.0, 0.0, 0.0), (0.0, 0.0, g1), h1);
        let cz = if meet { h1.2 + h2.2 } else { c.2 };
        let b = oriented_box((c.0, c.1, cz), (0.0, 0.0, g2), h2);
        let ours = a.intersects(&b);
        prop_assert!(ours == sat_intersects(&a, &b) || at_edge_of_touching(&a, &b));
        if meet {
            // Faces in contact count as interference.
            let below = Obb { centre: b.centre - Vector3::new(0.0, 0.0, 1e-6), ..b };
            prop_assert_eq!(ours, sat_intersects(&a, &below));
        }
    }
}

#[test]
fn box_constructors_follow_the_model() {
    let robot = Robot::default();
    let axes = Matrix3::identity();
    let foot = Obb::foot(&robot, &Vector3::new(1.0, 2.0, 3.0), &axes);
    assert_eq!(foot.centre, Vector3::new(1.0, 1.0, 3.0));
    assert_eq!(foot.half_extents, Vector3::new(2.0, 1.0, 2.0));
    let body = Obb::body(&robot, &Vector3::zeros(), &axes, 60.0);
    assert_eq!(body.centre, Vector3::new(0.0, 30.0, 0.0));
    assert_eq!(body.half_extents, Vector3::new(2.0, 30.0, 2.0));
}

/// A posture with given leg-A and leg-B coordinates and hips at zero.
fn posture(
    phi1_a: f64,
    phi2_a: f64,
    psi_a: f64,
    phi1_b: f64,
    phi2_b: f64,
    psi_b: f64,
    theta_b: f64,
) -> Posture {
    Posture {
        phi1_a: phi1_a.to_radians(),
        phi2_a: phi2_a.to_radians(),
        psi_a,
        theta_a: 0.0,
        phi1_b: phi1_b.to_radians(),
        phi2_b: phi2_b.to_radians(),
        psi_b,
        theta_b: theta_b.to_radians(),
    }
}

#[test]
fn legs_far_apart_do_not_interfere() {
    let robot = Robot::default();
    // Leg A leans right, leg B hangs down from the hip further right: an arch.
    let q = posture(-40.0, 40.0, 60.0, 40.0, -40.0, 60.0, 180.0);
    let report = RobotBoxes::new(&robot, &q).report();
    assert!(!report.interferes(), "{report:?}");
    assert!(report.min_separation > 1.0, "{report:?}");
}

#[test]
fn feet_overlapping_interfere() {
    let robot = Robot::default();
    // Foot B lands on foot A: legs fold back onto each other.
    // Leg A up, hip turned back down (θB = θA − π), leg B straight down to the origin.
    let q = Posture {
        phi1_a: 0.0,
        phi2_a: 0.0,
        psi_a: 60.0,
        theta_a: 0.0,
        phi1_b: 0.0,
        phi2_b: 0.0,
        psi_b: 60.0,
        theta_b: 0.0,
    };
    // With θA = θB = 0 the hip runs along +x: foot B at (t, 0, 0), overlapping foot A? No:
    // shift: t = 15.6 > foot width, so check the fully folded case instead.
    let far = RobotBoxes::new(&robot, &q).report();
    assert!(!far.intersecting.contains(&Pair(Part::FootA, Part::FootB)));
    // Folded: leg B comes back over leg A (θB = π flips the hip), foot B at the origin region.
    let mut folded = q;
    folded.theta_a = std::f64::consts::PI;
    folded.theta_b = std::f64::consts::PI;
    let boxes = RobotBoxes::new(&robot, &folded);
    let pos = crate::kinematics::forward(&robot, &folded)
        .translation
        .vector;
    assert!((pos - Vector3::new(-15.6, 0.0, 0.0)).norm() < 1e-9, "{pos}");
    // Leg B parallel to leg A at −t: bodies are 15.6 − 4 apart, no interference.
    assert!(!boxes.interferes());
    // Now make the hip short enough to overlap (a robot with t = 2).
    let mut short = robot.clone();
    short.geometry.t = 2.0;
    let report = RobotBoxes::new(&short, &folded).report();
    assert!(
        report
            .intersecting
            .contains(&Pair(Part::FootA, Part::FootB)),
        "{report:?}"
    );
    assert!(
        report
            .intersecting
            .contains(&Pair(Part::BodyA, Part::BodyB)),
        "{report:?}"
    );
    assert_eq!(report.min_separation, 0.0);
}

#[test]
fn crossing_legs_interfere_body_to_body() {
    let robot = Robot::default();
    // Foot B at (−30, 0) with leg B upright on σ2 = +1: the hip points to +x,
    // so hip A sits at (−45.6, 60) and leg A, from the origin, crosses leg B.
    let pose = crate::kinematics::Pose::from_parts(
        Vector3::new(-30.0, 0.0, 0.0).into(),
        nalgebra::Rotation3::identity(),
    );
    let q = crate::kinematics::InverseKinematics::new(&robot, &pose)
        .branch(crate::kinematics::Branch::CASE2[0])
        .solve(&crate::kinematics::Decision {
            phi1_b: 0.0,
            psi_b: 60.0,
            alpha_b: 0.0,
        })
        .unwrap();
    assert!((q.psi_a - 45.6f64.hypot(60.0)).abs() < 1e-9);
    let boxes = RobotBoxes::new(&robot, &q);
    let report = boxes.report();
    // independent check with the test's SAT on every pair
    for (i, pair) in Pair::ALL.iter().enumerate() {
        let ours = boxes.part(pair.0).intersects(boxes.part(pair.1));
        assert_eq!(
            ours,
            sat_intersects(boxes.part(pair.0), boxes.part(pair.1)),
            "{}",
            pair.name()
        );
        assert_eq!(ours, report.intersecting.contains(pair));
        if !ours {
            assert!(report.separations[i] > 0.0);
        }
    }
    assert!(
        report
            .intersecting
            .contains(&Pair(Part::BodyA, Part::BodyB)),
        "{report:?}"
    );
    assert!(
        !report
            .intersecting
            .contains(&Pair(Part::FootA, Part::FootB)),
        "{report:?}"
    );
}

#[test]
fn boxes_have_the_documented_geometry() {
    let robot = Robot::default();
    let q = posture(30.0, 0.0, 60.0, 0.0, 0.0, 60.0, 0.0);
    let boxes = RobotBoxes::new(&robot, &q);
    // foot A: centre (0, -1, 0), half-extents (2, 1, 2)
    assert!((boxes.foot_a.centre - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
    assert_eq!(boxes.foot_a.half_extents, Vector3::new(2.0, 1.0, 2.0));
    // body A: centre (ψA/2) d(φ1A)
    let d = Vector3::new(-(30f64.to_radians()).sin(), 30f64.to_radians().cos(), 0.0);
    assert!((boxes.body_a.centre - 30.0 * d).norm() < 1e-12);
    assert_eq!(boxes.body_a.half_extents, Vector3::new(2.0, 30.0, 2.0));
}
