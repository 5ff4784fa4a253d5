//! The float inverse kinematics as it was before the chain was made generic
//! (`InverseKinematics::new`, `::branch` and `BranchIk::solve` of commit
//! 66d61fa, verbatim but for the types): the reference the generic chain
//! must match bit for bit (`legacy_tests.rs`) and the baseline of
//! `examples/ik_bench.rs`, which includes this file. Self-contained (std and
//! nalgebra only) for that reason.

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Vector3};

/// The old posture, in `Posture`'s field order: φ1A, φ2A, ψA, θA, φ1B, φ2B,
/// ψB, θB.
pub type LegacyPosture = [f64; 8];

fn wrap_angle(angle: f64) -> f64 {
    let r = (angle + PI).rem_euclid(TAU) - PI;
    if r <= -PI { r + TAU } else { r }
}

fn d(phi: f64) -> Vector3<f64> {
    let (s, c) = phi.sin_cos();
    Vector3::new(-s, c, 0.0)
}

fn hip_direction(u: &Vector3<f64>) -> [f64; 2] {
    let inv = 1.0 / (u.x * u.x + u.y * u.y).sqrt();
    [u.y * inv, -u.x * inv]
}

/// The old `BranchIk`.
pub struct LegacyIk {
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
    t: f64,
    sigma2: f64,
    delta: f64,
    fixed_alpha_b: Option<f64>,
    alpha_a: f64,
    hip_dir: [f64; 2],
}

impl LegacyIk {
    /// The old `InverseKinematics::new(..).branch(..)` of pose (R, p), hip
    /// length `t` (cm), branch (σ1, σ2) (σ1 ignored in case 2).
    pub(crate) fn new(
        rotation: &Matrix3<f64>,
        position: &Vector3<f64>,
        t: f64,
        sigma1: i8,
        sigma2: i8,
    ) -> Self {
        let r = rotation;
        let s = r[(2, 0)].hypot(r[(2, 1)]);
        let parallel = s <= 1e-12;
        let (delta, fixed_alpha_b) = if parallel {
            (if r[(2, 2)] > 0.0 { 0.0 } else { PI }, None)
        } else {
            let s1 = if sigma1 < 0 { -1.0 } else { 1.0 };
            let sin_delta = s1 * s;
            let delta = sin_delta.atan2(r[(2, 2)]);
            let alpha_b = (-s1 * r[(2, 1)]).atan2(-s1 * r[(2, 0)]);
            (delta, Some(alpha_b))
        };
        let mut ik = LegacyIk {
            rotation: *rotation,
            position: *position,
            t,
            sigma2: if sigma2 < 0 { -1.0 } else { 1.0 },
            delta,
            fixed_alpha_b,
            alpha_a: 0.0,
            hip_dir: [1.0, 0.0],
        };
        if let Some(alpha_b) = fixed_alpha_b {
            (ik.alpha_a, ik.hip_dir) = ik.hip_of(alpha_b);
        }
        ik
    }

    /// αB fixed by the orientation in case 1.
    pub(crate) fn fixed_alpha_b(&self) -> Option<f64> {
        self.fixed_alpha_b
    }

    fn hip_of(&self, alpha_b: f64) -> (f64, [f64; 2]) {
        let hip = hip_direction(&(self.rotation * d(alpha_b)));
        (hip[1].atan2(hip[0]), hip)
    }

    /// The old `BranchIk::solve` at (φ1B, ψB, αB); `Err(sin θA)` when the
    /// hip cannot reach.
    pub(crate) fn solve(
        &self,
        phi1_b: f64,
        psi_b: f64,
        dv_alpha_b: f64,
    ) -> Result<LegacyPosture, f64> {
        let (alpha_b, alpha_a, hip_dir) = match self.fixed_alpha_b {
            Some(alpha_b) => (alpha_b, self.alpha_a, self.hip_dir),
            None => {
                let (alpha_a, hip_dir) = self.hip_of(dv_alpha_b);
                (dv_alpha_b, alpha_a, hip_dir)
            }
        };
        let w = self.rotation * d(phi1_b);
        let p = &self.position;
        let sin_ta = -(p.z + psi_b * w.z) / self.t;
        if sin_ta.abs() > 1.0 {
            return Err(sin_ta);
        }
        let cos_ta = self.sigma2 * (1.0 - sin_ta * sin_ta).sqrt();
        let theta_a = sin_ta.atan2(cos_ta);
        let qx = p.x + psi_b * w.x - self.t * cos_ta * hip_dir[0];
        let qy = p.y + psi_b * w.y - self.t * cos_ta * hip_dir[1];
        let phi1_a = (-qx).atan2(qy);
        Ok([
            phi1_a,
            wrap_angle(alpha_a - phi1_a),
            qx.hypot(qy),
            theta_a,
            wrap_angle(phi1_b),
            wrap_angle(alpha_b - phi1_b),
            psi_b,
            wrap_angle(theta_a - self.delta),
        ])
    }
}
