//! The feasibility test of one decision point at one (node, branch): the
//! kernel shared by every search (Monte Carlo, the fast method, trajectories,
//! barrier inspection). The draws of candidates are in `sampling`.
//!
//! Decision variables are (φ1B, ψB) in case 1 and (φ1B, αB, ψB) in case 2
//! (radians, cm). The test follows `docs/model.md` exactly but works with unit
//! vectors instead of angles: after the sines and cosines of φ1B and φ2B,
//! no trigonometric function is evaluated (αA, φ1A and φ2A are tested through
//! their cosines, |φ| ≤ φ_max ⟺ cos φ ≥ cos φ_max), and the cheapest
//! rejections come first: leg B's angles, leg B's length, the hip reach, leg
//! A, then the box tests (the feet pair is decided once per node).

use std::f64::consts::{PI, TAU};

use nalgebra::{Rotation3, Vector3};

use super::obstacles::{NodePieces, hip_axes};
use super::setup::BranchSetup;
use crate::collision::{Obb, z_rotation_sc};
use crate::interval::Interval;
use crate::kinematics::{Decision, InverseKinematics, Pose, Posture, hip_direction};
use crate::leg::{length_interval, length_lower_sc, length_upper_sc};
use crate::mechanism::psi_interval_sc;

/// How far inside φ_max the searches sample a joint at its limit (rad).
const FACE_INSET: f64 = 1e-6;

/// Below this |w_z| (the z component of leg B's body axis) ψB does not move
/// the hip height: the hip reach is then a condition on p_z alone.
const FLAT_AXIS: f64 = 1e-15;

/// Wraps an angle (rad) into (−π, π] with at most one addition in the usual
/// case (|angle| < 3π), falling back to the general formula.
#[inline]
pub(crate) fn wrap(angle: f64) -> f64 {
    if angle > PI {
        if angle - TAU <= PI {
            return angle - TAU;
        }
    } else if angle <= -PI {
        if angle + TAU > -PI {
            return angle + TAU;
        }
    } else {
        return angle;
    }
    crate::kinematics::wrap_angle(angle)
}

/// Leg B's body axis, the hip direction and αB's frame at one (φ1B, αB):
/// everything of the IK that does not depend on ψB.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AngleFrame {
    /// sin, cos of φ2B.
    pub(super) s2: f64,
    pub(super) c2: f64,
    /// sin, cos of φ1B.
    pub(super) s1: f64,
    pub(super) c1: f64,
    /// w = R d(φ1B): leg B's body axis in {A}.
    pub(crate) w: Vector3<f64>,
    /// (cos αA, sin αA): leg A's hip axis in {A}.
    pub(crate) hip: [f64; 2],
    /// Leg B's exact ψB interval h + I(φ1B) ⊕ I(φ2B) (cm).
    leg_b: Interval,
}

/// What a decision is tested against beyond the legs' limits and hip reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Checks {
    /// None: the limits alone.
    Limits,
    /// Interference, the beams and (under gravity) statics: feasibility.
    All,
    /// Interference and the beams, not statics: the geometry alone.
    Geometry,
    /// Statics alone, for a decision known free of interference and of the
    /// beams at the node.
    Statics,
}

impl Checks {
    /// Whether the robot's boxes are tested (interference, the beams).
    fn boxes(self) -> bool {
        matches!(self, Checks::All | Checks::Geometry)
    }

    /// Whether statics is tested (when the setup has gravity).
    fn statics(self) -> bool {
        matches!(self, Checks::All | Checks::Statics)
    }
}

/// The last leg-B angle frame computed by [`NodeProblem::feasible_cached`],
/// with its setup and (φ1B, αB); valid for every node of that setup.
#[derive(Debug, Clone, Default)]
pub(crate) struct FrameCache {
    /// (the setup's address, φ1B, αB): frames depend on the orientation.
    key: Option<(usize, f64, f64)>,
    frame: Option<AngleFrame>,
}

/// One value of φ1B with what the IK needs of it: its sine and cosine, leg
/// B's body axis w = R d(φ1B) in {A}, and the mechanism interval I(φ1B).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Phi1 {
    pub(crate) phi: f64,
    s: f64,
    c: f64,
    w: Vector3<f64>,
    interval: Interval,
}

/// One value of φ2B with its sine, cosine and mechanism interval I(φ2B).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Phi2 {
    pub(crate) phi: f64,
    s: f64,
    c: f64,
    interval: Interval,
}

/// The IK of one pose on one branch, ready to test many decision points.
pub(crate) struct NodeProblem<'a> {
    pub(crate) setup: &'a BranchSetup<'a>,
    pub(crate) position: Vector3<f64>,
    pub(super) foot_b: Obb,
    /// Whether foot B's box alone rules out every posture: it meets foot A's
    /// box, or it penetrates a beam.
    pub(super) blocked: bool,
    /// The beams that foot B, body B and the hip can reach here.
    pub(super) pieces: NodePieces,
    /// Case 2: sin θA = −p_z/t, constant along ψB.
    pub(super) sin_ta: f64,
    /// Case 2: t cos θA (cm), constant along ψB (the hip height is p_z).
    pub(crate) hip_offset: f64,
}

/// Leg A's numbers at a candidate that passed the geometric tests (frame
/// {A}): sin θA and cos θA, hip pivot A (cm), (sin, cos) of φ1A and φ2A,
/// ψA (cm).
#[derive(Debug, Clone, Copy)]
pub(super) struct LegA {
    pub sin_ta: f64,
    pub cos_ta: f64,
    pub hip: Vector3<f64>,
    pub sc: [[f64; 2]; 2],
    pub psi: f64,
}

impl<'a> NodeProblem<'a> {
    /// φ_max, the passive-joint limit (rad).
    pub(crate) fn phi_max(&self) -> f64 {
        self.setup.phi_max
    }

    /// Where searches put a joint "at its limit" (rad): 1e-6 rad inside
    /// φ_max, so that the f32 rounding of stored witnesses stays within it.
    pub(crate) fn face(&self) -> f64 {
        self.setup.phi_max - FACE_INSET
    }

    /// αB fixed by the orientation (case 1), `None` in case 2.
    pub(crate) fn fixed_alpha_b(&self) -> Option<f64> {
        self.setup.fixed.map(|f| f.0)
    }

    /// w_z, the z component (in {A}) of leg B's body axis w = R·d(φ1B) at
    /// φ1B (rad): how ψB moves hip pivot B out of the plane z_A = p_z.
    pub(crate) fn leg_b_axis_z(&self, phi1_b: f64) -> f64 {
        let r = &self.setup.rotation;
        let (s, c) = phi1_b.sin_cos();
        -s * r[(2, 0)] + c * r[(2, 1)]
    }

    /// Whether the feet boxes of this node interfere: then R_σ is empty.
    pub(crate) fn blocked(&self) -> bool {
        self.blocked
    }

    /// The decision with αB replaced by the fixed value in case 1.
    pub(crate) fn normalise(&self, dv: Decision) -> Decision {
        Decision {
            alpha_b: self.fixed_alpha_b().unwrap_or(dv.alpha_b),
            ..dv
        }
    }

    /// The exact interval of ψB (cm) that leg B's limits and the hip reach
    /// (|sin θA| ≤ 1) allow at (φ1B, αB); empty when leg B's angles are out
    /// of limits.
    pub(crate) fn psi_b_interval(&self, phi1_b: f64, alpha_b: f64) -> Interval {
        match self.angle_frame(phi1_b, alpha_b) {
            Some(f) => self.leg_b_and_hip(&f),
            None => Interval::EMPTY,
        }
    }

    /// Whether `dv` is feasible: both legs within limits, no interference.
    pub(crate) fn feasible(&self, dv: &Decision) -> bool {
        self.check(dv, Checks::All)
    }

    /// Whether `dv` passes every constraint but statics: both legs within
    /// limits, no interference, no beam. Without gravity, [`Self::feasible`].
    pub(crate) fn feasible_geometrically(&self, dv: &Decision) -> bool {
        self.check(dv, Checks::Geometry)
    }

    /// The limits and statics at `dv`, known free of interference and beams.
    pub(crate) fn holds(&self, dv: &Decision) -> bool {
        self.check(dv, Checks::Statics)
    }

    /// Whether the setup has gravity: statics is then a constraint.
    pub(crate) fn under_gravity(&self) -> bool {
        self.setup.support.is_some()
    }

    /// The posture at `dv` when it is feasible (both legs within limits, no
    /// interference), else `None`.
    pub(crate) fn evaluate(&self, dv: &Decision) -> Option<Posture> {
        if self.check(dv, Checks::All) {
            self.solve(dv)
        } else {
            None
        }
    }

    /// The posture at `dv` when both legs are within limits, interfering or
    /// not: what a blocked motion would need if the legs could pass through
    /// each other.
    pub(crate) fn evaluate_limits(&self, dv: &Decision) -> Option<Posture> {
        if self.check(dv, Checks::Limits) {
            self.solve(dv)
        } else {
            None
        }
    }

    fn solve(&self, dv: &Decision) -> Option<Posture> {
        let pose = Pose::from_parts(
            self.position.into(),
            Rotation3::from_matrix_unchecked(self.setup.rotation),
        );
        InverseKinematics::new(self.setup.robot, &pose)
            .branch(self.setup.branch)
            .solve(&self.normalise(*dv))
            .ok()
    }

    fn check(&self, dv: &Decision, checks: Checks) -> bool {
        if checks != Checks::Limits && self.blocked {
            return false;
        }
        let alpha_b = self.fixed_alpha_b().unwrap_or(dv.alpha_b);
        match self.angle_frame(dv.phi1_b, alpha_b) {
            Some(f) => self.leg_b_and_hip(&f).contains(dv.psi_b) && self.rest(&f, dv.psi_b, checks),
            None => false,
        }
    }

    /// [`NodeProblem::feasible`] reusing the angle frame in `cache` when the
    /// decision has the same (φ1B, αB) as the last one (frames do not depend
    /// on the node): the continuation tests the same copied witness at node
    /// after node.
    pub(crate) fn feasible_cached(&self, dv: &Decision, cache: &mut FrameCache) -> bool {
        self.cached(dv, cache, Checks::All)
    }

    /// [`NodeProblem::feasible_cached`] for a decision known free of
    /// interference and of the beams at this node (a witness of the same
    /// structure without gravity): the limits and statics alone.
    pub(crate) fn holds_cached(&self, dv: &Decision, cache: &mut FrameCache) -> bool {
        self.cached(dv, cache, Checks::Statics)
    }

    fn cached(&self, dv: &Decision, cache: &mut FrameCache, checks: Checks) -> bool {
        if self.blocked {
            return false;
        }
        let alpha_b = self.fixed_alpha_b().unwrap_or(dv.alpha_b);
        let key = (std::ptr::from_ref(self.setup) as usize, dv.phi1_b, alpha_b);
        if cache.key != Some(key) {
            cache.frame = self.angle_frame(dv.phi1_b, alpha_b);
            cache.key = Some(key);
        }
        match &cache.frame {
            Some(f) => self.leg_b_and_hip(f).contains(dv.psi_b) && self.rest(f, dv.psi_b, checks),
            None => false,
        }
    }

    /// [`NodeProblem::feasible`] at (frame, ψB) when ψB is already known to
    /// satisfy leg B's limits and the hip reach.
    #[inline]
    pub(crate) fn feasible_in(&self, f: &AngleFrame, psi_b: f64) -> bool {
        !self.blocked && self.rest(f, psi_b, Checks::All)
    }

    /// Leg B's angles within limits: the frame of (φ1B, αB), else `None`.
    #[inline]
    pub(crate) fn angle_frame(&self, phi1_b: f64, alpha_b: f64) -> Option<AngleFrame> {
        let (one, two) = self.leg_b_angles(phi1_b, alpha_b)?;
        Some(self.frame(&one, &two))
    }

    /// φ1B and φ2B = αB − φ1B (wrapped) with their trigonometry, when both
    /// are within leg B's limits.
    #[inline]
    pub(crate) fn leg_b_angles(&self, phi1_b: f64, alpha_b: f64) -> Option<(Phi1, Phi2)> {
        let phi1_b = wrap(phi1_b);
        if phi1_b.abs() > self.setup.phi_max {
            return None;
        }
        let phi2_b = wrap(alpha_b - phi1_b);
        if phi2_b.abs() > self.setup.phi_max {
            return None;
        }
        Some((self.phi1(phi1_b), self.phi2(phi2_b)))
    }

    /// φ1B (rad, already within limits) with its trigonometry and interval.
    pub(crate) fn phi1(&self, phi: f64) -> Phi1 {
        let (s, c) = phi.sin_cos();
        let r = &self.setup.rotation;
        Phi1 {
            phi,
            s,
            c,
            w: Vector3::new(
                -r[(0, 0)] * s + r[(0, 1)] * c,
                -r[(1, 0)] * s + r[(1, 1)] * c,
                -r[(2, 0)] * s + r[(2, 1)] * c,
            ),
            interval: psi_interval_sc(self.setup.robot, s, c),
        }
    }

    /// φ2B (rad, already within limits) with its trigonometry and interval.
    pub(crate) fn phi2(&self, phi: f64) -> Phi2 {
        let (s, c) = phi.sin_cos();
        Phi2 {
            phi,
            s,
            c,
            interval: psi_interval_sc(self.setup.robot, s, c),
        }
    }

    /// The frame of (φ1B, φ2B): αB = φ1B + φ2B, u = R d(αB), the hip axis.
    #[inline]
    pub(crate) fn frame(&self, one: &Phi1, two: &Phi2) -> AngleFrame {
        let hip = match self.setup.fixed {
            Some((_, hip)) => hip,
            None => {
                let (sb, cb) = (one.s * two.c + one.c * two.s, one.c * two.c - one.s * two.s);
                let r = &self.setup.rotation;
                let u = Vector3::new(
                    -r[(0, 0)] * sb + r[(0, 1)] * cb,
                    -r[(1, 0)] * sb + r[(1, 1)] * cb,
                    0.0,
                );
                hip_direction(&u)
            }
        };
        AngleFrame {
            s2: two.s,
            c2: two.c,
            s1: one.s,
            c1: one.c,
            w: one.w,
            hip,
            leg_b: length_interval(self.setup.robot, &one.interval, &two.interval),
        }
    }

    /// Leg B's exact ψB interval intersected with the hip reach.
    #[inline]
    pub(crate) fn leg_b_and_hip(&self, f: &AngleFrame) -> Interval {
        let pz = self.position.z;
        let hip = if f.w.z.abs() < FLAT_AXIS {
            if pz.abs() <= self.setup.t {
                Interval::EVERYTHING
            } else {
                Interval::EMPTY
            }
        } else {
            let a = (-self.setup.t - pz) / f.w.z;
            let b = (self.setup.t - pz) / f.w.z;
            Interval::new(a.min(b), a.max(b))
        };
        f.leg_b.intersect(&hip)
    }

    /// Leg A's limits and the further `checks`, at a ψB that already
    /// satisfies leg B's limits and the hip reach.
    #[inline]
    fn rest(&self, f: &AngleFrame, psi_b: f64, checks: Checks) -> bool {
        let p = &self.position;
        // t cos θA: constant in case 2, where the hip height is p_z.
        let (sin_ta, hip_offset) = if self.setup.fixed.is_none() {
            (self.sin_ta, self.hip_offset)
        } else {
            let sin_ta = -(p.z + psi_b * f.w.z) / self.setup.t;
            if sin_ta.abs() > 1.0 {
                return false;
            }
            (
                sin_ta,
                self.setup.t * self.setup.sigma2 * (1.0 - sin_ta * sin_ta).sqrt(),
            )
        };
        let qx = p.x + psi_b * f.w.x - hip_offset * f.hip[0];
        let qy = p.y + psi_b * f.w.y - hip_offset * f.hip[1];
        let psi_a2 = qx * qx + qy * qy;
        // Leg A's length within the range of any leg before its angles.
        let [lo2, hi2] = self.setup.psi_range2;
        if !(lo2..=hi2).contains(&psi_a2) {
            return false;
        }
        let psi_a = psi_a2.sqrt();
        // d(φ1A) = Q/|Q| = (−sin φ1A, cos φ1A).
        let inv = 1.0 / psi_a;
        let (s1a, c1a) = (-qx * inv, qy * inv);
        if c1a < self.setup.cos_phi_max {
            return false;
        }
        // φ2A = αA − φ1A.
        let (ca, sa) = (f.hip[0], f.hip[1]);
        let c2a = ca * c1a + sa * s1a;
        if c2a < self.setup.cos_phi_max {
            return false;
        }
        let s2a = sa * c1a - ca * s1a;
        // Leg A's exact interval h + I(φ1A) ⊕ I(φ2A), one end at a time.
        let robot = self.setup.robot;
        let (sc1, sc2) = ([s1a, c1a], [s2a, c2a]);
        if psi_a > length_upper_sc(robot, sc1, sc2) || psi_a < length_lower_sc(robot, sc1, sc2) {
            return false;
        }
        if checks == Checks::Limits {
            return true;
        }
        if checks.boxes() {
            let (body_a, body_b) = self.bodies(f, psi_b, [s1a, c1a], psi_a);
            if self.legs_interfere(&body_a, &body_b) {
                return false;
            }
            let hip = || {
                let theta = [hip_offset / self.setup.t, sin_ta];
                Obb::hip(robot, &Vector3::new(qx, qy, 0.0), &hip_axes(theta, f.hip))
            };
            let feet = [&self.setup.foot_a, &self.foot_b];
            if self
                .pieces
                .robot_hits(&self.setup.pieces, feet, &body_a, &body_b, hip)
            {
                return false;
            }
        }
        let Some(support) = self.setup.support.filter(|_| checks.statics()) else {
            return true;
        };
        let leg_a = LegA {
            sin_ta,
            cos_ta: hip_offset / self.setup.t,
            hip: Vector3::new(qx, qy, 0.0),
            sc: [[s1a, c1a], [s2a, c2a]],
            psi: psi_a,
        };
        self.holds_statically(support, f, psi_b, &leg_a)
    }

    /// The body boxes of legs A and B (frame {A}).
    #[inline]
    fn bodies(&self, f: &AngleFrame, psi_b: f64, sc_a: [f64; 2], psi_a: f64) -> (Obb, Obb) {
        let half_xz = self.setup.body_half_xz;
        let [s1a, c1a] = sc_a;
        let body_a = Obb::body_with(half_xz, &Vector3::zeros(), &z_rotation_sc(s1a, c1a), psi_a);
        let body_b = Obb::body_with(
            half_xz,
            &self.position,
            &(self.setup.rotation * z_rotation_sc(f.s1, f.c1)),
            psi_b,
        );
        (body_a, body_b)
    }

    /// The box tests of the three inter-leg pairs that move (the feet pair
    /// is decided per node).
    #[inline]
    fn legs_interfere(&self, body_a: &Obb, body_b: &Obb) -> bool {
        // The bodies first: near the workspace edge they collide most often.
        body_a.intersects(body_b)
            || body_a.intersects(&self.foot_b)
            || self.setup.foot_a.intersects(body_b)
    }
}
