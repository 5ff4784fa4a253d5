//! The node problem over a box of decision variables, in interval
//! arithmetic (`docs/certified.md`): every quantity of the closed-form IK
//! (`docs/model.md`, "Inverse kinematics") enclosed, and every constraint
//! tested for being *certainly violated* on the whole box.
//!
//! The decision box is (φ1B, ψB) in case 1, where αB is fixed by the
//! orientation, and (φ1B, φ2B, ψB) in case 2, where αB = φ1B + φ2B: the
//! same set as the kernel's (φ1B, αB, ψB), with leg B's angle limits built
//! into the domain.

use nalgebra::{Matrix3, Vector3};

mod centred;
mod interference;
#[cfg(test)]
mod tests;

use super::interval::Iv;
use crate::kinematics::chain;
use crate::kinematics::{Branch, Real, planes_parallel};
use crate::robot::Robot;
use crate::structure::Structure;

/// A constraint that fails on a whole box: what a certificate's leaf says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Violation {
    /// |φ2B| > φ_max (case 1, αB fixed).
    Phi2B,
    /// ψB below, above, or no interval of leg B's actuators.
    LegB,
    /// |sin θA| > 1: the hip cannot reach.
    HipReach,
    /// |φ1A| > φ_max.
    Phi1A,
    /// |φ2A| > φ_max.
    Phi2A,
    /// ψA outside h + I(φ1A) ⊕ I(φ2A).
    LegA,
    /// The feet boxes intersect (the whole node).
    Feet,
    /// A pair of the robot's boxes certainly intersects.
    Pair(PairId),
    /// A box of the robot certainly penetrates a beam (index in the
    /// structure).
    Beam(usize),
}

/// The index of `body_a/body_b` in [`Pair::ALL`].
const BODIES: u8 = 3;

/// A pair of `Pair::ALL` by index (serialisable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub struct PairId(pub u8);

impl PairId {}

/// A box of decision variables: φ1B (rad), φ2B (rad, case 2 only) and ψB
/// (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionBox {
    /// φ1B (rad).
    pub phi1_b: Iv,
    /// φ2B (rad); unused in case 1.
    pub phi2_b: Iv,
    /// ψB (cm).
    pub psi_b: Iv,
}

impl DecisionBox {
    /// Widths in the bisection's scale: degrees for the angles, cm for ψB
    /// (φ2B's 0 in case 1).
    pub(crate) fn scaled_widths(&self, parallel: bool) -> [f64; 3] {
        [
            self.phi1_b.width().to_degrees(),
            if parallel {
                self.phi2_b.width().to_degrees()
            } else {
                0.0
            },
            self.psi_b.width(),
        ]
    }

    /// The two halves across dimension `k` (0: φ1B, 1: φ2B, 2: ψB).
    pub(crate) fn bisect(&self, k: usize) -> (DecisionBox, DecisionBox) {
        let (mut a, mut b) = (*self, *self);
        match k {
            0 => (a.phi1_b, b.phi1_b) = self.phi1_b.bisect(),
            1 => (a.phi2_b, b.phi2_b) = self.phi2_b.bisect(),
            _ => (a.psi_b, b.psi_b) = self.psi_b.bisect(),
        }
        (a, b)
    }

    /// Volume in (deg, deg, cm) (deg² · cm in case 2, deg · cm in case 1).
    pub(crate) fn volume(&self, parallel: bool) -> f64 {
        let w = self.scaled_widths(parallel);
        if parallel {
            w[0] * w[1] * w[2]
        } else {
            w[0] * w[2]
        }
    }
}

/// Everything of a (node, branch) that the interval evaluation needs: the
/// pose, the branch, the robot's dimensions as point intervals.
pub struct IntervalNode<'a> {
    robot: &'a Robot,
    structure: &'a Structure,
    rotation: Matrix3<f64>,
    /// Foot B's position (cm, {A}): one node, or the hull of a block.
    position: [Iv; 3],
    sigma2: f64,
    /// Case 1 (`None`: case 2, the planes parallel): αB as an interval (its float computation enclosed) and αA.
    fixed: Option<(Iv, Iv)>,
    phi_max: f64,
    /// t, the hip link's length (cm).
    t: f64,
    /// ∂αA/∂αB in the planar case (see [`planar_sign`]).
    planar: Option<f64>,
    /// R's third row and column are exactly (0, 0, ±1): both bodies are
    /// prisms along z_A (see [`crate::certify::crossing`]).
    z_prisms: bool,
    /// The beams (indices) the boxes can meet (all unless `among` says).
    near: Vec<u32>,
}

/// (b/2, p/2, h, L0², L1²) as intervals.
fn mechanism_constants(robot: &Robot) -> [Iv; 5] {
    let g = &robot.geometry;
    [
        Iv::point(g.b).scale(0.5),
        Iv::point(g.p).scale(0.5),
        Iv::point(g.h),
        Iv::point(robot.l_min()).sqr(),
        Iv::point(robot.l_max()).sqr(),
    ]
}

/// Enclosure of I(φ) = [(p/2)|sin φ| + √(L0² − K), −(p/2)|sin φ| + √(L1² − K)],
/// K = (b/2 − (p/2) cos φ)², from enclosures of sin φ and cos φ: the
/// enclosures of its lower and upper ends (`None`: no ψ at all).
pub(crate) fn mechanism_interval(robot: &Robot, s: &Iv, c: &Iv) -> Option<(Iv, Iv)> {
    let [half_b, half_p, _, l0, l1] = mechanism_constants(robot);
    let k = half_b.sub(&half_p.mul(c)).sqr();
    let side = half_p.mul(&s.abs());
    let lo = side.add(&l0.sub(&k).sqrt()?);
    let hi = l1.sub(&k).sqrt()?.sub(&side);
    Some((lo, hi))
}

/// An enclosure of h + I(φ1) ⊕ I(φ2) over the enclosures of the angles'
/// sines and cosines: the leg lengths ψ that may fit (`None`: none).
fn leg_range(robot: &Robot, one: [&Iv; 2], two: [&Iv; 2]) -> Option<Iv> {
    let (lo1, hi1) = mechanism_interval(robot, one[0], one[1])?;
    let (lo2, hi2) = mechanism_interval(robot, two[0], two[1])?;
    let h = Iv::point(robot.geometry.h);
    let lo = h.add(&lo1).add(&lo2);
    let hi = h.add(&hi1).add(&hi2);
    (lo.lo <= hi.hi).then(|| Iv::new(lo.lo, hi.hi))
}

/// αA = atan2(−u_x, u_y), u = R·d(α), for every α in `alpha`: the angle
/// of hip axis A in leg A's plane. When R is exactly a turn γ about z_A
/// (αA = α + γ) or a half-turn flip (αA = π + γ − α) in its float entries,
/// that exact form; otherwise the atan2 of the enclosed (u_x, u_y).
fn hip_angle(r: &Matrix3<f64>, alpha: &Iv) -> Iv {
    if let Some(sign) = planar_sign(r) {
        let gamma = Iv::atan2(&Iv::point(r[(1, 0)]), &Iv::point(r[(0, 0)]));
        return if sign > 0.0 {
            alpha.add(&gamma)
        } else {
            Iv::point(std::f64::consts::PI).add(&gamma).sub(alpha)
        };
    }
    chain::hip_angle(&chain::rotated_d(r, &alpha.sin(), &alpha.cos()))
}

/// Whether R's third row and third column are exactly (0, 0, ±1) in its
/// float entries: R maps z_A to ±z_A and the xy plane onto itself, so leg
/// B's boxes are prisms along z_A, as leg A's are.
fn z_prisms(r: &Matrix3<f64>) -> bool {
    let off_plane = [r[(2, 0)], r[(2, 1)], r[(0, 2)], r[(1, 2)]];
    off_plane.iter().all(|v| *v == 0.0) && r[(2, 2)].abs() == 1.0
}

/// s = ∂αA/∂αB when R is exactly a turn about z_A (+1) or a half-turn flip
/// (−1) in its float entries (then w_z = 0: θA is fixed by p_z); `None`
/// otherwise.
fn planar_sign(r: &Matrix3<f64>) -> Option<f64> {
    let off_plane = [r[(2, 0)], r[(2, 1)], r[(0, 2)], r[(1, 2)]];
    if !off_plane.iter().all(|v| *v == 0.0) {
        return None;
    }
    if r[(2, 2)] > 0.0 && r[(0, 0)] == r[(1, 1)] && r[(0, 1)] == -r[(1, 0)] {
        Some(1.0)
    } else if r[(2, 2)] < 0.0 && r[(0, 0)] == -r[(1, 1)] && r[(0, 1)] == r[(1, 0)] {
        Some(-1.0)
    } else {
        None
    }
}

/// The chain's natural interval forms over a box ([`IntervalNode::chain`]),
/// before leg A's tests; frame {A}, cm and rad.
#[derive(Debug)]
struct ChainBox {
    /// (sin, cos) of φ1B.
    phi1_b: [Iv; 2],
    /// w = R d(φ1B), leg B's body axis.
    w: [Iv; 3],
    /// ψB (cm), narrowed to leg B's length range.
    psi_b: Iv,
    /// sin θA, within [−1, 1].
    sin_ta: Iv,
    /// cos θA.
    cos_ta: Iv,
    /// αA (rad).
    alpha_a: Iv,
    /// (sin, cos) of αA.
    alpha_trig: [Iv; 2],
    /// Hip pivot A, (Q_x, Q_y) (cm).
    q: [Iv; 2],
    /// ψA = |Q| (cm).
    psi_a: Iv,
    /// φ1A (rad, modulo 2π).
    phi1_a: Iv,
    /// φ2A = αA − φ1A (rad, modulo 2π).
    phi2_a: Iv,
}

/// The enclosed posture of a box: what the box tests need.
pub struct IvPosture {
    /// φ1A (rad; modulo 2π: it may extend past π).
    pub phi1_a: Iv,
    /// φ2A = αA − φ1A (rad; modulo 2π): the box tests use its cosine
    /// (`trig`); the enclosure tests check it.
    #[cfg_attr(not(test), allow(dead_code))]
    pub phi2_a: Iv,
    /// ψA (cm).
    pub psi_a: Iv,
    /// φ1B (rad).
    pub phi1_b: Iv,
    /// ψB (cm), narrowed to leg B's length range.
    pub psi_b: Iv,
    /// Hip pivot A (q_x, q_y) in {A} (cm).
    pub q: [Iv; 2],
    /// sin θA.
    pub sin_ta: Iv,
    /// cos θA (its sign the branch's σ2).
    pub cos_ta: Iv,
    /// αA (rad), hip axis A's angle in leg A's plane.
    pub alpha_a: Iv,
    /// (sin, cos) of φ1A, φ1B and αA, and cos φ2A, over the enclosures.
    pub trig: PostureTrig,
}

/// Sines and cosines of a posture's angles, computed once.
pub struct PostureTrig {
    /// (sin, cos) of φ1A.
    pub phi1_a: [Iv; 2],
    /// cos φ2A.
    pub cos_phi2_a: Iv,
    /// (sin, cos) of φ1B.
    pub phi1_b: [Iv; 2],
    /// (sin, cos) of αA.
    pub alpha_a: [Iv; 2],
}

impl<'a> IntervalNode<'a> {
    /// The problem of the node at `position` (cm, {A}) with orientation
    /// `rotation` on `branch`, against `structure`.
    pub(crate) fn new(
        robot: &'a Robot,
        structure: &'a Structure,
        rotation: &Matrix3<f64>,
        position: &Vector3<f64>,
        branch: Branch,
    ) -> Self {
        Self::block(robot, structure, rotation, [position, position], branch)
    }

    /// The problem of every foot-B position in the box `corners` (cm, {A};
    /// lower and upper corner) at once: a proof over it holds at each node
    /// inside.
    pub(crate) fn block(
        robot: &'a Robot,
        structure: &'a Structure,
        rotation: &Matrix3<f64>,
        corners: [&Vector3<f64>; 2],
        branch: Branch,
    ) -> Self {
        let parallel = planes_parallel(rotation);
        let fixed = (!parallel).then(|| {
            // αB as the IK computes it.
            let s1 = if branch.sigma1() == Some(-1) {
                -1.0
            } else {
                1.0
            };
            let alpha = chain::case1_alpha_b(rotation, s1);
            (alpha, hip_angle(rotation, &alpha))
        });
        let phi_max = robot.phi_max();
        IntervalNode {
            robot,
            structure,
            rotation: *rotation,
            position: [0, 1, 2].map(|i| Iv::new(corners[0][i], corners[1][i])),
            sigma2: f64::from(branch.sigma2()),
            fixed,
            phi_max,
            t: robot.geometry.t,
            planar: if parallel {
                planar_sign(rotation)
            } else {
                None
            },
            z_prisms: z_prisms(rotation),
            near: (0..structure.len() as u32).collect(),
        }
    }

    /// True in case 2 (three decision variables).
    pub(crate) fn is_parallel(&self) -> bool {
        self.fixed.is_none()
    }

    /// The whole decision domain: |φ1B|, |φ2B| ≤ φ_max, and ψB over an
    /// outer enclosure of h + 2·I(φ) for |φ| ≤ φ_max.
    pub(crate) fn domain(&self) -> DecisionBox {
        let angles = Iv::new(-self.phi_max, self.phi_max);
        let (lo, hi) = mechanism_interval(self.robot, &angles.sin(), &angles.cos())
            .expect("the robot's mechanisms assemble");
        let h = Iv::point(self.robot.geometry.h);
        DecisionBox {
            phi1_b: angles,
            phi2_b: if self.is_parallel() {
                angles
            } else {
                Iv::point(0.0)
            },
            psi_b: Iv::new(h.add(&lo.scale(2.0)).lo.max(0.0), h.add(&hi.scale(2.0)).hi),
        }
    }

    #[cfg(test)]
    /// A constraint that fails everywhere on the box, if one is found
    /// (cheapest first); `None` when none is certain.
    pub(crate) fn violated(&self, b: &DecisionBox) -> Option<Violation> {
        self.prune(b).err()
    }

    /// The box with ψB narrowed to leg B's enclosed length range when no
    /// constraint is certainly violated on it; the violated one otherwise.
    /// What the narrowing removes violates leg B's length ([`Violation::LegB`]).
    pub(crate) fn prune(&self, b: &DecisionBox) -> Result<DecisionBox, Violation> {
        let q = self.posture(b)?;
        match self.interference(&q) {
            Some(v) => Err(v),
            None => Ok(DecisionBox {
                psi_b: q.psi_b,
                ..*b
            }),
        }
    }

    /// The IK chain over a box in its natural interval forms
    /// (`kinematics::chain` in [`Iv`]): leg B's limits (φ2B, then ψB
    /// narrowed to leg B's length range), the hip reach, then hip pivot A,
    /// ψA, φ1A and φ2A. The first certainly violated constraint otherwise.
    fn chain(&self, b: &DecisionBox) -> Result<ChainBox, Violation> {
        let r = &self.rotation;
        let [px, py, pz] = &self.position;
        let phi1_b = [b.phi1_b.sin(), b.phi1_b.cos()];
        // φ2B and αA.
        let (phi2_b, alpha_a) = match &self.fixed {
            Some((alpha_b, alpha_a)) => (chain::second_revolute(alpha_b, &b.phi1_b), *alpha_a),
            None => (b.phi2_b, hip_angle(r, &b.phi1_b.add(&b.phi2_b))),
        };
        if phi2_b.wrapped_abs_exceeds(self.phi_max) {
            return Err(Violation::Phi2B);
        }
        let phi2_b = [phi2_b.sin(), phi2_b.cos()];
        let Some(psi_b) = leg_range(
            self.robot,
            [&phi1_b[0], &phi1_b[1]],
            [&phi2_b[0], &phi2_b[1]],
        )
        .and_then(|range| range.intersect(&b.psi_b)) else {
            return Err(Violation::LegB);
        };
        let w = chain::rotated_d(r, &phi1_b[0], &phi1_b[1]);
        let Some(sin_ta) = chain::sin_theta_a(pz, &psi_b, &w, self.t).unit_part() else {
            return Err(Violation::HipReach);
        };
        let cos_ta = chain::cos_theta_a(&sin_ta, self.sigma2);
        let alpha_trig = [alpha_a.sin(), alpha_a.cos()];
        let q = chain::hip_pivot_a(
            [px, py],
            &psi_b,
            &w,
            &cos_ta,
            self.t,
            &[alpha_trig[1], alpha_trig[0]],
        );
        let (psi_a, phi1_a) = chain::leg_a_polar(&q);
        Ok(ChainBox {
            phi1_b,
            w,
            psi_b,
            sin_ta,
            cos_ta,
            alpha_a,
            alpha_trig,
            q,
            psi_a,
            phi2_a: chain::second_revolute(&alpha_a, &phi1_a),
            phi1_a,
        })
    }

    /// Leg B's limits, the hip reach, leg A's limits, then the enclosed
    /// posture.
    pub(crate) fn posture(&self, b: &DecisionBox) -> Result<IvPosture, Violation> {
        let c = self.chain(b)?;
        let (mut phi1_a, mut phi2_a, mut psi_a) = (c.phi1_a, c.phi2_a, c.psi_a);
        // Leg A by the natural forms, then (when they prove nothing) by the
        // centred ones, whose result also serves the box tests.
        let mut leg_a = self.leg_a_violation(&phi1_a, &phi2_a, &psi_a)?;
        if let Some(centred) = self.centred(b, &c) {
            // Both enclose (the angles modulo 2π): keep the narrower.
            if centred.phi1_a.width() < phi1_a.width() {
                phi1_a = centred.phi1_a;
            }
            if centred.phi2_a.width() < phi2_a.width() {
                phi2_a = centred.phi2_a;
            }
            psi_a = psi_a.intersect(&centred.psi_a).unwrap_or(psi_a);
            leg_a = self.leg_a_violation(&phi1_a, &phi2_a, &psi_a)?;
        }
        let [sin_aa, cos_aa] = c.alpha_trig;
        Ok(IvPosture {
            phi1_a,
            phi2_a,
            psi_a,
            phi1_b: b.phi1_b,
            psi_b: c.psi_b,
            q: c.q,
            sin_ta: c.sin_ta,
            cos_ta: c.cos_ta,
            alpha_a: c.alpha_a,
            trig: PostureTrig {
                phi1_a: leg_a.0,
                cos_phi2_a: leg_a.1,
                phi1_b: c.phi1_b,
                alpha_a: [sin_aa, cos_aa],
            },
        })
    }

    /// Leg A's joint limits and length range over enclosures of φ1A, φ2A
    /// and ψA: the first certainly violated; else (sin, cos) of φ1A and
    /// cos φ2A.
    fn leg_a_violation(
        &self,
        phi1_a: &Iv,
        phi2_a: &Iv,
        psi_a: &Iv,
    ) -> Result<([Iv; 2], Iv), Violation> {
        if phi1_a.wrapped_abs_exceeds(self.phi_max) {
            return Err(Violation::Phi1A);
        }
        if phi2_a.wrapped_abs_exceeds(self.phi_max) {
            return Err(Violation::Phi2A);
        }
        let (s1a, c1a) = (phi1_a.sin(), phi1_a.cos());
        let (s2a, c2a) = (phi2_a.sin(), phi2_a.cos());
        match leg_range(self.robot, [&s1a, &c1a], [&s2a, &c2a]).and_then(|r| r.intersect(psi_a)) {
            Some(_) => Ok(([s1a, c1a], c2a)),
            None => Err(Violation::LegA),
        }
    }
}
