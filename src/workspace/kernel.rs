//! The feasibility test of one decision point at one (node, branch): the
//! kernel shared by every search (Monte Carlo, the fast method, trajectories,
//! barrier inspection).
//!
//! Decision variables are (φ1B, ψB) in case 1 and (φ1B, αB, ψB) in case 2
//! (radians, cm). The test follows `MODEL.md` exactly but works with unit
//! vectors instead of angles: after the sines and cosines of φ1B and φ2B,
//! no trigonometric function is evaluated (αA, φ1A and φ2A are tested through
//! their cosines, |φ| ≤ φ_max ⟺ cos φ ≥ cos φ_max), and the cheapest
//! rejections come first: leg B's angles, leg B's length, the hip reach, leg
//! A, then the box tests (the feet pair is decided once per node).

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::Rng;
use rand::rngs::SmallRng;

use crate::collision::Obb;
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::mechanism::{Interval, leg_length_range, psi_interval_sc, psi_lower_sc, psi_upper_sc};
use crate::robot::Robot;

/// The empty interval.
const EMPTY: Interval = Interval::new(f64::INFINITY, f64::NEG_INFINITY);

/// Slack (cm) by which the necessary conditions of [`NodeProblem::narrowed_psi_b`]
/// are loosened, so rounding never removes a feasible ψB.
const NARROWING_SLACK: f64 = 1e-6;

/// Width (cm) of the band at the ends of a narrowed ψB interval where edge
/// draws fall.
const EDGE_BAND: f64 = 0.05;

/// How far inside φ_max the searches sample a joint at its limit (rad).
const FACE_INSET: f64 = 1e-6;

/// Wraps an angle (rad) into (−π, π] with at most one addition in the usual
/// case (|angle| < 3π), falling back to the general formula.
#[inline]
fn wrap(angle: f64) -> f64 {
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
struct AngleFrame {
    /// sin, cos of φ1B.
    s1: f64,
    c1: f64,
    /// w = R d(φ1B): leg B's body axis in {A}.
    w: Vector3<f64>,
    /// (cos αA, sin αA): leg A's hip axis in {A}.
    hip: [f64; 2],
    /// Leg B's exact ψB interval h + I(φ1B) ⊕ I(φ2B) (cm).
    leg_b: Interval,
}

/// The last leg-B angle frame computed by [`NodeProblem::feasible_cached`],
/// with its (φ1B, αB); valid for every node of one [`BranchSetup`].
#[derive(Debug, Clone, Default)]
pub(crate) struct FrameCache {
    key: Option<(f64, f64)>,
    frame: Option<AngleFrame>,
}

/// One value of φ1B with what the IK needs of it: its sine and cosine, leg
/// B's body axis w = R d(φ1B) in {A}, and the mechanism interval I(φ1B).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Phi1 {
    phi: f64,
    s: f64,
    c: f64,
    w: Vector3<f64>,
    interval: Interval,
}

/// One value of φ2B with its sine, cosine and mechanism interval I(φ2B).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Phi2 {
    phi: f64,
    s: f64,
    c: f64,
    interval: Interval,
}

/// How a candidate's ψB is drawn in the narrowed interval J (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PsiDraw {
    /// Uniformly in J.
    Uniform,
    /// Within [`EDGE_BAND`] of both ends of every piece of J, then
    /// uniformly in J: up to five candidates sharing one computation of the
    /// angles. At the ends a constraint is active (leg B's length, a joint
    /// of leg A at its limit, leg A fully stretched or folded), and near the
    /// edge of the workspace R_σ is often a sliver along such a constraint.
    Ends,
    /// Uniformly in J ∩ [centre − radius, centre + radius] when that is not
    /// empty (continuation from a neighbour's ψB), else in J.
    Near {
        /// Centre of the window (cm).
        centre: f64,
        /// Half-width of the window (cm).
        radius: f64,
    },
}

/// Everything of the IK that depends on the orientation and the branch but
/// not on foot B's position: shared by every node of a slice.
#[derive(Debug, Clone, Copy)]
pub struct BranchSetup<'a> {
    robot: &'a Robot,
    branch: Branch,
    rotation: Matrix3<f64>,
    sigma2: f64,
    /// Case 1: αB and the hip direction (cos αA, sin αA), fixed by R.
    fixed: Option<(f64, [f64; 2])>,
    phi_max: f64,
    cos_phi_max: f64,
    t: f64,
    /// Range of any leg length over all feasible legs (cm).
    psi_range: Interval,
    /// The squares of that range widened by [`NARROWING_SLACK`] (cm²).
    psi_range2: [f64; 2],
    foot_a: Obb,
    /// Foot B's box in foot B's frame.
    foot_b_local: Obb,
    /// Half-extents (x, z) of the body boxes (cm); y is ψ/2.
    body_half_xz: [f64; 2],
}

impl<'a> BranchSetup<'a> {
    /// Prepares orientation `rotation` (foot B in {A}, a rotation matrix) on
    /// `branch`.
    pub fn new(robot: &'a Robot, rotation: &Matrix3<f64>, branch: Branch) -> Self {
        BranchSetup::with_psi_range(robot, rotation, branch, leg_length_range(robot))
    }

    /// [`BranchSetup::new`] with `psi_range` = [`leg_length_range`] of the
    /// robot already computed.
    pub fn with_psi_range(
        robot: &'a Robot,
        rotation: &Matrix3<f64>,
        branch: Branch,
        psi_range: Interval,
    ) -> Self {
        let pose = Pose::from_parts(
            Vector3::zeros().into(),
            Rotation3::from_matrix_unchecked(*rotation),
        );
        let fixed = InverseKinematics::new(robot, &pose)
            .branch(branch)
            .fixed_alpha_b()
            .map(|alpha_b| {
                let u = rotation * crate::kinematics::d(alpha_b);
                (alpha_b, hip_direction(&u))
            });
        let c = &robot.collision;
        let foot = Obb {
            centre: Vector3::new(0.0, -0.5 * c.foot_height, 0.0),
            axes: Matrix3::identity(),
            half_extents: Vector3::new(
                0.5 * robot.geometry.p,
                0.5 * c.foot_height,
                0.5 * c.foot_depth,
            ),
        };
        let phi_max = robot.phi_max();
        BranchSetup {
            robot,
            branch,
            rotation: *rotation,
            sigma2: if branch.sigma2 < 0 { -1.0 } else { 1.0 },
            fixed,
            phi_max,
            cos_phi_max: phi_max.cos(),
            t: robot.geometry.t,
            psi_range,
            psi_range2: [
                (psi_range.lo - NARROWING_SLACK).max(0.0).powi(2),
                (psi_range.hi + NARROWING_SLACK).powi(2),
            ],
            foot_a: foot,
            foot_b_local: foot,
            body_half_xz: [0.5 * c.body_width, 0.5 * c.body_depth],
        }
    }

    /// True in case 2 (parallel planes of motion): αB is a decision variable.
    pub fn is_parallel(&self) -> bool {
        self.fixed.is_none()
    }

    /// The robot.
    pub fn robot(&self) -> &'a Robot {
        self.robot
    }

    /// Range of any leg length ψ over all feasible legs (cm): Monte Carlo's
    /// ψB range.
    pub fn psi_range(&self) -> Interval {
        self.psi_range
    }

    /// The problem of the node where foot B's pivot is at `position` (cm, {A}).
    pub fn node(&'a self, position: &Vector3<f64>) -> NodeProblem<'a> {
        let foot_b = Obb {
            centre: position + self.rotation * self.foot_b_local.centre,
            axes: self.rotation,
            half_extents: self.foot_b_local.half_extents,
        };
        let sin_ta = -position.z / self.t;
        NodeProblem {
            setup: self,
            position: *position,
            feet_interfere: self.foot_a.intersects(&foot_b),
            foot_b,
            hip_offset: self.t * self.sigma2 * (1.0 - sin_ta * sin_ta).max(0.0).sqrt(),
        }
    }
}

/// The IK of one pose on one branch, ready to test many decision points.
pub struct NodeProblem<'a> {
    setup: &'a BranchSetup<'a>,
    position: Vector3<f64>,
    foot_b: Obb,
    /// Whether the feet pair interferes (then no posture is feasible).
    feet_interfere: bool,
    /// Case 2: t cos θA (cm), constant along ψB (the hip height is p_z).
    hip_offset: f64,
}

impl<'a> NodeProblem<'a> {
    /// φ_max, the passive-joint limit (rad).
    pub fn phi_max(&self) -> f64 {
        self.setup.phi_max
    }

    /// Where searches put a joint "at its limit" (rad): 1e-6 rad inside
    /// φ_max, so that the f32 rounding of stored witnesses stays within it.
    pub fn face(&self) -> f64 {
        self.setup.phi_max - FACE_INSET
    }

    /// αB fixed by the orientation (case 1), `None` in case 2.
    pub fn fixed_alpha_b(&self) -> Option<f64> {
        self.setup.fixed.map(|f| f.0)
    }

    /// Whether the feet boxes of this node interfere: then R_σ is empty.
    pub fn feet_interfere(&self) -> bool {
        self.feet_interfere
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
        match self.angle_frame(phi1_b, alpha_b) {
            Some(f) => self.leg_b_and_hip(&f),
            None => EMPTY,
        }
    }

    /// A subset (one or two intervals) of [`NodeProblem::psi_b_interval`]
    /// that still holds every feasible ψB at the frame's (φ1B, αB).
    ///
    /// In case 2 the hip height does not depend on ψB, so hip A moves on a
    /// line, Q(ψB) = c + ψB w (cm, in {A}), and three necessary conditions
    /// of leg A are solved exactly along it: min ψ ≤ |Q| ≤ max ψ, and (when
    /// φ_max ≤ 90°) Q·y_A ≥ 0 and Q·d(αA) ≥ 0, i.e. cos φ1A ≥ 0 and
    /// cos φ2A ≥ 0.
    fn narrowed_psi_b(&self, f: &AngleFrame) -> Pieces {
        let mut range = self.leg_b_and_hip(f);
        if range.is_empty() || self.setup.fixed.is_some() || f.w.z.abs() >= 1e-12 {
            return Pieces::one(range);
        }
        let p = &self.position;
        let tau = self.hip_offset;
        let c = [p.x - tau * f.hip[0], p.y - tau * f.hip[1]];
        let w = [f.w.x, f.w.y];
        if self.setup.phi_max <= 0.5 * PI + 1e-12 {
            range = range.intersect(&half_line(c[1], w[1]));
            if range.is_empty() {
                return Pieces::one(range);
            }
            let d_alpha_a = [-f.hip[1], f.hip[0]];
            range = range.intersect(&half_line(
                c[0] * d_alpha_a[0] + c[1] * d_alpha_a[1],
                w[0] * d_alpha_a[0] + w[1] * d_alpha_a[1],
            ));
            if range.is_empty() {
                return Pieces::one(range);
            }
        }
        let line = Line::new(c, w);
        let range = range.intersect(&line.chord(self.setup.psi_range.hi + NARROWING_SLACK));
        if range.is_empty() {
            return Pieces::one(range);
        }
        Pieces::one(range).minus(&line.chord(self.setup.psi_range.lo - NARROWING_SLACK))
    }

    /// Whether `dv` is feasible: both legs within limits, no interference.
    pub fn feasible(&self, dv: &Decision) -> bool {
        self.check(dv, true)
    }

    /// The posture at `dv` when it is feasible (both legs within limits, no
    /// interference), else `None`.
    pub fn evaluate(&self, dv: &Decision) -> Option<Posture> {
        if self.check(dv, true) {
            self.solve(dv)
        } else {
            None
        }
    }

    /// The posture at `dv` when both legs are within limits, interfering or
    /// not: what a blocked motion would need if the legs could pass through
    /// each other.
    pub fn evaluate_limits(&self, dv: &Decision) -> Option<Posture> {
        if self.check(dv, false) {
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

    fn check(&self, dv: &Decision, interference: bool) -> bool {
        if interference && self.feet_interfere {
            return false;
        }
        let alpha_b = self.fixed_alpha_b().unwrap_or(dv.alpha_b);
        match self.angle_frame(dv.phi1_b, alpha_b) {
            Some(f) => {
                self.leg_b_and_hip(&f).contains(dv.psi_b) && self.rest(&f, dv.psi_b, interference)
            }
            None => false,
        }
    }

    /// [`NodeProblem::feasible`] reusing the angle frame in `cache` when the
    /// decision has the same (φ1B, αB) as the last one (frames do not depend
    /// on the node): the continuation tests the same copied witness at node
    /// after node.
    pub(crate) fn feasible_cached(&self, dv: &Decision, cache: &mut FrameCache) -> bool {
        if self.feet_interfere {
            return false;
        }
        let alpha_b = self.fixed_alpha_b().unwrap_or(dv.alpha_b);
        let key = (dv.phi1_b, alpha_b);
        if cache.key != Some(key) {
            cache.frame = self.angle_frame(dv.phi1_b, alpha_b);
            cache.key = Some(key);
        }
        match &cache.frame {
            Some(f) => self.leg_b_and_hip(f).contains(dv.psi_b) && self.rest(f, dv.psi_b, true),
            None => false,
        }
    }

    /// [`NodeProblem::feasible`] at (frame, ψB) when ψB is already known to
    /// satisfy leg B's limits and the hip reach.
    #[inline]
    fn feasible_in(&self, f: &AngleFrame, psi_b: f64) -> bool {
        !self.feet_interfere && self.rest(f, psi_b, true)
    }

    /// Leg B's angles within limits: the frame of (φ1B, αB), else `None`.
    #[inline]
    fn angle_frame(&self, phi1_b: f64, alpha_b: f64) -> Option<AngleFrame> {
        let (one, two) = self.leg_b_angles(phi1_b, alpha_b)?;
        Some(self.frame(&one, &two))
    }

    /// φ1B and φ2B = αB − φ1B (wrapped) with their trigonometry, when both
    /// are within leg B's limits.
    #[inline]
    fn leg_b_angles(&self, phi1_b: f64, alpha_b: f64) -> Option<(Phi1, Phi2)> {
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
    fn frame(&self, one: &Phi1, two: &Phi2) -> AngleFrame {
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
        let sum = one.interval.minkowski_sum(&two.interval);
        let h = self.setup.robot.geometry.h;
        AngleFrame {
            s1: one.s,
            c1: one.c,
            w: one.w,
            hip,
            leg_b: Interval::new(sum.lo + h, sum.hi + h),
        }
    }

    /// Leg B's exact ψB interval intersected with the hip reach.
    #[inline]
    fn leg_b_and_hip(&self, f: &AngleFrame) -> Interval {
        let pz = self.position.z;
        let hip = if f.w.z.abs() < 1e-15 {
            if pz.abs() <= self.setup.t {
                Interval::new(f64::NEG_INFINITY, f64::INFINITY)
            } else {
                EMPTY
            }
        } else {
            let a = (-self.setup.t - pz) / f.w.z;
            let b = (self.setup.t - pz) / f.w.z;
            Interval::new(a.min(b), a.max(b))
        };
        f.leg_b.intersect(&hip)
    }

    /// Leg A's limits and (optionally) the box tests, at a ψB that already
    /// satisfies leg B's limits and the hip reach.
    #[inline]
    fn rest(&self, f: &AngleFrame, psi_b: f64, interference: bool) -> bool {
        let p = &self.position;
        // t cos θA: constant in case 2, where the hip height is p_z.
        let hip_offset = if self.setup.fixed.is_none() {
            self.hip_offset
        } else {
            let sin_ta = -(p.z + psi_b * f.w.z) / self.setup.t;
            if sin_ta.abs() > 1.0 {
                return false;
            }
            self.setup.t * self.setup.sigma2 * (1.0 - sin_ta * sin_ta).sqrt()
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
        let (robot, h) = (self.setup.robot, self.setup.robot.geometry.h);
        if psi_a > psi_upper_sc(robot, s1a, c1a) + psi_upper_sc(robot, s2a, c2a) + h
            || psi_a < psi_lower_sc(robot, s1a, c1a) + psi_lower_sc(robot, s2a, c2a) + h
        {
            return false;
        }
        !interference || !self.legs_interfere(f, psi_b, [s1a, c1a], psi_a)
    }

    /// The body boxes of legs A and B (frame {A}).
    #[inline]
    fn bodies(&self, f: &AngleFrame, psi_b: f64, sc_a: [f64; 2], psi_a: f64) -> (Obb, Obb) {
        let [hx, hz] = self.setup.body_half_xz;
        let [s1a, c1a] = sc_a;
        let body_a = Obb {
            centre: Vector3::new(-0.5 * psi_a * s1a, 0.5 * psi_a * c1a, 0.0),
            axes: z_rotation(s1a, c1a),
            half_extents: Vector3::new(hx, 0.5 * psi_a, hz),
        };
        let body_b = Obb {
            centre: self.position + 0.5 * psi_b * f.w,
            axes: self.setup.rotation * z_rotation(f.s1, f.c1),
            half_extents: Vector3::new(hx, 0.5 * psi_b, hz),
        };
        (body_a, body_b)
    }

    /// The box tests of the three pairs that move (the feet pair is fixed).
    #[inline]
    fn legs_interfere(&self, f: &AngleFrame, psi_b: f64, sc_a: [f64; 2], psi_a: f64) -> bool {
        let (body_a, body_b) = self.bodies(f, psi_b, sc_a, psi_a);
        // The bodies first: near the workspace edge they collide most often.
        body_a.intersects(&body_b)
            || body_a.intersects(&self.foot_b)
            || self.setup.foot_a.intersects(&body_b)
    }

    /// Completes (φ1B, αB) with a ψB drawn as `draw` says and tests it: the
    /// witness decision (rounded to f32) when feasible, `None` also when
    /// leg B's angles are out of limits.
    pub(crate) fn try_angles(
        &self,
        phi1_b: f64,
        alpha_b: f64,
        draw: PsiDraw,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let (one, two) = self.leg_b_angles(phi1_b, alpha_b)?;
        self.candidate(&one, &two, draw, rng)
    }

    /// The frame of (φ1B, φ2B) and its narrowed ψB range, `None` when empty.
    #[inline]
    fn frame_and_range(&self, one: &Phi1, two: &Phi2) -> Option<(AngleFrame, Pieces)> {
        let f = self.frame(one, two);
        let range = self.narrowed_psi_b(&f);
        (!range.is_empty()).then_some((f, range))
    }

    /// One candidate at (φ1B, φ2B) given with their trigonometry, ψB drawn
    /// in the narrowed interval J as `draw` says. A candidate that passes is
    /// rounded to f32 and checked again by [`NodeProblem::feasible`].
    pub(crate) fn candidate(
        &self,
        one: &Phi1,
        two: &Phi2,
        draw: PsiDraw,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let (f, range) = self.frame_and_range(one, two)?;
        let psi_b = match draw {
            PsiDraw::Uniform => range.draw(rng),
            PsiDraw::Ends => {
                // Both ends of every piece, then one uniform draw.
                for r in range.0.iter().filter(|r| !r.is_empty()) {
                    let depth = EDGE_BAND.min(r.width());
                    for psi_b in [
                        r.lo + rng.random::<f64>() * depth,
                        r.hi - rng.random::<f64>() * depth,
                    ] {
                        if let Some(dv) = self.verified(one, two, &f, psi_b) {
                            return Some(dv);
                        }
                    }
                }
                range.draw(rng)
            }
            PsiDraw::Near { centre, radius } => {
                let window = range.intersect(&Interval::new(centre - radius, centre + radius));
                if window.is_empty() {
                    range.draw(rng)
                } else {
                    window.draw(rng)
                }
            }
        };
        self.verified(one, two, &f, psi_b)
    }

    /// The rounded decision at (φ1B, φ2B, ψB) when the screening at full
    /// precision and the check of the rounded decision both pass.
    #[inline]
    fn verified(&self, one: &Phi1, two: &Phi2, f: &AngleFrame, psi_b: f64) -> Option<Decision> {
        if !self.feasible_in(f, psi_b) {
            return None;
        }
        let dv = Decision {
            phi1_b: round(one.phi),
            psi_b: round(psi_b),
            alpha_b: self
                .fixed_alpha_b()
                .unwrap_or_else(|| round(wrap(one.phi + two.phi))),
        };
        self.feasible(&dv).then_some(dv)
    }

    /// The candidates of the stratified search at one point (φ1B, φ2B),
    /// given with their trigonometry: ψB drawn uniformly in the narrowed
    /// interval J of [`NodeProblem::narrowed_psi_b`], which holds every
    /// feasible ψB. The number of draws has expectation `weight`·|J|/W (at
    /// least `min_draws`), W = Monte Carlo's ψB range: `weight` draws per
    /// full-length interval. A candidate that passes is rounded to f32 and
    /// checked again by [`NodeProblem::feasible`] before it is returned.
    pub(crate) fn try_cell(
        &self,
        one: &Phi1,
        two: &Phi2,
        weight: f64,
        min_draws: u32,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let (f, range) = self.frame_and_range(one, two)?;
        let expected = weight * range.width() / self.setup.psi_range.width();
        let draws = (expected.floor() as u32 + u32::from(rng.random::<f64>() < expected.fract()))
            .max(min_draws);
        for _ in 0..draws {
            let psi_b = range.draw(rng);
            if let Some(dv) = self.verified(one, two, &f, psi_b) {
                return Some(dv);
            }
        }
        None
    }

    /// [`NodeProblem::try_cell`] at (φ1B, αB) given as angles (rad), `None`
    /// when leg B's angles are out of limits.
    pub(crate) fn try_point(
        &self,
        phi1_b: f64,
        alpha_b: f64,
        weight: f64,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let (one, two) = self.leg_b_angles(phi1_b, alpha_b)?;
        self.try_cell(&one, &two, weight, 0, rng)
    }

    /// Draws (φ1B, αB) uniformly over leg B's angle limits and ψB uniformly
    /// in its exact interval; `None` when that interval is empty.
    pub(crate) fn draw_reduced(&self, rng: &mut SmallRng) -> Option<Decision> {
        let phi1_b = rng.random_range(-self.setup.phi_max..=self.setup.phi_max);
        let alpha_b = match self.fixed_alpha_b() {
            Some(a) => a,
            None => phi1_b + rng.random_range(-self.setup.phi_max..=self.setup.phi_max),
        };
        self.draw_psi(phi1_b, alpha_b, None, rng)
    }

    /// Completes (φ1B, αB) with a ψB drawn in its exact interval, within
    /// `near = (centre, radius)` when that window meets the interval. The
    /// decision is rounded to f32, as witnesses are stored.
    pub(crate) fn draw_psi(
        &self,
        phi1_b: f64,
        alpha_b: f64,
        near: Option<(f64, f64)>,
        rng: &mut SmallRng,
    ) -> Option<Decision> {
        let (phi1_b, alpha_b) = (round(wrap(phi1_b)), round(wrap(alpha_b)));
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
        Some(Decision {
            phi1_b,
            psi_b: round(draw_in(range, rng)),
            alpha_b: self.fixed_alpha_b().unwrap_or(alpha_b),
        })
    }
}

/// (cos αA, sin αA) from u = R d(αB): αA = atan2(−u_x, u_y).
#[inline]
fn hip_direction(u: &Vector3<f64>) -> [f64; 2] {
    let inv = 1.0 / (u.x * u.x + u.y * u.y).sqrt();
    [u.y * inv, -u.x * inv]
}

/// Rz from its sine and cosine.
#[inline]
fn z_rotation(s: f64, c: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rounds to f32, the precision of stored witnesses.
#[inline]
pub(crate) fn round(x: f64) -> f64 {
    f64::from(x as f32)
}

/// A uniform draw in a non-empty interval (its lower end when it is a point).
#[inline]
pub(crate) fn draw_in(range: Interval, rng: &mut SmallRng) -> f64 {
    if range.width() > 0.0 {
        rng.random_range(range.lo..=range.hi)
    } else {
        range.lo
    }
}

/// A subset of the real line made of at most two disjoint closed intervals
/// (cm): a narrowed ψB range.
#[derive(Debug, Clone, Copy)]
struct Pieces([Interval; 2]);

impl Pieces {
    fn one(range: Interval) -> Self {
        Pieces([range, EMPTY])
    }

    /// The pieces minus the open interval `hole`.
    fn minus(&self, hole: &Interval) -> Self {
        if hole.is_empty() || self.0[1].lo <= self.0[1].hi {
            // Only a single piece is ever cut (callers cut once).
            return *self;
        }
        let r = self.0[0];
        Pieces([
            Interval::new(r.lo, r.hi.min(hole.lo)),
            Interval::new(r.lo.max(hole.hi), r.hi),
        ])
    }

    fn intersect(&self, window: &Interval) -> Self {
        Pieces(self.0.map(|r| r.intersect(window)))
    }

    fn lengths(&self) -> [f64; 2] {
        self.0.map(|r| r.width().max(0.0))
    }

    fn width(&self) -> f64 {
        let [a, b] = self.lengths();
        a + b
    }

    fn is_empty(&self) -> bool {
        self.0.iter().all(Interval::is_empty)
    }

    /// A uniform draw in the (non-empty) union.
    fn draw(&self, rng: &mut SmallRng) -> f64 {
        let [a, b] = self.lengths();
        let first = if self.0[1].is_empty() {
            true
        } else if self.0[0].is_empty() {
            false
        } else {
            rng.random::<f64>() * (a + b) < a
        };
        draw_in(if first { self.0[0] } else { self.0[1] }, rng)
    }
}

/// {ψ : a + ψ b ≥ −slack}, a half-line (or everything / nothing when b = 0).
fn half_line(a: f64, b: f64) -> Interval {
    let a = a + NARROWING_SLACK;
    if b > 0.0 {
        Interval::new(-a / b, f64::INFINITY)
    } else if b < 0.0 {
        Interval::new(f64::NEG_INFINITY, -a / b)
    } else if a >= 0.0 {
        Interval::new(f64::NEG_INFINITY, f64::INFINITY)
    } else {
        EMPTY
    }
}

/// The line ψ ↦ c + ψ w in the plane of leg A (cm), prepared for chords.
struct Line {
    /// 1/|w|² (infinite when w = 0).
    inv_a: f64,
    /// (c·w)/|w|².
    b: f64,
    /// |c|².
    c2: f64,
}

impl Line {
    fn new(c: [f64; 2], w: [f64; 2]) -> Self {
        let inv_a = 1.0 / (w[0] * w[0] + w[1] * w[1]);
        let b = if inv_a.is_finite() {
            (c[0] * w[0] + c[1] * w[1]) * inv_a
        } else {
            0.0
        };
        Line {
            inv_a,
            b,
            c2: c[0] * c[0] + c[1] * c[1],
        }
    }

    /// {ψ : |c + ψ w| ≤ r}: the chord of the disk of radius r.
    fn chord(&self, r: f64) -> Interval {
        if !self.inv_a.is_finite() {
            return if self.c2 <= r * r {
                Interval::new(f64::NEG_INFINITY, f64::INFINITY)
            } else {
                EMPTY
            };
        }
        let disc = self.b * self.b - (self.c2 - r * r) * self.inv_a;
        if disc < 0.0 {
            return EMPTY;
        }
        let root = disc.sqrt();
        Interval::new(-self.b - root, -self.b + root)
    }
}
