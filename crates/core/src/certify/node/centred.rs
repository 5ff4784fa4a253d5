//! The centred (mean-value) forms of leg A's coordinates over a box, in the
//! planar case (`docs/certified.md`): the chain of `kinematics::chain` at
//! the box's middle plus its derivatives over the box.

use super::{ChainBox, DecisionBox, IntervalNode, hip_angle};
use crate::certify::interval::Iv;
use crate::kinematics::chain;

/// The centred (mean-value) forms of φ1A, φ2A and ψA over a box, in the
/// planar case: f(X) ⊆ f(m) + Σ ∂f/∂x_i(X)·(X_i − m_i) over the variables
/// (φ1B, φ2B, ψB, p_x, p_y), with q = p + ψB w(φ1B) − t cos θA (cos αA,
/// sin αA), cos θA fixed, αA = s·(φ1B + φ2B) + const. Much tighter than the
/// natural forms on small boxes, where q's box is a skewed sliver.
pub(super) struct Centred {
    /// φ1A (rad, modulo 2π).
    pub(super) phi1_a: Iv,
    /// φ2A (rad, modulo 2π).
    pub(super) phi2_a: Iv,
    /// ψA (cm).
    pub(super) psi_a: Iv,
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

impl IntervalNode<'_> {
    /// [`Centred`] forms in the planar case (`None` otherwise, or when q's
    /// enclosure meets the origin), from the natural forms `c` of the box
    /// `b` (its ψB narrowed, w, cos θA, (sin, cos) of φ1B and αA, q).
    pub(super) fn centred(&self, b: &DecisionBox, c: &ChainBox) -> Option<Centred> {
        let s = self.planar?;
        if self.position[2].lo != self.position[2].hi {
            // A block across p_z: θA varies, cos θA is not a constant.
            return None;
        }
        let r = &self.rotation;
        let q = c.q;
        let norm2 = q[0].sqr().add(&q[1].sqr());
        if norm2.lo <= 0.0 {
            return None;
        }
        let norm = norm2.sqrt()?;
        let (m1, d1) = deviations(&b.phi1_b);
        let (m2, d2) = deviations(&b.phi2_b);
        let (mpsi, dpsi) = deviations(&c.psi_b);
        let (mpx, dpx) = deviations(&self.position[0]);
        let (mpy, dpy) = deviations(&self.position[1]);
        // At the middle (point intervals, tight): the chain itself.
        let wm = chain::rotated_d(r, &m1.sin(), &m1.cos());
        let am = hip_angle(r, &m1.add(&m2));
        let hip_m = [am.cos(), am.sin()];
        let qm = chain::hip_pivot_a([&mpx, &mpy], &mpsi, &wm, &c.cos_ta, self.t, &hip_m);
        let (psi_m, phi1_m) = chain::leg_a_polar(&qm);
        // Derivatives of q over the box: ∂w/∂φ1B = R d(φ1B + π/2).
        let [sx, cx] = &c.phi1_b;
        let w_prime = chain::rotated_d(r, cx, &sx.neg());
        // ∂/∂αA of (cos αA, sin αA), times −t cos θA · s.
        let k = c.cos_ta.scale(self.t).scale(-s);
        let [sin_aa, cos_aa] = &c.alpha_trig;
        let h_prime = [sin_aa.neg(), *cos_aa];
        let dq_phi2 = [k.mul(&h_prime[0]), k.mul(&h_prime[1])];
        let psi_b = &c.psi_b;
        let dq_phi1 = [
            psi_b.mul(&w_prime[0]).add(&dq_phi2[0]),
            psi_b.mul(&w_prime[1]).add(&dq_phi2[1]),
        ];
        let one = Iv::point(1.0);
        let zero = Iv::point(0.0);
        let terms = [
            (dq_phi1, d1, s),
            (dq_phi2, d2, s),
            ([c.w[0], c.w[1]], dpsi, 0.0),
            ([one, zero], dpx, 0.0),
            ([zero, one], dpy, 0.0),
        ];
        let (mut phi1_a, mut psi_a) = (phi1_m, psi_m);
        let mut phi2_a = chain::second_revolute(&am, &phi1_m);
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
