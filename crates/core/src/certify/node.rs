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

mod interference;

use super::interval::Iv;
use crate::collision::Pair;
use crate::kinematics::{Branch, planes_parallel};
use crate::robot::Robot;
use crate::structure::Structure;

/// A constraint that fails on a whole box: what a certificate's leaf says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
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

/// A pair of [`Pair::ALL`] by index (serialisable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub struct PairId(pub u8);

impl PairId {
    /// The pair.
    pub fn pair(&self) -> Pair {
        Pair::ALL[self.0 as usize]
    }
}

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
    pub fn scaled_widths(&self, parallel: bool) -> [f64; 3] {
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
    pub fn bisect(&self, k: usize) -> (DecisionBox, DecisionBox) {
        let (mut a, mut b) = (*self, *self);
        match k {
            0 => (a.phi1_b, b.phi1_b) = self.phi1_b.bisect(),
            1 => (a.phi2_b, b.phi2_b) = self.phi2_b.bisect(),
            _ => (a.psi_b, b.psi_b) = self.psi_b.bisect(),
        }
        (a, b)
    }

    /// Volume in (deg, deg, cm) (deg² · cm in case 2, deg · cm in case 1).
    pub fn volume(&self, parallel: bool) -> f64 {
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
    t: Iv,
    /// ∂αA/∂αB in the planar case (see [`planar_sign`]).
    planar: Option<f64>,
    /// R's third row and column are exactly (0, 0, ±1): both bodies are
    /// prisms along z_A (see [`crate::certify::crossing`]).
    z_prisms: bool,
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
pub fn mechanism_interval(robot: &Robot, s: &Iv, c: &Iv) -> Option<(Iv, Iv)> {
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
    let (s, c) = (alpha.sin(), alpha.cos());
    let ux = s.scale(-r[(0, 0)]).add(&c.scale(r[(0, 1)]));
    let uy = s.scale(-r[(1, 0)]).add(&c.scale(r[(1, 1)]));
    Iv::atan2(&ux.neg(), &uy)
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

/// The centred (mean-value) forms of φ1A, φ2A and ψA over a box, in the
/// planar case: f(X) ⊆ f(m) + Σ ∂f/∂x_i(X)·(X_i − m_i) over the variables
/// (φ1B, φ2B, ψB, p_x, p_y), with q = p + ψB w(φ1B) − t cos θA (cos αA,
/// sin αA), cos θA fixed, αA = s·(φ1B + φ2B) + const. Much tighter than the
/// natural forms on small boxes, where q's box is a skewed sliver.
struct Centred {
    phi1_a: Iv,
    phi2_a: Iv,
    psi_a: Iv,
}

/// The variables of a box at its middle and their deviations X − m.
fn deviations(x: &Iv) -> (Iv, Iv) {
    let m = x.mid();
    (Iv::point(m), x.sub(&Iv::point(m)))
}

/// d(φ1A) and d(ψA) from dq over the box (Q: q's enclosure).
fn polar_derivatives(q: &[Iv; 2], norm2: &Iv, norm: &Iv, dq: &[Iv; 2]) -> (Iv, Iv) {
    let d_phi = q[0].mul(&dq[1]).sub(&q[1].mul(&dq[0])).div(norm2);
    let d_psi = q[0].mul(&dq[0]).add(&q[1].mul(&dq[1])).div(norm);
    (d_phi, d_psi)
}

/// The enclosed posture of a box: what the box tests need.
pub struct IvPosture {
    /// φ1A (rad).
    pub phi1_a: Iv,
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
    pub fn new(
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
    pub fn block(
        robot: &'a Robot,
        structure: &'a Structure,
        rotation: &Matrix3<f64>,
        corners: [&Vector3<f64>; 2],
        branch: Branch,
    ) -> Self {
        let parallel = planes_parallel(rotation);
        let fixed = (!parallel).then(|| {
            // αB = atan2(−σ1 r32, −σ1 r31), as the IK computes it.
            let s1 = if branch.sigma1() < 0 { -1.0 } else { 1.0 };
            let alpha = Iv::atan2(
                &Iv::point(-s1 * rotation[(2, 1)]),
                &Iv::point(-s1 * rotation[(2, 0)]),
            );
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
            t: Iv::point(robot.geometry.t),
            planar: if parallel {
                planar_sign(rotation)
            } else {
                None
            },
            z_prisms: z_prisms(rotation),
        }
    }

    /// True in case 2 (three decision variables).
    pub fn is_parallel(&self) -> bool {
        self.fixed.is_none()
    }

    /// The whole decision domain: |φ1B|, |φ2B| ≤ φ_max, and ψB over an
    /// outer enclosure of h + 2·I(φ) for |φ| ≤ φ_max.
    pub fn domain(&self) -> DecisionBox {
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

    /// A constraint that fails everywhere on the box, if one is found
    /// (cheapest first); `None` when none is certain.
    pub fn violated(&self, b: &DecisionBox) -> Option<Violation> {
        self.prune(b).err()
    }

    /// The box with ψB narrowed to leg B's enclosed length range when no
    /// constraint is certainly violated on it; the violated one otherwise.
    /// What the narrowing removes violates leg B's length ([`Violation::LegB`]).
    pub fn prune(&self, b: &DecisionBox) -> Result<DecisionBox, Violation> {
        let q = self.posture(b)?;
        match self.interference(&q) {
            Some(v) => Err(v),
            None => Ok(DecisionBox {
                psi_b: q.psi_b,
                ..*b
            }),
        }
    }

    /// Leg B's limits, the hip reach, leg A's limits, then the enclosed
    /// posture.
    pub fn posture(&self, b: &DecisionBox) -> Result<IvPosture, Violation> {
        let robot = self.robot;
        let r = &self.rotation;
        let [px, py, pz] = self.position;
        let (s1, c1) = (b.phi1_b.sin(), b.phi1_b.cos());
        // φ2B and αA.
        let (phi2_b, alpha_a) = match &self.fixed {
            Some((alpha_b, alpha_a)) => (alpha_b.sub(&b.phi1_b), *alpha_a),
            None => (b.phi2_b, hip_angle(r, &b.phi1_b.add(&b.phi2_b))),
        };
        if phi2_b.wrapped_abs_exceeds(self.phi_max) {
            return Err(Violation::Phi2B);
        }
        let (s2, c2) = (phi2_b.sin(), phi2_b.cos());
        let Some(psi_b) =
            leg_range(robot, [&s1, &c1], [&s2, &c2]).and_then(|range| range.intersect(&b.psi_b))
        else {
            return Err(Violation::LegB);
        };
        // w = R d(φ1B).
        let w = [0, 1, 2].map(|i| s1.scale(-r[(i, 0)]).add(&c1.scale(r[(i, 1)])));
        // sin θA = −(p_z + ψB w_z)/t.
        let sin_ta = pz.add(&psi_b.mul(&w[2])).neg().div(&self.t);
        if sin_ta.lo > 1.0 || sin_ta.hi < -1.0 {
            return Err(Violation::HipReach);
        }
        let sin_ta = sin_ta.clamp_unit();
        let cos_abs = Iv::point(1.0)
            .sub(&sin_ta.sqr())
            .sqrt()
            .unwrap_or(Iv::point(0.0));
        let cos_ta = if self.sigma2 < 0.0 {
            cos_abs.neg()
        } else {
            cos_abs
        };
        let offset = self.t.mul(&cos_ta);
        let (sin_aa, cos_aa) = (alpha_a.sin(), alpha_a.cos());
        let qx = px.add(&psi_b.mul(&w[0])).sub(&offset.mul(&cos_aa));
        let qy = py.add(&psi_b.mul(&w[1])).sub(&offset.mul(&sin_aa));
        let mut psi_a = qx.sqr().add(&qy.sqr()).sqrt().expect("a sum of squares");
        // d(φ1A) = (−sin φ1A, cos φ1A) = (q_x, q_y)/ψA; φ2A = αA − φ1A.
        let mut phi1_a = Iv::atan2(&qx.neg(), &qy);
        let mut phi2_a = alpha_a.sub(&phi1_a);
        // Leg A by the natural forms, then (when they prove nothing) by the
        // centred ones, whose result also serves the box tests.
        let mut leg_a = self.leg_a_violation(&phi1_a, &phi2_a, &psi_a)?;
        if let Some(c) = self.centred(
            b,
            &psi_b,
            &cos_ta,
            [&s1, &c1],
            [&sin_aa, &cos_aa],
            [&qx, &qy],
        ) {
            // Both enclose (the angles modulo 2π): keep the narrower.
            if c.phi1_a.width() < phi1_a.width() {
                phi1_a = c.phi1_a;
            }
            if c.phi2_a.width() < phi2_a.width() {
                phi2_a = c.phi2_a;
            }
            psi_a = psi_a.intersect(&c.psi_a).unwrap_or(psi_a);
            leg_a = self.leg_a_violation(&phi1_a, &phi2_a, &psi_a)?;
        }
        Ok(IvPosture {
            phi1_a,
            psi_a,
            phi1_b: b.phi1_b,
            psi_b,
            q: [qx, qy],
            sin_ta,
            cos_ta,
            alpha_a,
            trig: PostureTrig {
                phi1_a: leg_a.0,
                cos_phi2_a: leg_a.1,
                phi1_b: [s1, c1],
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

    /// [`Centred`] forms in the planar case (`None` otherwise, or when q's
    /// enclosure meets the origin).
    /// `phi1_b` and `alpha_a` are the enclosures of (sin, cos) of φ1B and
    /// αA over the box, as the posture computed them.
    fn centred(
        &self,
        b: &DecisionBox,
        psi_b: &Iv,
        cos_ta: &Iv,
        phi1_b: [&Iv; 2],
        alpha_a: [&Iv; 2],
        q: [&Iv; 2],
    ) -> Option<Centred> {
        let s = self.planar?;
        if self.position[2].lo != self.position[2].hi {
            // A block across p_z: θA varies, cos θA is not a constant.
            return None;
        }
        let r = &self.rotation;
        let q = [*q[0], *q[1]];
        let norm2 = q[0].sqr().add(&q[1].sqr());
        if norm2.lo <= 0.0 {
            return None;
        }
        let norm = norm2.sqrt()?;
        let (m1, d1) = deviations(&b.phi1_b);
        let (m2, d2) = deviations(&b.phi2_b);
        let (mpsi, dpsi) = deviations(psi_b);
        let (mpx, dpx) = deviations(&self.position[0]);
        let (mpy, dpy) = deviations(&self.position[1]);
        let offset = self.t.mul(cos_ta);
        // At the middle (point intervals, tight).
        let (sm, cm) = (m1.sin(), m1.cos());
        let wm = [0, 1].map(|i| sm.scale(-r[(i, 0)]).add(&cm.scale(r[(i, 1)])));
        let am = hip_angle(r, &m1.add(&m2));
        let qm = [
            mpx.add(&mpsi.mul(&wm[0])).sub(&offset.mul(&am.cos())),
            mpy.add(&mpsi.mul(&wm[1])).sub(&offset.mul(&am.sin())),
        ];
        let phi1_m = Iv::atan2(&qm[0].neg(), &qm[1]);
        let psi_m = qm[0].sqr().add(&qm[1].sqr()).sqrt()?;
        // Derivatives of q over the box.
        let [sx, cx] = phi1_b;
        let w = [0, 1].map(|i| sx.scale(-r[(i, 0)]).add(&cx.scale(r[(i, 1)])));
        let w_prime = [0, 1].map(|i| cx.scale(-r[(i, 0)]).sub(&sx.scale(r[(i, 1)])));
        // ∂/∂αA of (cos αA, sin αA), times −t cos θA · s.
        let k = offset.scale(-s);
        let h_prime = [alpha_a[0].neg(), *alpha_a[1]];
        let dq_phi2 = [k.mul(&h_prime[0]), k.mul(&h_prime[1])];
        let dq_phi1 = [
            psi_b.mul(&w_prime[0]).add(&dq_phi2[0]),
            psi_b.mul(&w_prime[1]).add(&dq_phi2[1]),
        ];
        let one = Iv::point(1.0);
        let zero = Iv::point(0.0);
        let terms = [
            (dq_phi1, d1, s),
            (dq_phi2, d2, s),
            (w, dpsi, 0.0),
            ([one, zero], dpx, 0.0),
            ([zero, one], dpy, 0.0),
        ];
        let (mut phi1_a, mut psi_a, mut phi2_a) = (phi1_m, psi_m, am.sub(&phi1_m));
        for (dq, dx, d_alpha) in terms {
            let (d_phi, d_psi) = polar_derivatives(&q, &norm2, &norm, &dq);
            phi1_a = phi1_a.add(&d_phi.mul(&dx));
            psi_a = psi_a.add(&d_psi.mul(&dx));
            phi2_a = phi2_a.add(&Iv::point(d_alpha).sub(&d_phi).mul(&dx));
        }
        Some(Centred {
            phi1_a,
            phi2_a,
            psi_a,
        })
    }
}
