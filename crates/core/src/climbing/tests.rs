//! Footholds on faces, the role swap, reachability from a stance.

use nalgebra::{Rotation3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::*;
use crate::collision::{Obb, RobotBoxes};
use crate::kinematics::{Pose, Posture, forward};
use crate::motion::PoseSetOptions;
use crate::robot::Robot;
use crate::structure::{Beam, Structure};

/// Example 2's beams in its frame {A}: beam 1 along x under foot A, beam 2
/// along y at x ∈ [67, 77].
fn example2() -> Vec<Beam> {
    crate::scene::Scene::example(2).unwrap().slice.beams
}

fn random_posture(rng: &mut SmallRng) -> Posture {
    let a = |rng: &mut SmallRng| rng.random_range(-3.0..3.0);
    Posture {
        phi1_a: a(rng),
        phi2_a: a(rng),
        psi_a: rng.random_range(20.0..40.0),
        theta_a: a(rng),
        phi1_b: a(rng),
        phi2_b: a(rng),
        psi_b: rng.random_range(20.0..40.0),
        theta_b: a(rng),
    }
}

fn same_pose(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-9
        && (a.rotation.matrix() - b.rotation.matrix()).abs().max() < 1e-9
}

/// The same box, its axes up to sign.
fn same_box(a: &Obb, b: &Obb) -> bool {
    let axes = (0..3).all(|k| {
        let (x, y) = (a.axes.column(k), b.axes.column(k));
        (x - y).norm() < 1e-9 || (x + y).norm() < 1e-9
    });
    (a.centre - b.centre).norm() < 1e-9 && (a.half_extents - b.half_extents).norm() < 1e-9 && axes
}

/// `b` moved by the pose `t`.
fn moved(t: &Pose, b: &Obb) -> Obb {
    Obb {
        centre: t.transform_point(&b.centre.into()).coords,
        axes: t.rotation.matrix() * b.axes,
        half_extents: b.half_extents,
    }
}

#[test]
fn the_swapped_labelling_is_the_inverse_transform_and_the_same_boxes() {
    let robot = Robot::default();
    let mut rng = SmallRng::seed_from_u64(1);
    for _ in 0..500 {
        let q = random_posture(&mut rng);
        let s = swap_roles(&q);
        let t = forward(&robot, &q);
        assert!(same_pose(&forward(&robot, &s), &t.inverse()));
        // The swapped boxes, in {B}, moved to {A}: the same physical boxes.
        let (a, b) = (RobotBoxes::new(&robot, &q), RobotBoxes::new(&robot, &s));
        assert!(same_box(&moved(&t, &b.foot_a), &a.foot_b));
        assert!(same_box(&moved(&t, &b.foot_b), &a.foot_a));
        assert!(same_box(&moved(&t, &b.body_a), &a.body_b));
        assert!(same_box(&moved(&t, &b.body_b), &a.body_a));
        assert!(same_box(&moved(&t, &b.hip), &a.hip));
        // Swapping twice is the posture again (angles wrapped).
        let back = swap_roles(&s);
        assert!((crate::kinematics::wrap_angle(back.theta_a - q.theta_a)).abs() < 1e-12);
    }
}

#[test]
fn the_papers_foot_a_is_beam_1_top_face_at_yaw_90() {
    let (robot, beams) = (Robot::default(), example2());
    let foot_a = Foothold {
        beam: 0,
        face: Face::PosY,
        at: [0.0, -20.0],
        yaw_deg: 90.0,
    };
    assert!(same_pose(&foot_a.pose(&robot, &beams), &Pose::identity()));
    assert!(foot_a.sole_on_face(&robot, &beams));
    // Foot B on beam 2's −x face, facing −x: Rz(90°), 2 cm off the face.
    let on_beam_2 = Foothold {
        beam: 1,
        face: Face::NegX,
        at: [-5.0, 0.0],
        yaw_deg: 0.0,
    };
    let p = on_beam_2.pose(&robot, &beams);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians());
    assert!(same_pose(
        &p,
        &Pose::from_parts(Vector3::new(65.0, 40.0, 0.0).into(), rz)
    ));
}

#[test]
fn every_lattice_foothold_stands_flush_and_wholly_on_its_face() {
    let (robot, beams) = (Robot::default(), example2());
    let all = Lattice::default().footholds(&robot, &beams);
    assert!(all.len() > 100, "{}", all.len());
    let structure = Structure::new(
        &beams,
        &Obb::foot(
            &robot,
            &Vector3::new(0.0, 0.0, 0.0),
            &nalgebra::Matrix3::identity(),
        ),
    )
    .unwrap();
    for h in &all {
        assert!(h.sole_on_face(&robot, &beams));
        let pose = h.pose(&robot, &beams);
        let foot = Obb::foot(&robot, &pose.translation.vector, pose.rotation.matrix());
        let f = structure.footing(&foot).expect("flush on a face");
        assert!((f.normal - FaceFrame::of(&beams[h.beam], h.face).normal).norm() < 1e-9);
    }
    // A sole hanging over an edge is not a foothold.
    let over = Foothold {
        beam: 1,
        face: Face::NegX,
        at: [0.0, 4.5],
        yaw_deg: 0.0,
    };
    assert!(!over.sole_on_face(&robot, &beams));
}

#[test]
fn a_foothold_in_reach_has_postures_and_one_out_of_reach_has_none() {
    let (robot, beams) = (Robot::default(), example2());
    let sets = PoseSetOptions::default();
    let fixed = Pose::identity();
    let near = Foothold {
        beam: 1,
        face: Face::NegX,
        at: [-5.0, 0.0],
        yaw_deg: 0.0,
    };
    let set_of = |b: &Vec<Beam>| crate::structure::BeamSet::new(b.clone());
    let found = postures_at(&robot, &set_of(&beams), &fixed, &near, &sets, 1).unwrap();
    let set = found.expect("beam 2's face at y = 40 is in reach");
    let target = relative_pose(&fixed, &near.pose(&robot, &beams));
    for p in set {
        assert!(same_pose(&forward(&robot, &p.posture), &target));
    }
    // A beam 3 m away.
    let mut beams = beams;
    beams.push(Beam {
        name: "far".into(),
        centre: Vector3::new(300.0, -7.0, 0.0),
        ..beams[0].clone()
    });
    let far = Foothold {
        beam: 2,
        face: Face::PosY,
        at: [0.0, 0.0],
        yaw_deg: 90.0,
    };
    assert!(
        postures_at(&robot, &set_of(&beams), &fixed, &far, &sets, 1)
            .unwrap()
            .is_none()
    );
}

/// A move is like a failed one when each of its three footholds lies on
/// the same beam and face within 10 cm of the failed move's, whatever the
/// yaw: the rule that skips moves like two failed ones.
#[test]
fn moves_like_failed_ones_are_counted_by_face_and_distance() {
    let at = |beam: usize, face: Face, u: f64, v: f64, yaw_deg: f64| Foothold {
        beam,
        face,
        at: [u, v],
        yaw_deg,
    };
    let fixed = at(0, Face::PosY, 0.0, 0.0, 90.0);
    let from = at(0, Face::PosY, 0.0, -40.0, 90.0);
    let to = at(1, Face::NegZ, 20.0, 0.0, 0.0);
    let failed = vec![
        (fixed, from, to),
        // 6 + 8 cm off: 10 cm from the move's target.
        (fixed, from, at(1, Face::NegZ, 26.0, 8.0, 180.0)),
        // Another face of the same beam.
        (fixed, from, at(1, Face::PosZ, 20.0, 0.0, 0.0)),
    ];
    let moves = |t: &Foothold| moves::similar_failures(&failed, (&fixed, &from, t));
    assert_eq!(
        moves(&to),
        2,
        "itself and the one 10 cm away, not the other face"
    );
    assert_eq!(
        moves(&at(1, Face::NegZ, 20.0, 0.0, 270.0)),
        2,
        "whatever the yaw"
    );
    assert_eq!(
        moves(&at(1, Face::NegZ, 9.9, 0.0, 0.0)),
        0,
        "10.1 cm and more away"
    );
    assert_eq!(moves(&at(2, Face::NegZ, 20.0, 0.0, 0.0)), 0, "another beam");
    let elsewhere = at(0, Face::PosY, 0.0, 15.0, 90.0);
    assert_eq!(
        moves::similar_failures(&failed, (&elsewhere, &from, &to)),
        0,
        "the fixed foot 15 cm away"
    );
}
