//! Deciding whether the feasible region R_σ of a (node, branch) is empty,
//! and finding a witness posture when it is not (paper Section 3).
//!
//! Decision variables are (φ1B, ψB) in case 1 and (φ1B, αB, ψB) in case 2
//! (radians, cm). Both methods evaluate candidates with the same kernel,
//! [`NodeProblem::evaluate`], which applies the cheapest rejections first.

use std::f64::consts::PI;

use nalgebra::Isometry3;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use crate::collision::{RobotBoxes, to_isometry};
use crate::kinematics::{Branch, BranchIk, Decision, Pose, Posture, wrap_angle};
use crate::leg::leg_psi_interval_sc;
use crate::mechanism::Interval;
use crate::robot::Robot;

/// A stored witness: decision variables (φ1B rad, ψB cm, αB rad) rounded to
/// f32; NaN in the first entry means "no witness". The posture re-solved
/// from the stored values is exactly the one that was checked.
pub type Witness = [f32; 3];

/// The "no witness" value.
pub const NO_WITNESS: Witness = [f32::NAN; 3];

/// Decision variables of a stored witness, `None` for [`NO_WITNESS`].
pub fn witness_decision(w: &Witness) -> Option<Decision> {
    (!w[0].is_nan()).then(|| Decision {
        phi1_b: f64::from(w[0]),
        psi_b: f64::from(w[1]),
        alpha_b: f64::from(w[2]),
    })
}

fn round_decision(dv: Decision) -> Decision {
    Decision {
        phi1_b: f64::from(dv.phi1_b as f32),
        psi_b: f64::from(dv.psi_b as f32),
        alpha_b: f64::from(dv.alpha_b as f32),
    }
}

fn to_witness(dv: &Decision) -> Witness {
    [dv.phi1_b as f32, dv.psi_b as f32, dv.alpha_b as f32]
}

/// The IK of one pose on one branch, ready to test many decision points.
pub struct NodeProblem<'a> {
    robot: &'a Robot,
    ik: BranchIk,
    foot_b: Isometry3<f64>,
    phi_max: f64,
    t: f64,
    pz: f64,
}

impl<'a> NodeProblem<'a> {
    /// Prepares pose `pose` (foot B in {A}) on `branch`.
    pub fn new(robot: &'a Robot, pose: &Pose, branch: Branch) -> Self {
        let ik = crate::kinematics::InverseKinematics::new(robot, pose).branch(branch);
        NodeProblem {
            robot,
            ik,
            foot_b: to_isometry(pose),
            phi_max: robot.phi_max(),
            t: robot.geometry.t,
            pz: pose.translation.vector.z,
        }
    }

    /// αB fixed by the orientation (case 1), `None` in case 2.
    pub fn fixed_alpha_b(&self) -> Option<f64> {
        self.ik.fixed_alpha_b()
    }

    /// The decision with αB replaced by the fixed value in case 1.
    pub fn normalise(&self, dv: Decision) -> Decision {
        Decision {
            alpha_b: self.fixed_alpha_b().unwrap_or(dv.alpha_b),
            ..dv
        }
    }

    /// The exact interval of ψB (cm) that leg B's limits and the hip reach
    /// (|sin θA| ≤ 1) allow at (φ1B, αB); empty when leg B's angles are out
    /// of limits.
    pub fn psi_b_interval(&self, phi1_b: f64, alpha_b: f64) -> Interval {
        let empty = Interval::new(f64::INFINITY, f64::NEG_INFINITY);
        let phi2_b = wrap_angle(alpha_b - phi1_b);
        if phi1_b.abs() > self.phi_max || phi2_b.abs() > self.phi_max {
            return empty;
        }
        let (s1, c1) = phi1_b.sin_cos();
        let (s2, c2) = phi2_b.sin_cos();
        let leg = leg_psi_interval_sc(self.robot, s1, c1, s2, c2);
        // sin θA = −(p_z + ψB w_z)/t with w = R d(φ1B): |p_z + ψB w_z| ≤ t.
        let wz = self.ik.w_z(phi1_b);
        let hip = if wz.abs() < 1e-15 {
            if self.pz.abs() <= self.t {
                Interval::new(f64::NEG_INFINITY, f64::INFINITY)
            } else {
                empty
            }
        } else {
            let a = (-self.t - self.pz) / wz;
            let b = (self.t - self.pz) / wz;
            Interval::new(a.min(b), a.max(b))
        };
        leg.intersect(&hip)
    }

    /// The posture at `dv` when it is feasible (both legs within limits, no
    /// interference), else `None`. Cheapest rejections first: leg B's angles
    /// and length, the hip reach, leg A, then the box tests.
    pub fn evaluate(&self, dv: &Decision) -> Option<Posture> {
        self.evaluate_with(dv, true)
    }

    /// The posture at `dv` when both legs are within limits, interfering or
    /// not: what a blocked motion would need if the legs could pass through
    /// each other.
    pub fn evaluate_limits(&self, dv: &Decision) -> Option<Posture> {
        self.evaluate_with(dv, false)
    }

    fn evaluate_with(&self, dv: &Decision, check_interference: bool) -> Option<Posture> {
        let dv = self.normalise(*dv);
        let phi2_b = wrap_angle(dv.alpha_b - dv.phi1_b);
        if dv.phi1_b.abs() > self.phi_max || phi2_b.abs() > self.phi_max {
            return None;
        }
        let (s1, c1) = dv.phi1_b.sin_cos();
        let (s2, c2) = phi2_b.sin_cos();
        if !leg_psi_interval_sc(self.robot, s1, c1, s2, c2).contains(dv.psi_b) {
            return None;
        }
        let q = self.ik.solve(&dv).ok()?;
        if q.phi1_a.abs() > self.phi_max || q.phi2_a.abs() > self.phi_max {
            return None;
        }
        let (sa1, ca1) = q.phi1_a.sin_cos();
        let (sa2, ca2) = q.phi2_a.sin_cos();
        if !leg_psi_interval_sc(self.robot, sa1, ca1, sa2, ca2).contains(q.psi_a) {
            return None;
        }
        if check_interference
            && RobotBoxes::with_foot_b(self.robot, &self.foot_b, &q).legs_interfere()
        {
            return None;
        }
        Some(q)
    }

    /// Draws (φ1B, αB) uniformly over leg B's angle limits and ψB uniformly
    /// in its exact interval; `None` when that interval is empty.
    pub(crate) fn draw_reduced(&self, rng: &mut SmallRng) -> Option<Decision> {
        let phi1_b = rng.random_range(-self.phi_max..=self.phi_max);
        let alpha_b = match self.fixed_alpha_b() {
            Some(a) => a,
            None => phi1_b + rng.random_range(-self.phi_max..=self.phi_max),
        };
        self.draw_psi(phi1_b, alpha_b, None, rng)
    }

    /// Completes (φ1B, αB) with a ψB drawn in its exact interval, within
    /// `near = (centre, radius)` when that window meets the interval.
    pub(crate) fn draw_psi(
        &self,
        phi1_b: f64,
        alpha_b: f64,
        near: Option<(f64, f64)>,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let mut range = self.psi_b_interval(phi1_b, alpha_b);
        if range.is_empty() {
            return None;
        }
        if let Some((centre, radius)) = near {
            let window = range.intersect(&Interval::new(centre - radius, centre + radius));
            if !window.is_empty() {
                range = window;
            }
        }
        let psi_b = if range.width() > 0.0 {
            rng.random_range(range.lo..=range.hi)
        } else {
            range.lo
        };
        Some(round_decision(Decision {
            phi1_b,
            psi_b,
            alpha_b: wrap_angle(alpha_b),
        }))
    }
}

/// A generator for one (node, branch), seeded by (seed, node, branch) only,
/// so results do not depend on the thread count or the visiting order.
pub fn node_rng(seed: u64, node: usize, branch: usize) -> SmallRng {
    let mut z = seed
        ^ (node as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (branch as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    // splitmix64 finaliser
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    SmallRng::seed_from_u64(z ^ (z >> 31))
}

/// The paper's Monte Carlo test of one (node, branch): up to `samples`
/// independent draws, φ1B and αB uniform in [−180°, 180°], ψB uniform in
/// `psi_range`; the first feasible draw is the witness.
pub fn monte_carlo_node(
    problem: &NodeProblem,
    psi_range: Interval,
    samples: usize,
    rng: &mut SmallRng,
) -> Option<Witness> {
    for _ in 0..samples {
        let phi1_b = rng.random_range(-PI..=PI);
        let alpha_b = match problem.fixed_alpha_b() {
            Some(a) => a,
            None => rng.random_range(-PI..=PI),
        };
        let psi_b = rng.random_range(psi_range.lo..=psi_range.hi);
        let dv = round_decision(Decision {
            phi1_b,
            psi_b,
            alpha_b,
        });
        if problem.evaluate(&dv).is_some() {
            return Some(to_witness(&problem.normalise(dv)));
        }
    }
    None
}

/// Budgets and radii of the fast method's search at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalSearch {
    /// Candidates drawn around the neighbours' witnesses.
    pub local_samples: usize,
    /// Candidates drawn over the whole reduced decision space afterwards.
    pub global_samples: usize,
    /// Largest perturbation of φ1B and αB around a witness (rad).
    pub angle_radius: f64,
    /// Largest perturbation of ψB around a witness (cm).
    pub psi_radius: f64,
}

/// Radii of the local search, as fractions of [`LocalSearch::angle_radius`]
/// and [`LocalSearch::psi_radius`], cycled through.
const SCALES: [f64; 5] = [0.05, 0.15, 0.35, 0.7, 1.0];

/// The fast method's test of one (node, branch): the neighbours' witnesses
/// `anchors` first, then `local_samples` draws around them (several radii),
/// then `global_samples` draws over the reduced decision space (leg B's
/// angle box, ψB in its exact interval).
pub fn fast_node(
    problem: &NodeProblem,
    anchors: &[Decision],
    search: &LocalSearch,
    rng: &mut SmallRng,
) -> Option<Witness> {
    for a in anchors {
        let dv = round_decision(problem.normalise(*a));
        if problem.evaluate(&dv).is_some() {
            return Some(to_witness(&dv));
        }
    }
    if !anchors.is_empty() {
        for k in 0..search.local_samples {
            let a = anchors[k % anchors.len()];
            let scale = SCALES[(k / anchors.len()) % SCALES.len()];
            let ra = search.angle_radius * scale;
            let phi1_b = a.phi1_b + rng.random_range(-ra..=ra);
            let alpha_b = match problem.fixed_alpha_b() {
                Some(fixed) => fixed,
                None => a.alpha_b + rng.random_range(-ra..=ra),
            };
            let near = Some((a.psi_b, search.psi_radius * scale));
            if let Some(dv) = problem.draw_psi(phi1_b, alpha_b, near, rng)
                && problem.evaluate(&dv).is_some()
            {
                return Some(to_witness(&dv));
            }
        }
    }
    for _ in 0..search.global_samples {
        if let Some(dv) = problem.draw_reduced(rng)
            && problem.evaluate(&dv).is_some()
        {
            return Some(to_witness(&dv));
        }
    }
    None
}
