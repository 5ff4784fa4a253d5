//! The fold of a [`PlaneSpace`] spanning both sheets: where cos θA = 0 the
//! two branches of one σ1 give the same posture (MODEL.md, "Stacks and
//! branch changes"), so the sheets σ2 = ±1 join there into one manifold.
//! Near the fold θA, not ψB, is the smooth coordinate: at a fixed (p, R,
//! φ1B), sin θA = −(p_z + ψB w_z)/t is affine in ψB, and the two sheets
//! over the interval of ψB where |sin θA| ≤ 1 close into a circle of θA.
//! A straight edge between configurations on different sheets is
//! therefore linear in position, γ, φ1B, αB and θA (the shorter way round,
//! through the fold), with ψB = −(t sin θA + p_z)/w_z; where w_z = 0 (the
//! legs' planes parallel, case 2) there is no such edge.

use super::{PlanePoint, PlaneSpace};
use crate::kinematics::{Decision, d, wrap_angle};

/// |w_z| below which a configuration has no θA chart (ψB would not follow
/// from θA).
const FLAT_W_Z: f64 = 1e-9;

/// ψB is moved this far (cm) off the fold so that |sin θA| ≤ 1 survives
/// rounding; θA is then within ~1e-5 rad of ±90° on both sheets.
const FOLD_NUDGE: f64 = 1e-9;

impl PlaneSpace<'_> {
    /// w_z = (R d(φ1B))_z at `c`: how fast ψB lifts hip pivot B off leg A's
    /// plane (dimensionless).
    fn w_z(&self, c: &PlanePoint) -> f64 {
        (self.rotation(c) * d(c.decision.phi1_b)).z
    }

    /// θA of `c` on its sheet (rad), sin θA clamped to [−1, 1].
    fn theta_a(&self, c: &PlanePoint) -> f64 {
        let t = self.robot.geometry.t;
        let s = (-(c.position.z + c.decision.psi_b * self.w_z(c)) / t).clamp(-1.0, 1.0);
        let cos = f64::from(c.sigma2) * (1.0 - s * s).max(0.0).sqrt();
        s.atan2(cos)
    }

    /// θA's change from `a` to `b` the shorter way round (rad).
    pub(super) fn theta_change(&self, a: &PlanePoint, b: &PlanePoint) -> f64 {
        wrap_angle(self.theta_a(b) - self.theta_a(a))
    }

    /// The configuration a fraction `f` of the way from `a` to `b` on
    /// different sheets: linear in position, γ, φ1B, αB and θA; ψB from
    /// θA (NaN, an invalid configuration, where w_z = 0); σ2 the sign of
    /// cos θA (`a`'s on the fold itself).
    pub(super) fn across(&self, a: &PlanePoint, b: &PlanePoint, f: f64) -> PlanePoint {
        let theta = self.theta_a(a) + f * self.theta_change(a, b);
        let mut c = self.straight(a, b, f);
        c.decision.psi_b = self.psi_for_theta(&c, theta.sin());
        let cos = theta.cos();
        c.sigma2 = if cos.abs() < 1e-15 {
            a.sigma2
        } else if cos > 0.0 {
            1
        } else {
            -1
        };
        c
    }

    /// ψB (cm) at which `c`'s θA has sine `sin_ta` (NaN where w_z = 0).
    fn psi_for_theta(&self, c: &PlanePoint, sin_ta: f64) -> f64 {
        let w_z = self.w_z(c);
        if w_z.abs() < FLAT_W_Z {
            return f64::NAN;
        }
        -(self.robot.geometry.t * sin_ta + c.position.z) / w_z
    }

    /// Position, γ and the angles of the decision a fraction `f` of the way
    /// from `a` to `b` (ψB and σ2 `a`'s).
    pub(super) fn straight(&self, a: &PlanePoint, b: &PlanePoint, f: f64) -> PlanePoint {
        let gamma_deg = match &self.turn {
            Some(t) => a.gamma_deg + f * t.change(a.gamma_deg, b.gamma_deg),
            None => a.gamma_deg,
        };
        let (da, db) = (&a.decision, &b.decision);
        let angle = |x: f64, y: f64| wrap_angle(x + f * wrap_angle(y - x));
        PlanePoint {
            position: a.position + (b.position - a.position) * f,
            gamma_deg,
            decision: Decision {
                phi1_b: angle(da.phi1_b, db.phi1_b),
                psi_b: da.psi_b,
                alpha_b: angle(da.alpha_b, db.alpha_b),
            },
            sigma2: a.sigma2,
        }
    }

    /// Where the edge from `a` to `b` (on different sheets) crosses the
    /// fold: the configuration there on `a`'s sheet and on `b`'s, their
    /// postures equal up to ~1e-5 rad of θA (one pose: the branch change of
    /// a plan). `None` when the edge has no fold (w_z = 0) or the fold
    /// configuration has no posture.
    ///
    /// The same fold whichever way the edge is walked (a path walks a goal
    /// tree's edges backwards): found from the end on σ2 = +1.
    pub fn fold_between(&self, a: &PlanePoint, b: &PlanePoint) -> Option<(PlanePoint, PlanePoint)> {
        match a.sigma2.cmp(&b.sigma2) {
            std::cmp::Ordering::Equal => None,
            std::cmp::Ordering::Greater => self.fold_from(a, b),
            std::cmp::Ordering::Less => self.fold_from(b, a).map(|(fb, fa)| (fa, fb)),
        }
    }

    /// [`PlaneSpace::fold_between`] from `a` (σ2 = +1) to `b`.
    fn fold_from(&self, a: &PlanePoint, b: &PlanePoint) -> Option<(PlanePoint, PlanePoint)> {
        let (theta_a, change) = (self.theta_a(a), self.theta_change(a, b));
        if change.abs() < 1e-15 {
            return None;
        }
        // The fold value of θA (±π/2) the edge passes.
        let f = [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2]
            .into_iter()
            .map(|fold| wrap_angle(fold - theta_a) / change)
            .find(|f| (-1e-12..=1.0 + 1e-12).contains(f))?
            .clamp(0.0, 1.0);
        let mut at = self.straight(a, b, f);
        let psi = self.psi_for_theta(&at, (theta_a + f * change).sin().signum());
        if !psi.is_finite() {
            return None;
        }
        // Off the fold by FOLD_NUDGE, towards |sin θA| < 1, so that both
        // sheets solve.
        for nudge in [FOLD_NUDGE, -FOLD_NUDGE] {
            at.decision.psi_b = psi + nudge;
            let on_a = PlanePoint {
                sigma2: a.sigma2,
                ..at
            };
            let on_b = PlanePoint {
                sigma2: b.sigma2,
                ..at
            };
            if self.posture(&on_a).is_some() && self.posture(&on_b).is_some() {
                return Some((on_a, on_b));
            }
        }
        None
    }
}
