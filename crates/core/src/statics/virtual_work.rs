//! What the motors hold, by virtual work (`docs/model.md`, "Actuators by
//! virtual work"): the generalized forces Q = ∂V/∂q of the potential
//! V(q) = −Σ m_b g·c_b(q) over the joint coordinates, each mechanism's
//! Jacobian J = ∂(u, v)/∂(φ, ψ) and the actuator forces f with Jᵀf = Q.

use nalgebra::Vector3;

use super::bodies::{BODY_A, BODY_B, Bodies, FOOT_B, HIP};
use super::params::M_PER_CM;
use crate::kinematics::Posture;
use crate::leg::{LegCoords, psi1_within};
use crate::mechanism::psi_interval_sc;
use crate::robot::Robot;

/// Below this |det J| (m) a mechanism is singular: it holds no load.
pub const SINGULAR_DET_M: f64 = 1e-9;

/// The generalized forces ∂V/∂q of the joint coordinates (N·m for angles,
/// N for lengths): V depends on ψ1j and ψ2j only through ψj.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedForces {
    /// ∂V/∂φ1A, ∂V/∂φ2A (N·m).
    pub phi_a: [f64; 2],
    /// ∂V/∂ψA = ∂V/∂ψ1A = ∂V/∂ψ2A (N).
    pub psi_a: f64,
    /// ∂V/∂φ1B, ∂V/∂φ2B (N·m).
    pub phi_b: [f64; 2],
    /// ∂V/∂ψB (N).
    pub psi_b: f64,
    /// ∂V/∂θA, ∂V/∂θB: the hip motors' torques (N·m).
    pub theta: [f64; 2],
}

/// ∂V/∂q from the bodies: a revolute joint of axis ω through o moves a body
/// distal to it at ω × (c − o), a prismatic one along its axis.
pub(crate) fn generalized_forces(b: &Bodies) -> GeneralizedForces {
    let z = Vector3::z();
    let beyond_a = [HIP, BODY_B, FOOT_B];
    let leg_b = [BODY_B, FOOT_B];
    // −Σ W·(ω × (c − o)) = −ω·Σ (c − o) × W.
    let turn = |axis: &Vector3<f64>, point: &Vector3<f64>, bodies: &[usize]| {
        -axis.dot(&b.moment(point, bodies))
    };
    let phi1_a = turn(&z, &Vector3::zeros(), &[BODY_A, HIP, BODY_B, FOOT_B]);
    // Body A's centre moves at half the rate of ψA.
    let psi_a = -b
        .joints
        .axis_a
        .dot(&(0.5 * b.weights[BODY_A] + b.weight(&beyond_a)));
    let phi2_a = turn(&z, &b.joints.hip_a, &beyond_a);
    let theta_a = turn(&b.joints.hip_axis, &b.joints.hip_a, &beyond_a);
    // The chain turns by −θB, −φ2B, −φ1B and slides by −ψB along leg B.
    let theta_b = -turn(&b.joints.hip_axis, &b.joints.hip_b, &leg_b);
    let phi2_b = -turn(&b.joints.z_b, &b.joints.hip_b, &leg_b);
    let psi_b = b
        .joints
        .axis_b
        .dot(&(0.5 * b.weights[BODY_B] + b.weights[FOOT_B]));
    let phi1_b = -turn(&b.joints.z_b, &b.joints.pivot_b, &[FOOT_B]);
    GeneralizedForces {
        phi_a: [phi1_a, phi2_a],
        psi_a,
        phi_b: [phi1_b, phi2_b],
        psi_b,
        theta: [theta_a, theta_b],
    }
}

/// The four mechanisms of a posture as statics sees them: each one's
/// (sin φ, cos φ) and prismatic length ψ (m), in the order leg A's 1 and
/// 2, leg B's 1 and 2; ψ1j at the middle of its feasible interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mechanisms {
    /// (sin φ, cos φ) of φ1A, φ2A, φ1B, φ2B.
    pub sc: [[f64; 2]; 4],
    /// ψ1A, ψ2A, ψ1B, ψ2B (m).
    pub psi: [f64; 4],
}

impl Mechanisms {
    /// The mechanisms of posture `q`'s legs (ψ1j as `LegCoords::display_psi1`
    /// puts it: the middle of the feasible interval, else of the body's
    /// travel).
    pub(crate) fn of_posture(robot: &Robot, q: &Posture) -> Mechanisms {
        let (a, b) = (q.leg_a(), q.leg_b());
        let (sa, sb) = (slides(robot, &a), slides(robot, &b));
        let sc = |phi: f64| {
            let (s, c) = phi.sin_cos();
            [s, c]
        };
        Mechanisms {
            sc: [sc(a.phi1), sc(a.phi2), sc(b.phi1), sc(b.phi2)],
            psi: [sa[0], sa[1], sb[0], sb[1]],
        }
    }

    /// The mechanisms of two feasible legs given by their angles' sines and
    /// cosines `sc` and lengths `psi` (cm): the kernel's numbers.
    pub(crate) fn of_feasible_legs(robot: &Robot, sc: [[f64; 2]; 4], psi: [f64; 2]) -> Mechanisms {
        let h = robot.geometry.h;
        let slide = |k: usize| {
            let i1 = psi_interval_sc(robot, sc[2 * k][0], sc[2 * k][1]);
            let i2 = psi_interval_sc(robot, sc[2 * k + 1][0], sc[2 * k + 1][1]);
            let psi1 = psi1_within(robot, &i1, &i2, psi[k]).mid();
            [psi1 * M_PER_CM, (psi[k] - h - psi1) * M_PER_CM]
        };
        let (a, b) = (slide(0), slide(1));
        Mechanisms {
            sc,
            psi: [a[0], a[1], b[0], b[1]],
        }
    }
}

#[cfg(test)]
/// J = ∂(u, v)/∂(φ, ψ) of one mechanism at angle `phi` (rad) and prismatic
/// length `psi` (m), rows u and v, from u² = (ψ − (p/2) sin φ)² + (b/2 −
/// (p/2) cos φ)² and v² = (ψ + (p/2) sin φ)² + (b/2 − (p/2) cos φ)²
/// (m/rad, dimensionless).
pub(crate) fn mechanism_jacobian(robot: &Robot, phi: f64, psi: f64) -> [[f64; 2]; 2] {
    let (s, c) = phi.sin_cos();
    jacobian_sc(robot, s, c, psi)
}

/// [`mechanism_jacobian`] at sin φ = `s`, cos φ = `c`.
fn jacobian_sc(robot: &Robot, s: f64, c: f64, psi: f64) -> [[f64; 2]; 2] {
    let a = 0.5 * robot.geometry.p * M_PER_CM;
    let lateral0 = 0.5 * robot.geometry.b * M_PER_CM;
    let lateral = lateral0 - a * c;
    let (du, dv) = (psi - a * s, psi + a * s);
    let (u, v) = (du.hypot(lateral), dv.hypot(lateral));
    [
        [(-du * a * c + lateral * a * s) / u, du / u],
        [(dv * a * c + lateral * a * s) / v, dv / v],
    ]
}

/// The forces (N, > 0 pushing) of a mechanism's actuators u and v that
/// hold the generalized forces `q = (Q_φ, Q_ψ)`: Jᵀf = Q; `None` where
/// |det J| ≤ [`SINGULAR_DET_M`].
pub fn actuator_forces(j: &[[f64; 2]; 2], q: [f64; 2]) -> Option<[f64; 2]> {
    let det = j[0][0] * j[1][1] - j[1][0] * j[0][1];
    if det.abs() <= SINGULAR_DET_M {
        return None;
    }
    // Jᵀ = [[∂u/∂φ, ∂v/∂φ], [∂u/∂ψ, ∂v/∂ψ]].
    let f_u = (q[0] * j[1][1] - j[1][0] * q[1]) / det;
    let f_v = (j[0][0] * q[1] - q[0] * j[0][1]) / det;
    Some([f_u, f_v])
}

/// The sliding lengths (ψ1j, ψ2j) of a leg (m): ψ1j at the middle of its
/// feasible interval, or of the body's travel when the leg is infeasible.
pub(crate) fn slides(robot: &Robot, leg: &LegCoords) -> [f64; 2] {
    let psi1 = leg.display_psi1(robot);
    let psi2 = leg.psi - robot.geometry.h - psi1;
    [psi1 * M_PER_CM, psi2 * M_PER_CM]
}

/// The eight actuator forces (N) of `mechanisms` holding `forces`, in
/// the order u1_a, v1_a, u2_a, v2_a, u1_b, v1_b, u2_b, v2_b; a singular
/// mechanism's pair is `None`.
pub(crate) fn all_actuator_forces(
    robot: &Robot,
    mechanisms: &Mechanisms,
    forces: &GeneralizedForces,
) -> [Option<[f64; 2]>; 4] {
    let q = [
        [forces.phi_a[0], forces.psi_a],
        [forces.phi_a[1], forces.psi_a],
        [forces.phi_b[0], forces.psi_b],
        [forces.phi_b[1], forces.psi_b],
    ];
    std::array::from_fn(|k| {
        let [s, c] = mechanisms.sc[k];
        actuator_forces(&jacobian_sc(robot, s, c, mechanisms.psi[k]), q[k])
    })
}
