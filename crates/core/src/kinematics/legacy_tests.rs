//! The generic chain in floats ([`BranchIk::solve`]) against the float IK
//! as it was before (`legacy.rs`): the same bits on every random input.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::legacy::LegacyIk;
use super::{Decision, InverseKinematics, Pose, planes_parallel};
use crate::{Robot, Scene};

/// A random orientation of one of the kinds the IK distinguishes: generic
/// (case 1), an exact turn about z or half-turn flip (case 2, planar),
/// composed through Ry(π) (case 2, S ≈ 1e-16), tilted by about the case
/// threshold, the identity, or an embedded scene's.
fn orientation(rng: &mut SmallRng, scenes: &[Matrix3<f64>]) -> Matrix3<f64> {
    let turn = |rng: &mut SmallRng| rng.random_range(-PI..PI);
    let euler = |a: f64, tilt: f64, b: f64| {
        *(Rotation3::from_axis_angle(&Vector3::z_axis(), a)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), tilt)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), -b))
        .matrix()
    };
    match rng.random_range(0..8) {
        0 | 1 => {
            let q = [0; 4].map(|_| rng.random_range(-1.0..1.0));
            let q =
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
            *q.to_rotation_matrix().matrix()
        }
        2 => {
            let (s, c) = turn(rng).sin_cos();
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        }
        3 => {
            let (s, c) = turn(rng).sin_cos();
            Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0)
        }
        4 => euler(turn(rng), PI, turn(rng)),
        5 => {
            let tilt = 10f64.powf(rng.random_range(-13.0..-10.0));
            euler(turn(rng), tilt, turn(rng))
        }
        6 => Matrix3::identity(),
        _ => scenes[rng.random_range(0..scenes.len())],
    }
}

/// A coordinate drawn from `range`, now and then exactly 0, −0 or `special`.
fn value(rng: &mut SmallRng, range: std::ops::Range<f64>, special: f64) -> f64 {
    match rng.random_range(0..20) {
        0 => 0.0,
        1 => -0.0,
        2 => special,
        _ => rng.random_range(range),
    }
}

/// 4·10⁵ poses (every branch, two decisions each): `BranchIk::solve` gives
/// the old code's postures and failures bit for bit, and αB too.
#[test]
fn the_generic_chain_solves_as_the_old_code_bit_for_bit() {
    let mut robot = Robot::default();
    let scenes: Vec<Matrix3<f64>> = (1..=3)
        .map(|n| *Scene::example(n).unwrap().slice.rotation.matrix())
        .collect();
    let mut rng = SmallRng::seed_from_u64(11);
    let bits = |q: [f64; 8]| q.map(f64::to_bits);
    let (mut solved, mut failed, mut parallel_count) = (0, 0, 0);
    for n in 0..400_000 {
        robot.geometry.t = if n % 2 == 0 {
            15.6
        } else {
            rng.random_range(5.0..30.0)
        };
        let t = robot.geometry.t;
        let rotation = orientation(&mut rng, &scenes);
        let position = Vector3::new(
            value(&mut rng, -120.0..120.0, 60.0),
            value(&mut rng, -120.0..120.0, -60.0),
            value(&mut rng, -2.0 * t..2.0 * t, t),
        );
        let pose = Pose::from_parts(
            Translation3::from(position),
            Rotation3::from_matrix_unchecked(rotation),
        );
        let ik = InverseKinematics::new(&robot, &pose);
        let parallel = ik.case() == super::Case::Two;
        assert_eq!(parallel, planes_parallel(&rotation));
        parallel_count += usize::from(parallel);
        for &branch in ik.branches() {
            let new = ik.branch(branch);
            let old = LegacyIk::new(
                &rotation,
                &position,
                t,
                branch.sigma1_or_zero(),
                branch.sigma2(),
            );
            assert_eq!(
                new.fixed_alpha_b().map(f64::to_bits),
                old.fixed_alpha_b().map(f64::to_bits)
            );
            for _ in 0..2 {
                let dv = Decision {
                    phi1_b: value(&mut rng, -4.0..4.0, PI),
                    psi_b: value(&mut rng, 20.0..90.0, 60.0),
                    alpha_b: value(&mut rng, -4.0..4.0, -PI),
                };
                let ours = new.solve(&dv);
                match (ours, old.solve(dv.phi1_b, dv.psi_b, dv.alpha_b)) {
                    (Ok(q), Ok(reference)) => {
                        let q = [
                            q.phi1_a, q.phi2_a, q.psi_a, q.theta_a, q.phi1_b, q.phi2_b, q.psi_b,
                            q.theta_b,
                        ];
                        assert_eq!(bits(q), bits(reference), "{rotation} {position} {dv:?}");
                        solved += 1;
                    }
                    (Err(super::IkFailure::HipOutOfReach(s)), Err(reference)) => {
                        assert_eq!(s.to_bits(), reference.to_bits());
                        failed += 1;
                    }
                    (ours, _) => panic!("{ours:?} differs at {rotation} {position} {dv:?}"),
                }
            }
        }
    }
    assert!(
        solved > 500_000 && failed > 100_000,
        "{solved} solved, {failed} failed"
    );
    assert!(parallel_count > 100_000, "{parallel_count} in case 2");
}
