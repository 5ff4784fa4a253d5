//! Property tests of the kinematic core: IK∘FK, FK∘IK, branches, I(φ), legs.

use std::f64::consts::PI;

use crate::Robot;
use crate::kinematics::{
    Branch, Case, Decision, InverseKinematics, LinkFrames, Pose, Posture, forward, wrap_angle,
};
use crate::leg::LegCoords;
use crate::mechanism::{leg_length_range, psi_interval, within_limits};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

const CASES: u32 = 10_000;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: CASES,
        ..ProptestConfig::default()
    }
}

fn angle_close(a: f64, b: f64, tol: f64) -> bool {
    wrap_angle(a - b).abs() <= tol
}

fn postures_close(p: &Posture, q: &Posture, tol: f64) -> bool {
    angle_close(p.phi1_a, q.phi1_a, tol)
        && angle_close(p.phi2_a, q.phi2_a, tol)
        && (p.psi_a - q.psi_a).abs() <= tol
        && angle_close(p.theta_a, q.theta_a, tol)
        && angle_close(p.phi1_b, q.phi1_b, tol)
        && angle_close(p.phi2_b, q.phi2_b, tol)
        && (p.psi_b - q.psi_b).abs() <= tol
        && angle_close(p.theta_b, q.theta_b, tol)
}

fn poses_close(a: &Pose, b: &Pose, tol: f64) -> bool {
    (a.rotation.matrix() - b.rotation.matrix()).abs().max() <= tol
        && (a.translation.vector - b.translation.vector).abs().max() <= tol
}

/// A posture on branch (σ1, σ2) of case 1: θA with sign cos θA = σ2,
/// Δ = θA − θB with sign sin Δ = σ1, kept away from the case-2 planes.
fn case1_posture(branch: Branch, legs: [f64; 6], theta: f64, delta: f64) -> Posture {
    let theta_a = if (theta.cos() >= 0.0) == (branch.sigma2() > 0) {
        theta
    } else {
        PI - theta
    };
    let delta = if (delta.sin() >= 0.0) == (branch.sigma1() == Some(1)) {
        delta
    } else {
        -delta
    };
    Posture {
        phi1_a: legs[0],
        phi2_a: legs[1],
        psi_a: legs[2],
        theta_a: wrap_angle(theta_a),
        phi1_b: legs[3],
        phi2_b: legs[4],
        psi_b: legs[5],
        theta_b: wrap_angle(theta_a - delta),
    }
}

fn legs() -> impl Strategy<Value = [f64; 6]> {
    (
        -PI..PI,
        -PI..PI,
        20.0..90.0f64,
        -PI..PI,
        -PI..PI,
        20.0..90.0f64,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

fn branch1() -> impl Strategy<Value = Branch> {
    (0..4usize).prop_map(|k| Branch::CASE1[k])
}

proptest! {
    #![proptest_config(config())]

    /// IK∘FK is the identity on all four branches of case 1, and the branch
    /// reported for the posture is the one it lies on.
    #[test]
    fn ik_of_fk_is_identity_case1(branch in branch1(), l in legs(), theta in -PI..PI, delta in 0.01..(PI - 0.01)) {
        let robot = Robot::default();
        let q = case1_posture(branch, l, theta, delta);
        prop_assume!(q.theta_a.cos().abs() > 1e-6);
        let pose = forward(&robot, &q);
        let ik = InverseKinematics::new(&robot, &pose);
        prop_assert_eq!(ik.case(), Case::One);
        let reported = Branch::of_posture(&q, Case::One);
        prop_assert_eq!(reported, branch);
        let back = ik.branch(reported).solve(&Decision { phi1_b: q.phi1_b, psi_b: q.psi_b, alpha_b: 0.0 }).unwrap();
        prop_assert!(postures_close(&q, &back, 1e-9), "{:?}\n{:?}", q, back);
    }

    /// IK∘FK is the identity in case 2 (parallel planes, Δ = 0 or π).
    #[test]
    fn ik_of_fk_is_identity_case2(l in legs(), theta in -PI..PI, flip in any::<bool>(), s2 in any::<bool>()) {
        let robot = Robot::default();
        let sigma2: i8 = if s2 { 1 } else { -1 };
        let theta_a = if (theta.cos() >= 0.0) == (sigma2 > 0) { theta } else { wrap_angle(PI - theta) };
        prop_assume!(theta_a.cos().abs() > 1e-6);
        let q = Posture {
            phi1_a: l[0], phi2_a: l[1], psi_a: l[2], theta_a,
            phi1_b: l[3], phi2_b: l[4], psi_b: l[5],
            theta_b: wrap_angle(theta_a - if flip { PI } else { 0.0 }),
        };
        let pose = forward(&robot, &q);
        let ik = InverseKinematics::new(&robot, &pose);
        prop_assert_eq!(ik.case(), Case::Two);
        let branch = Branch::of_posture(&q, Case::Two);
        prop_assert_eq!(branch, Branch::from_signs(None, i64::from(sigma2), Case::Two, "").unwrap());
        let dv = q.decision();
        let back = ik.branch(branch).solve(&dv).unwrap();
        prop_assert!(postures_close(&q, &back, 1e-9), "{:?}\n{:?}", q, back);
    }

    /// FK∘IK reproduces the pose to 1e-9 on every branch, whatever the
    /// decision variables. The height p_z is drawn through sin θA ∈
    /// (−0.99, 0.99), so the IK has a solution; a rejected case would count
    /// against the test (too many rejects fail it).
    #[test]
    fn fk_of_ik_reproduces_pose(
        axis in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), angle in -PI..PI,
        p in (-60.0..60.0f64, -60.0..60.0f64), sin_ta in -0.99..0.99f64,
        k in 0..4usize, phi1_b in -PI..PI, psi_b in 30.0..80.0f64, alpha_b in -PI..PI,
        parallel in any::<bool>(),
    ) {
        let robot = Robot::default();
        let v = Vector3::new(axis.0, axis.1, axis.2);
        prop_assume!(v.norm() > 1e-3);
        let rotation = if parallel {
            Rotation3::from_axis_angle(&Vector3::z_axis(), angle)
                * if k % 2 == 0 { Rotation3::identity() } else { Rotation3::from_axis_angle(&Vector3::x_axis(), PI) }
        } else {
            Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(v), angle)
        };
        // sin θA = −(p_z + ψB w_z)/t with w = R d(φ1B).
        let w_z = (rotation * crate::kinematics::d(phi1_b)).z;
        let p_z = -robot.geometry.t * sin_ta - psi_b * w_z;
        let pose = Pose::from_parts(Vector3::new(p.0, p.1, p_z).into(), rotation);
        let ik = InverseKinematics::new(&robot, &pose);
        let branch = ik.branches()[k % ik.branches().len()];
        let solved = ik.branch(branch).solve(&Decision { phi1_b, psi_b, alpha_b });
        prop_assume!(solved.is_ok());
        let q = solved.unwrap();
        let again = forward(&robot, &q);
        prop_assert!(poses_close(&again, &pose, 1e-9), "{:?}\n{:?}", again, pose);
        // The chain of link frames agrees with the closed form.
        let frames = LinkFrames::new(&robot, &q);
        prop_assert!(poses_close(&frames.foot_b, &pose, 1e-9));
        let s = pose.rotation.matrix()[(2, 0)].hypot(pose.rotation.matrix()[(2, 1)]);
        if s > 1e-6 || ik.case() == Case::Two {
            prop_assert_eq!(Branch::of_posture(&q, ik.case()), branch);
        }
    }

    /// I(φ) matches a dense scan of ψ with the actuator formulas, both ends,
    /// on random valid robots.
    #[test]
    fn interval_matches_brute_force(
        b in 1.0..8.0f64, p in 1.0..8.0f64, extra in 0.0..10.0f64, stroke in 0.5..12.0f64,
        phi_max in 10.0..180.0f64, frac in -1.0..1.0f64,
    ) {
        let mut robot = Robot::default();
        robot.geometry.b = b;
        robot.geometry.p = p;
        robot.actuators.p0 = (b + p) / 2.0 + extra;
        robot.actuators.stroke = stroke;
        robot.limits.phi_max_deg = phi_max;
        robot.validate().unwrap();
        let phi = frac * phi_max.to_radians() * 1.05;
        let interval = psi_interval(&robot, phi);
        let step = 1e-3;
        let ok: Vec<f64> = (0..((robot.l_max() + 10.0) / step) as usize)
            .map(|k| k as f64 * step)
            .filter(|&psi| within_limits(&robot, phi, psi))
            .collect();
        if ok.is_empty() {
            prop_assert!(interval.is_empty() || interval.width() < 2.0 * step, "{:?}", interval);
        } else {
            prop_assert!(!interval.is_empty());
            prop_assert!((ok[0] - interval.lo).abs() <= step, "lo {} vs {}", ok[0], interval.lo);
            prop_assert!((ok[ok.len() - 1] - interval.hi).abs() <= step, "hi {} vs {}", ok[ok.len()-1], interval.hi);
            // contiguous: the scan finds no gap inside the interval
            prop_assert_eq!(ok.len() as f64, ((ok[ok.len()-1] - ok[0]) / step).round() + 1.0);
        }
    }

    /// The actuator segments drawn for a posture join the anchors of the leg
    /// model: within the limits their lengths are the joint coordinates.
    #[test]
    fn actuator_segments_have_the_joint_lengths(
        angles in (-1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64),
        fracs in (0.0..1.0f64, 0.0..1.0f64), theta_a in -PI..PI, theta_b in -PI..PI,
    ) {
        let robot = Robot::default();
        let leg = |phi1: f64, phi2: f64, frac: f64| {
            let range = crate::leg::leg_psi_interval(&robot, phi1, phi2);
            (phi1, phi2, range.lo + frac * range.width())
        };
        let (phi1_a, phi2_a, psi_a) = leg(angles.0, angles.1, fracs.0);
        let (phi1_b, phi2_b, psi_b) = leg(angles.2, angles.3, fracs.1);
        let q = Posture { phi1_a, phi2_a, psi_a, theta_a, phi1_b, phi2_b, psi_b, theta_b };
        let joints = q.leg_a().joints(&robot).zip(q.leg_b().joints(&robot));
        prop_assume!(joints.is_some());
        let (a, b) = joints.unwrap();
        let want = [a.u1, a.v1, a.u2, a.v2, b.u1, b.v1, b.u2, b.v2];
        for (k, s) in q.actuator_segments(&robot).iter().enumerate() {
            let len = (s[1] - s[0]).norm();
            prop_assert!((len - want[k]).abs() < 1e-9, "{}: {} vs {}", crate::kinematics::ACTUATOR_NAMES[k], len, want[k]);
        }
    }

    /// Feasibility by the Minkowski-sum rule agrees with sampling ψ1.
    #[test]
    fn leg_feasibility_matches_sampling(phi1 in -1.8..1.8f64, phi2 in -1.8..1.8f64, psi in 50.0..72.0f64) {
        let robot = Robot::default();
        let leg = LegCoords { phi1, phi2, psi };
        let by_rule = leg.is_feasible(&robot);
        let step = 2e-3;
        let by_sampling = (0..(psi / step) as usize).map(|k| k as f64 * step).any(|psi1| {
            within_limits(&robot, phi1, psi1) && within_limits(&robot, phi2, psi - robot.geometry.h - psi1)
        });
        // Only legs within one sampling step of the feasibility edge may disagree.
        if by_rule != by_sampling {
            let near_edge = [psi - 2.0 * step, psi + 2.0 * step]
                .iter()
                .any(|&x| LegCoords { psi: x, ..leg }.is_feasible(&robot) != by_rule);
            prop_assert!(near_edge, "rule {} sampling {} for {:?}", by_rule, by_sampling, leg);
        }
        if by_rule {
            let j = leg.joints(&robot).unwrap();
            for l in [j.u1, j.v1, j.u2, j.v2] {
                prop_assert!(l >= robot.l_min() - 1e-9 && l <= robot.l_max() + 1e-9);
            }
        }
    }
}

#[test]
fn paper_leg_length_range_is_54_to_69() {
    let r = leg_length_range(&Robot::default());
    assert!((r.lo - 54.0).abs() < 1e-9, "{:?}", r);
    assert!((r.hi - 69.0).abs() < 1e-9, "{:?}", r);
}

#[test]
fn interval_empty_beyond_phi_max() {
    let robot = Robot::default();
    assert!(psi_interval(&robot, 91f64.to_radians()).is_empty());
    assert!(!psi_interval(&robot, 89f64.to_radians()).is_empty());
}

#[test]
fn branches_are_validated_once_for_their_case() {
    assert_eq!(
        Branch::from_signs(Some(-1), 1, Case::One, "").unwrap(),
        Branch::CASE1[2]
    );
    assert_eq!(
        Branch::from_signs(None, -1, Case::Two, "").unwrap(),
        Branch::CASE2[1]
    );
    // In case 2 a given σ1 does not exist and is ignored.
    assert_eq!(
        Branch::from_signs(Some(1), 1, Case::Two, "").unwrap(),
        Branch::CASE2[0]
    );
    let e = Branch::from_signs(Some(0), 1, Case::One, "--")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`--sigma1`") && e.contains("must be 1 or -1"),
        "{e}"
    );
    let e = Branch::from_signs(None, 1, Case::One, "")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`sigma1`") && e.contains("required"), "{e}");
    let e = Branch::from_signs(None, 2, Case::Two, "trajectory.")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`trajectory.sigma2`"), "{e}");
}

#[test]
fn hip_out_of_reach_is_reported() {
    let robot = Robot::default();
    let pose = Pose::from_parts(Vector3::new(0.0, 0.0, 40.0).into(), Rotation3::identity());
    let ik = InverseKinematics::new(&robot, &pose);
    let err = ik
        .branch(Branch::CASE2[0])
        .solve(&Decision {
            phi1_b: 0.0,
            psi_b: 60.0,
            alpha_b: 0.0,
        })
        .unwrap_err();
    assert!(err.to_string().contains("sin theta_a"), "{err}");
}

proptest! {
    #![proptest_config(config())]

    /// The direct kinematics of a mechanism finds the (φ, ψ) that gave the
    /// actuator lengths, and each assembly it returns gives those lengths.
    #[test]
    fn assemblies_invert_the_actuator_lengths(frac_phi in -0.999..0.999f64, frac_psi in 0.0..1.0f64) {
        let robot = Robot::default();
        let phi = frac_phi * robot.phi_max();
        let range = psi_interval(&robot, phi);
        prop_assume!(!range.is_empty());
        let psi = range.lo + frac_psi * range.width();
        let (u, v) = crate::mechanism::actuator_lengths(&robot, phi, psi);
        let modes = crate::mechanism::assemblies(&robot, u, v);
        prop_assert!(
            modes.iter().any(|&(p, s)| (p - phi).abs() < 1e-7 && (s - psi).abs() < 1e-6),
            "({phi}, {psi}) not among {modes:?}"
        );
        for (p, s) in modes {
            let (u2, v2) = crate::mechanism::actuator_lengths(&robot, p, s);
            prop_assert!((u2 - u).abs() < 1e-7 && (v2 - v).abs() < 1e-7);
            prop_assert!(p.abs() <= robot.phi_max() && s > 0.0);
        }
    }
}

#[test]
fn forward_samples_are_postures_within_the_limits() {
    use rand::SeedableRng;
    let robot = Robot::default();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    let mut assembled = 0;
    for _ in 0..20_000 {
        if let Some(q) = crate::forward::sample_posture(&robot, &mut rng) {
            assert!(q.check_limits(&robot).is_ok(), "{q:?}");
            let joints = q.leg_a().joints(&robot).unwrap();
            for l in [joints.u1, joints.v1, joints.u2, joints.v2] {
                assert!(l >= robot.l_min() - 1e-6 && l <= robot.l_max() + 1e-6);
            }
            assembled += 1;
        }
    }
    assert!(assembled > 2_000, "{assembled}");
    let structure = crate::structure::Structure::none();
    let a = crate::forward::sample(&robot, &structure, 30_000, 9);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = one.install(|| crate::forward::sample(&robot, &structure, 30_000, 9));
    assert_eq!(a, b, "seeded, independent of the thread count");
    assert_eq!(
        a.kept() + a.unassembled + a.interfering + a.in_structure,
        30_000
    );
    assert!(a.kept() > 3_000);
}
