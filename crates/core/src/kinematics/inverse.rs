//! The inverse kinematics in floats (`docs/model.md`, "Inverse
//! kinematics"): one pose ([`InverseKinematics`]), one branch
//! ([`BranchIk`]), one decision point ([`BranchIk::solve`]), through the
//! generic chain of [`super::chain`].

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::chain;
use super::{Branch, Case, Decision, Pose, Posture, planes_sine};
use super::{Real, wrap_angle};
use crate::robot::Robot;

/// Why a pose has no posture on a branch for given decision variables.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkFailure {
    /// |sin θA| > 1: the hip cannot span the height difference (value given).
    #[error(
        "|sin theta_a| = {:.6} > 1: the hip cannot reach foot B with these decision variables",
        .0.abs()
    )]
    HipOutOfReach(f64),
}

/// (cos αA, sin αA), the direction of hip axis A in the plane of leg A,
/// from u = R d(αB), hip axis B seen in {A}: [`chain::hip_direction`] in
/// floats, for the IK and the workspace kernel.
#[inline]
pub(crate) fn hip_direction(u: &Vector3<f64>) -> [f64; 2] {
    chain::hip_direction(&[u.x, u.y, u.z])
}

/// The inverse kinematics of one pose: everything that depends on (R, p)
/// only, computed once so that many decision points are cheap to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseKinematics {
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
    t: f64,
    /// Case 2 when z_A ∥ z_B (S ≤ [`super::PARALLEL_PLANES_TOL`]).
    case: Case,
    /// S = hypot(r31, r32) = |sin Δ|.
    s: f64,
}

impl InverseKinematics {
    /// Prepares the IK of pose `pose` (R must already be a rotation).
    pub fn new(robot: &Robot, pose: &Pose) -> Self {
        let rotation = *pose.rotation.matrix();
        InverseKinematics {
            rotation,
            position: pose.translation.vector,
            t: robot.geometry.t,
            case: Case::of_rotation(&rotation),
            s: planes_sine(&rotation),
        }
    }

    /// The IK case of the pose's orientation.
    pub fn case(&self) -> Case {
        self.case
    }

    /// The branches of this pose, in the order of `docs/model.md`.
    pub fn branches(&self) -> &'static [Branch] {
        Branch::all(self.case)
    }

    /// Specialises to a branch (σ1 is ignored in case 2).
    pub fn branch(&self, branch: Branch) -> BranchIk {
        let r = &self.rotation;
        let (delta, fixed_alpha_b) = if self.case == Case::Two {
            (if r[(2, 2)] > 0.0 { 0.0 } else { PI }, None)
        } else {
            let s1 = if branch.sigma1() == Some(-1) {
                -1.0
            } else {
                1.0
            };
            let sin_delta = s1 * self.s;
            let delta = sin_delta.atan2(r[(2, 2)]);
            (delta, Some(chain::case1_alpha_b(r, s1)))
        };
        let mut ik = BranchIk {
            rotation: self.rotation,
            position: self.position,
            t: self.t,
            sigma2: if branch.sigma2() < 0 { -1.0 } else { 1.0 },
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
}

/// The inverse kinematics of one pose on one branch (paper Eqs. 2–15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchIk {
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
    t: f64,
    sigma2: f64,
    /// Δ = θA − θB (rad).
    delta: f64,
    /// αB fixed by R in case 1; `None` in case 2 (αB is a decision variable).
    fixed_alpha_b: Option<f64>,
    alpha_a: f64,
    hip_dir: [f64; 2],
}

/// The chain's values at one decision point (frame {A}): what
/// [`BranchIk::solve`] makes a posture of, before any wrapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPoint {
    /// αB, hip axis B's direction in foot B's frame (rad): fixed by R in
    /// case 1, the decision's in case 2.
    pub alpha_b: f64,
    /// αA, hip axis A's direction in foot A's frame (rad).
    pub alpha_a: f64,
    /// sin θA, within [−1, 1].
    pub sin_ta: f64,
    /// cos θA (its sign the branch's σ2).
    pub cos_ta: f64,
    /// Hip pivot A, (Q_x, Q_y) in the xy plane of {A} (cm).
    pub q: [f64; 2],
    /// ψA = |Q| (cm).
    pub psi_a: f64,
    /// φ1A = atan2(−Q_x, Q_y) (rad, in (−π, π]).
    pub phi1_a: f64,
}

impl BranchIk {
    /// Δ = θA − θB (rad), fixed by the orientation and the branch.
    pub(crate) fn delta(&self) -> f64 {
        self.delta
    }

    /// αB fixed by the orientation in case 1, `None` in case 2.
    pub fn fixed_alpha_b(&self) -> Option<f64> {
        self.fixed_alpha_b
    }

    /// αA and (cos αA, sin αA) for a given αB: the hip axis in foot A's frame.
    fn hip_of(&self, alpha_b: f64) -> (f64, [f64; 2]) {
        let (s, c) = alpha_b.sin_cos();
        let hip = chain::hip_direction(&chain::rotated_d(&self.rotation, &s, &c));
        (chain::angle_of(&hip), hip)
    }

    /// The chain at decision variables `dv` (αB ignored in case 1): hip axis
    /// A, θA's sine and cosine, hip pivot A, ψA and φ1A.
    #[inline]
    pub(crate) fn chain_point(&self, dv: &Decision) -> Result<ChainPoint, IkFailure> {
        let (alpha_b, alpha_a, hip_dir) = match self.fixed_alpha_b {
            Some(alpha_b) => (alpha_b, self.alpha_a, self.hip_dir),
            None => {
                let (alpha_a, hip_dir) = self.hip_of(dv.alpha_b);
                (dv.alpha_b, alpha_a, hip_dir)
            }
        };
        let (s, c) = dv.phi1_b.sin_cos();
        let w = chain::rotated_d(&self.rotation, &s, &c);
        let p = &self.position;
        let sin_ta = chain::sin_theta_a(&p.z, &dv.psi_b, &w, self.t);
        let Some(sin_ta) = sin_ta.unit_part() else {
            return Err(IkFailure::HipOutOfReach(sin_ta));
        };
        let cos_ta = chain::cos_theta_a(&sin_ta, self.sigma2);
        let q = chain::hip_pivot_a([&p.x, &p.y], &dv.psi_b, &w, &cos_ta, self.t, &hip_dir);
        let (psi_a, phi1_a) = chain::leg_a_polar(&q);
        Ok(ChainPoint {
            alpha_b,
            alpha_a,
            sin_ta,
            cos_ta,
            q,
            psi_a,
            phi1_a,
        })
    }

    /// Solves the posture for decision variables `dv` (αB ignored in case 1).
    pub fn solve(&self, dv: &Decision) -> std::result::Result<Posture, IkFailure> {
        let c = self.chain_point(dv)?;
        let theta_a = c.sin_ta.atan2(c.cos_ta);
        Ok(Posture {
            phi1_a: c.phi1_a,
            phi2_a: wrap_angle(chain::second_revolute(&c.alpha_a, &c.phi1_a)),
            psi_a: c.psi_a,
            theta_a,
            phi1_b: wrap_angle(dv.phi1_b),
            phi2_b: wrap_angle(chain::second_revolute(&c.alpha_b, &dv.phi1_b)),
            psi_b: dv.psi_b,
            theta_b: wrap_angle(theta_a - self.delta),
        })
    }
}
