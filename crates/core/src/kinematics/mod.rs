//! Forward and inverse kinematics of the whole robot (paper Section 2,
//! `docs/model.md`, "Forward kinematics" and "Inverse kinematics").
//!
//! Every pose is of foot B in frame {A} of foot A: origin at foot A's pivot,
//! y along the foot normal (away from the climbed surface), x in leg A's plane
//! of motion, z = x × y. Lengths in cm, angles in radians.
//!
//! Here: postures, decision variables, branches, the forward kinematics and
//! the link frames. The inverse kinematics is written once, generic over
//! the number type ([`Real`], `real.rs`), in [`chain`]; `inverse.rs` holds
//! its float solver ([`InverseKinematics`], [`BranchIk`]), the certified
//! method evaluates it in intervals (`certify/node.rs`).

use std::f64::consts::{PI, TAU};

use nalgebra::{IsometryMatrix3, Matrix3, Point3, Rotation3, Translation3, Vector3};

use crate::error::{Error, Result};
use crate::mechanism::{body_anchor, platform_anchor};
use crate::robot::Robot;

mod branch;
pub mod chain;
mod inverse;
#[cfg(test)]
mod legacy;
#[cfg(test)]
mod legacy_tests;
mod real;

pub use branch::{Branch, Case};
pub(crate) use inverse::hip_direction;
pub use inverse::{BranchIk, ChainPoint, IkFailure, InverseKinematics};
pub use real::Real;

pub use crate::leg::{Leg, LegCoords, LegJoints, LegLimit, LimitViolation};
pub use crate::mechanism::Actuator;

/// A rigid pose: rotation matrix and translation (cm), foot B in frame {A}.
pub type Pose = IsometryMatrix3<f64>;

/// Below this S = hypot(r31, r32) the legs' planes of motion are parallel
/// (z_A ∥ z_B) and the inverse kinematics uses case 2 (`docs/model.md`).
pub const PARALLEL_PLANES_TOL: f64 = 1e-12;

/// S = hypot(r31, r32) = |sin Δ| of an orientation ᴬR_B: 0 when the legs'
/// planes of motion are parallel.
pub(crate) fn planes_sine(rotation: &Matrix3<f64>) -> f64 {
    rotation[(2, 0)].hypot(rotation[(2, 1)])
}

/// Whether the legs' planes of motion are parallel at orientation ᴬR_B
/// (S ≤ [`PARALLEL_PLANES_TOL`]): the inverse kinematics is then in case 2,
/// with two branches and αB free.
pub(crate) fn planes_parallel(rotation: &Matrix3<f64>) -> bool {
    planes_sine(rotation) <= PARALLEL_PLANES_TOL
}

/// Largest accepted ‖RᵀR − I‖ (largest entry) of an input rotation matrix.
pub const ORTHONORMAL_TOL: f64 = 1e-6;

/// The eight intermediate coordinates that fix the posture of the robot
/// (paper: φ1A, φ2A, φ1B, φ2B, ψA, ψB, θA, θB; ψ1j are eliminated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture {
    /// φ1A: foot A's revolute, from foot A's y axis to body A's axis (rad).
    pub phi1_a: f64,
    /// φ2A: leg A's hip-side revolute (rad).
    pub phi2_a: f64,
    /// ψA: foot A's pivot to hip pivot A (cm).
    pub psi_a: f64,
    /// θA: hip joint A, about leg A's hip axis (rad).
    pub theta_a: f64,
    /// φ1B: foot B's revolute (rad).
    pub phi1_b: f64,
    /// φ2B: leg B's hip-side revolute (rad).
    pub phi2_b: f64,
    /// ψB: foot B's pivot to hip pivot B (cm).
    pub psi_b: f64,
    /// θB: hip joint B (rad).
    pub theta_b: f64,
}

impl Posture {
    /// The same physical posture with the roles of the feet exchanged (the
    /// moving foot B becomes the fixed foot A): the legs' coordinates
    /// exchanged and both hip angles turned by 180°, since
    /// (ᴬT_B)⁻¹ = FK(φ1B, φ2B, ψB, θB + π, φ1A, φ2A, ψA, θA + π)
    /// (`climbing::swap_roles`, docs/climbing.md "The role swap").
    pub(crate) fn swapped(&self) -> Posture {
        use std::f64::consts::PI;
        Posture {
            phi1_a: self.phi1_b,
            phi2_a: self.phi2_b,
            psi_a: self.psi_b,
            theta_a: wrap_angle(self.theta_b + PI),
            phi1_b: self.phi1_a,
            phi2_b: self.phi2_a,
            psi_b: self.psi_a,
            theta_b: wrap_angle(self.theta_a + PI),
        }
    }

    /// Leg A's intermediate coordinates.
    pub fn leg_a(&self) -> LegCoords {
        LegCoords {
            phi1: self.phi1_a,
            phi2: self.phi2_a,
            psi: self.psi_a,
        }
    }

    /// Leg B's intermediate coordinates.
    pub fn leg_b(&self) -> LegCoords {
        LegCoords {
            phi1: self.phi1_b,
            phi2: self.phi2_b,
            psi: self.psi_b,
        }
    }

    /// The decision variables (φ1B, ψB, αB = φ1B + φ2B) of this posture.
    pub fn decision(&self) -> Decision {
        Decision {
            phi1_b: self.phi1_b,
            psi_b: self.psi_b,
            alpha_b: wrap_angle(self.phi1_b + self.phi2_b),
        }
    }

    /// The intermediate coordinates of one leg.
    pub(crate) fn leg(&self, leg: Leg) -> LegCoords {
        match leg {
            Leg::A => self.leg_a(),
            Leg::B => self.leg_b(),
        }
    }

    /// Both legs within their passive-joint and actuator limits; `Err` names
    /// the first leg that is not, with the limit.
    pub fn check_limits(&self, robot: &Robot) -> std::result::Result<(), LimitViolation> {
        for leg in [Leg::A, Leg::B] {
            self.leg(leg)
                .check_limits(robot)
                .map_err(|limit| LimitViolation { leg, limit })?;
        }
        Ok(())
    }

    /// The eight actuator segments (anchor to anchor) in {A} (cm), in the
    /// order of [`ACTUATOR_NAMES`], with the body of each leg at
    /// `LegCoords::display_psi1`: what the viewer draws. Within the
    /// limits their lengths are the joint coordinates of [`LegCoords::joints`].
    pub fn actuator_segments(&self, robot: &Robot) -> [[Point3<f64>; 2]; 8] {
        let f = LinkFrames::new(robot, self);
        let a = leg_segments(
            robot,
            &Pose::identity(),
            &f.body_a,
            &f.distal_a,
            &self.leg_a(),
        );
        let b = leg_segments(robot, &f.foot_b, &f.body_b, &f.distal_b, &self.leg_b());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }
}

/// Names of the eight actuators, in the order of
/// [`Posture::actuator_segments`] and of the joint coordinates' keys.
pub const ACTUATOR_NAMES: [&str; 8] = [
    "u1_a", "v1_a", "u2_a", "v2_a", "u1_b", "v1_b", "u2_b", "v2_b",
];

/// The four actuator segments of one leg (u1, v1, u2, v2), from the frames
/// of its foot, body and hip-end platform.
fn leg_segments(
    robot: &Robot,
    foot: &Pose,
    body: &Pose,
    distal: &Pose,
    leg: &LegCoords,
) -> [[Point3<f64>; 2]; 4] {
    let psi1 = leg.display_psi1(robot);
    let h = robot.geometry.h;
    let [u, v] = Actuator::BOTH;
    let foot_side = |a| {
        [
            foot * platform_anchor(robot, a),
            body * body_anchor(robot, a, psi1),
        ]
    };
    let hip_side = |a| {
        [
            body * body_anchor(robot, a, psi1 + h),
            distal * platform_anchor(robot, a),
        ]
    };
    [foot_side(u), foot_side(v), hip_side(u), hip_side(v)]
}

/// Decision variables of the inverse kinematics: the coordinates whose values
/// the redundancy leaves free (paper: φ1B, ψB, and φ2B in case 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// φ1B (rad).
    pub phi1_b: f64,
    /// ψB (cm).
    pub psi_b: f64,
    /// αB = φ1B + φ2B, the hip axis direction in foot B's frame (rad): a
    /// decision variable in case 2; in case 1 the value R fixes (the
    /// solvers put it there, [`BranchIk::fixed_alpha_b`]).
    pub alpha_b: f64,
}

/// Wraps an angle (rad) into (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let r = (angle + PI).rem_euclid(TAU) - PI;
    if r <= -PI { r + TAU } else { r }
}

/// d(φ) = Rz(φ)·e_y = (−sin φ, cos φ, 0): the body axis of a leg at angle φ.
pub fn d(phi: f64) -> Vector3<f64> {
    let (s, c) = phi.sin_cos();
    Vector3::new(-s, c, 0.0)
}

fn rot_z(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), angle)
}

fn rot_y(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), angle)
}

fn iso(translation: Vector3<f64>, rotation: Rotation3<f64>) -> Pose {
    IsometryMatrix3::from_parts(Translation3::from(translation), rotation)
}

/// Checks that `m` is a rotation (‖mᵀm − I‖ ≤ [`ORTHONORMAL_TOL`] entrywise,
/// det > 0) and returns it re-orthonormalised; the error names `field`.
pub fn rotation_from_matrix(m: &Matrix3<f64>, field: &str) -> Result<Rotation3<f64>> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(field, "entries must be finite numbers"));
    }
    let defect = (m.transpose() * m - Matrix3::identity()).abs().max();
    if defect > ORTHONORMAL_TOL {
        return Err(Error::invalid(
            field,
            format!("not orthonormal: max |RᵀR − I| = {defect:.3e} > {ORTHONORMAL_TOL:e}"),
        ));
    }
    if m.determinant() <= 0.0 {
        return Err(Error::invalid(
            field,
            "determinant is not positive (a reflection, not a rotation)",
        ));
    }
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    Ok(Rotation3::from_matrix_unchecked(u * v_t))
}

/// Rotation R = Rz(z)·Ry(y)·Rx(x) from ZYX Euler angles in degrees `[z, y, x]`.
pub(crate) fn rotation_from_euler_zyx_deg(zyx: [f64; 3]) -> Rotation3<f64> {
    let [z, y, x] = zyx.map(f64::to_radians);
    // nalgebra applies roll (x), then pitch (y), then yaw (z).
    Rotation3::from_euler_angles(x, y, z)
}

/// Forward kinematics in closed form: the pose ᴬT_B of foot B in {A}.
///
/// R = Rz(αA) Ry(Δ) Rz(−αB), p = ψA d(φ1A) + t (cos θA cos αA, cos θA sin αA, −sin θA) − ψB R d(φ1B).
pub fn forward(robot: &Robot, q: &Posture) -> Pose {
    let alpha_a = q.phi1_a + q.phi2_a;
    let alpha_b = q.phi1_b + q.phi2_b;
    let rotation = rot_z(alpha_a) * rot_y(q.theta_a - q.theta_b) * rot_z(-alpha_b);
    let t = robot.geometry.t;
    let (sa, ca) = alpha_a.sin_cos();
    let (st, ct) = q.theta_a.sin_cos();
    let hip = Vector3::new(t * ct * ca, t * ct * sa, -t * st);
    let position = q.psi_a * d(q.phi1_a) + hip - q.psi_b * (rotation * d(q.phi1_b));
    iso(position, rotation)
}

/// Frames of every link in {A}, by composing the chain of `docs/model.md`:
/// {A} → body A → {DA} → hip → {DB} → body B → {B}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFrames {
    /// Body frame of leg A: Rz(φ1A) at foot A's pivot (body axis = y).
    pub body_a: Pose,
    /// Distal frame {DA} at hip pivot A; its y axis is hip axis A.
    pub distal_a: Pose,
    /// Distal frame {DB} at hip pivot B; its y axis is hip axis B.
    pub distal_b: Pose,
    /// Body frame of leg B: Rz(φ1B) at foot B's pivot, seen from {A}.
    pub body_b: Pose,
    /// Frame {B} of foot B: the forward kinematics ᴬT_B.
    pub foot_b: Pose,
}

impl LinkFrames {
    /// Composes the kinematic chain for posture `q`.
    pub fn new(robot: &Robot, q: &Posture) -> Self {
        let body_a = iso(Vector3::zeros(), rot_z(q.phi1_a));
        let distal_a = body_a * iso(Vector3::new(0.0, q.psi_a, 0.0), rot_z(q.phi2_a));
        let hip = iso(Vector3::zeros(), rot_y(q.theta_a))
            * iso(Vector3::new(robot.geometry.t, 0.0, 0.0), rot_y(-q.theta_b));
        let distal_b = distal_a * hip;
        let body_b = distal_b
            * iso(Vector3::zeros(), rot_z(-q.phi2_b))
            * iso(Vector3::new(0.0, -q.psi_b, 0.0), Rotation3::identity());
        let foot_b = body_b * iso(Vector3::zeros(), rot_z(-q.phi1_b));
        LinkFrames {
            body_a,
            distal_a,
            distal_b,
            body_b,
            foot_b,
        }
    }
}

impl Decision {
    /// The decision at foot B's orientation `to` (ᴬR_B) whose leg-B body
    /// axis w = R·d(φ1B) and hip axis R·d(αB) are, in {A}, as close as
    /// possible to this decision's at orientation `from`: each turned into
    /// the plane of leg B at `to` (spanned by its x and y columns); ψB (cm)
    /// kept. Where `to` turns foot B about the normal of leg B's plane, the
    /// body B, the hip and leg A are exactly where they were. How the fast
    /// method carries a witness from one orientation layer to the next.
    pub fn carried(&self, from: &Matrix3<f64>, to: &Matrix3<f64>) -> Decision {
        let turned = |phi: f64| {
            let axis = from * d(phi);
            let (x, y) = (to.column(0).dot(&axis), to.column(1).dot(&axis));
            (-x).atan2(y)
        };
        Decision {
            phi1_b: turned(self.phi1_b),
            psi_b: self.psi_b,
            alpha_b: turned(self.alpha_b),
        }
    }
}
