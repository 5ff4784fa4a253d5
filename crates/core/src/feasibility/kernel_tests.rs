//! The workspace engine's feasibility kernel (`kernel`, trig-free, cheapest
//! rejections first) against the reference path: the inverse kinematics of
//! `kinematics` (its verdicts, and the chain's intermediate values that the
//! kernel exposes), the exact limits of `leg`, and the boxes of
//! `collision::RobotBoxes`.

use std::f64::consts::PI;

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::kernel::wrap;
use super::setup::BranchSetup;
use crate::collision::{Obb, RobotBoxes};
use crate::kinematics::wrap_angle;
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, chain, planes_parallel};
use crate::structure::Structure;
use crate::{Robot, Scene};

/// Random decisions at random nodes of a scene (200 nodes per branch, 200
/// decisions each), half of them near the last feasible one found there:
/// the kernel and the reference agree on every one, and both outcomes
/// occur often. With `structure`, the scene's beams are obstacles.
fn kernel_agrees_with_reference(example: u8, with_structure: bool) {
    let robot = Robot::default();
    let scene = Scene::example(example).expect("embedded scene");
    let slice = &scene.slice;
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let structure = if with_structure {
        Structure::new(&slice.beams, &foot_a).unwrap()
    } else {
        Structure::none()
    };
    let mut closed = 0;
    let mut rng = SmallRng::seed_from_u64(u64::from(example));
    let (mut feasible, mut infeasible) = (0, 0);
    let ik0 = InverseKinematics::new(&robot, &slice.node_pose(0));
    for &branch in ik0.branches() {
        let setup = BranchSetup::new(&robot, slice.rotation.matrix(), branch, &structure);
        for _ in 0..200 {
            let i = rng.random_range(0..slice.grid.len());
            let pose = slice.node_pose(i);
            let problem = setup.node(&pose.translation.vector);
            let mut last_feasible: Option<Decision> = None;
            for _ in 0..200 {
                let dv = match (last_feasible, rng.random::<bool>()) {
                    (Some(a), true) => Decision {
                        phi1_b: a.phi1_b + rng.random_range(-0.2..0.2),
                        alpha_b: a.alpha_b + rng.random_range(-0.2..0.2),
                        psi_b: a.psi_b + rng.random_range(-2.0..2.0),
                    },
                    _ => Decision {
                        phi1_b: rng.random_range(-3.2..3.2),
                        alpha_b: rng.random_range(-3.2..3.2),
                        psi_b: rng.random_range(50.0..72.0),
                    },
                };
                let alone = InverseKinematics::new(&robot, &pose)
                    .branch(branch)
                    .solve(&dv)
                    .ok()
                    .filter(|q| q.check_limits(&robot).is_ok())
                    .filter(|q| !RobotBoxes::with_foot_b(&robot, &pose, q).interferes());
                let reference = alone.filter(|q| {
                    structure
                        .hits(&RobotBoxes::with_foot_b(&robot, &pose, q))
                        .is_empty()
                });
                closed += usize::from(alone.is_some() && reference.is_none());
                let ours = problem.feasible(&dv);
                assert_eq!(
                    ours,
                    reference.is_some(),
                    "example {example} {} node {i}: {dv:?}",
                    branch.label()
                );
                assert_eq!(problem.evaluate(&dv).is_some(), ours);
                if ours {
                    feasible += 1;
                    last_feasible = Some(dv);
                } else {
                    infeasible += 1;
                }
            }
        }
    }
    assert!(
        feasible > 2_000 && infeasible > 2_000,
        "{feasible} feasible, {infeasible} infeasible"
    );
    if with_structure && !structure.is_empty() {
        assert!(closed > 0, "the structure rules out some postures");
    }
}

#[test]
fn kernel_agrees_with_reference_on_example1() {
    kernel_agrees_with_reference(1, false);
    kernel_agrees_with_reference(1, true);
}

#[test]
fn kernel_agrees_with_reference_on_example2() {
    kernel_agrees_with_reference(2, false);
    kernel_agrees_with_reference(2, true);
}

#[test]
fn kernel_agrees_with_reference_on_the_four_branch_scene() {
    kernel_agrees_with_reference(3, false);
}

#[test]
fn the_fast_wrap_is_wrap_angle() {
    let mut rng = SmallRng::seed_from_u64(5);
    for _ in 0..100_000 {
        let a = rng.random_range(-40.0..40.0);
        assert!((wrap(a) - wrap_angle(a)).abs() < 1e-12, "{a}");
        assert!(wrap(a) > -std::f64::consts::PI && wrap(a) <= std::f64::consts::PI);
    }
}

/// A random orientation: generic (case 1), an exact turn about z or a
/// half-turn flip (case 2, planar), composed through Ry(π) (case 2,
/// S ≈ 1e-16), or an embedded scene's.
fn orientation(rng: &mut SmallRng) -> Matrix3<f64> {
    let turn = |rng: &mut SmallRng| rng.random_range(-PI..PI);
    let (s, c) = turn(rng).sin_cos();
    match rng.random_range(0..6) {
        0 | 1 => {
            let q = [0; 4].map(|_| rng.random_range(-1.0..1.0));
            let q = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
            *UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .matrix()
        }
        2 => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        3 => Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0),
        4 => *(Rotation3::from_axis_angle(&Vector3::z_axis(), turn(rng))
            * Rotation3::from_axis_angle(&Vector3::y_axis(), PI)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), turn(rng)))
        .matrix(),
        _ => *Scene::example(rng.random_range(1..=3))
            .unwrap()
            .slice
            .rotation
            .matrix(),
    }
}

/// The kernel's trig-free intermediate values against the float chain
/// (`kinematics::chain` through `BranchIk`), wherever the kernel exposes
/// them (its Q, ψA, φ1A and φ2A stay inside `rest`: the verdict tests above
/// compare what they decide): αB and the hip direction fixed in case 1 (the
/// same bits: the kernel calls the chain), leg B's body axis w (equal),
/// the hip direction (cos αA, sin αA) of case 2 from the angle-addition
/// formulas (within 1e-12), t cos θA of case 2 (within 1e-9), and the ψB
/// interval of leg B's limits and the hip reach (|sin θA| ≤ 1 by the
/// chain, leg B's limits by `LegCoords`), away from its ends.
#[test]
fn kernel_intermediate_values_agree_with_the_chain() {
    let robot = Robot::default();
    let none = Structure::none();
    let t = robot.geometry.t;
    let mut rng = SmallRng::seed_from_u64(9);
    let (mut frames, mut inside, mut outside) = (0, 0, 0);
    for _ in 0..300 {
        let r = orientation(&mut rng);
        let parallel = planes_parallel(&r);
        for &branch in Branch::all(crate::kinematics::Case::of_rotation(&r)) {
            let setup = BranchSetup::new(&robot, &r, branch, &none);
            for _ in 0..20 {
                let p = Vector3::new(
                    rng.random_range(-90.0..90.0),
                    rng.random_range(-90.0..90.0),
                    rng.random_range(-1.2 * t..1.2 * t),
                );
                let pose =
                    Pose::from_parts(Translation3::from(p), Rotation3::from_matrix_unchecked(r));
                let ik = InverseKinematics::new(&robot, &pose).branch(branch);
                assert_eq!(setup.is_parallel(), ik.fixed_alpha_b().is_none());
                if let (Some((alpha_b, hip)), Some(ours)) = (setup.fixed, ik.fixed_alpha_b()) {
                    assert_eq!(alpha_b.to_bits(), ours.to_bits());
                    let s1 = f64::from(branch.sigma1_or_zero());
                    assert_eq!(
                        alpha_b.to_bits(),
                        chain::case1_alpha_b::<f64>(&r, s1).to_bits()
                    );
                    let (s, c) = alpha_b.sin_cos();
                    let u = chain::rotated_d(&r, &s, &c);
                    assert_eq!(
                        hip.map(f64::to_bits),
                        chain::hip_direction(&u).map(f64::to_bits)
                    );
                }
                let problem = setup.node(&p);
                for _ in 0..20 {
                    let dv = problem.normalise(Decision {
                        phi1_b: rng.random_range(-1.2..1.2),
                        alpha_b: rng.random_range(-2.4..2.4),
                        psi_b: 0.0,
                    });
                    let Some(f) = problem.angle_frame(dv.phi1_b, dv.alpha_b) else {
                        continue;
                    };
                    frames += 1;
                    let phi1_b = wrap(dv.phi1_b);
                    let (s, c) = phi1_b.sin_cos();
                    let w = chain::rotated_d(&r, &s, &c);
                    assert_eq!([f.w.x, f.w.y, f.w.z], w, "w at {dv:?}, R {r}");
                    assert_eq!(problem.leg_b_axis_z(phi1_b), w[2]);
                    let range = problem.psi_b_interval(dv.phi1_b, dv.alpha_b);
                    for k in 0..8 {
                        let psi_b = match k {
                            0 => range.lo - 1e-7,
                            1 => range.lo + 1e-7,
                            2 => range.hi - 1e-7,
                            3 => range.hi + 1e-7,
                            _ => rng.random_range(20.0..90.0),
                        };
                        if !psi_b.is_finite()
                            || (psi_b - range.lo).abs() < 1e-8
                            || (psi_b - range.hi).abs() < 1e-8
                        {
                            continue;
                        }
                        let dv = Decision { psi_b, ..dv };
                        let point = ik.chain_point(&dv);
                        let legal = ik
                            .solve(&dv)
                            .is_ok_and(|q| q.leg_b().check_limits(&robot).is_ok());
                        assert_eq!(range.contains(psi_b), legal, "ψB {psi_b} {range:?} {dv:?}");
                        let Ok(point) = point else {
                            outside += 1;
                            continue;
                        };
                        if legal {
                            inside += 1;
                        } else {
                            outside += 1;
                        }
                        let hip = [point.alpha_a.cos(), point.alpha_a.sin()];
                        for i in 0..2 {
                            assert!((f.hip[i] - hip[i]).abs() < 1e-12, "{:?} {hip:?}", f.hip);
                        }
                        if parallel {
                            let offset = t * point.cos_ta;
                            assert!((problem.hip_offset - offset).abs() < 1e-9, "{offset}");
                        }
                    }
                }
            }
        }
    }
    assert!(
        frames > 20_000 && inside > 20_000 && outside > 20_000,
        "{frames} {inside} {outside}"
    );
}
