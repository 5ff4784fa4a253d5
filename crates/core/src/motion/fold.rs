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
use crate::kinematics::chain::{cos_theta_a, psi_b_for_sin_theta_a, sin_theta_a};
use crate::kinematics::{Decision, Posture, d, wrap_angle};

/// |w_z| below which a configuration has no θA chart (ψB would not follow
/// from θA).
const FLAT_W_Z: f64 = 1e-9;

/// ψB is moved this far (cm) off the fold so that |sin θA| ≤ 1 survives
/// rounding; θA is then within ~1e-5 rad of ±90° on both sheets.
const FOLD_NUDGE: f64 = 1e-9;

/// The fold between two sheets: the configuration there on each sheet
/// (first sheet, second sheet) and their postures.
pub(super) type Fold = ([PlanePoint; 2], [Posture; 2]);

impl PlaneSpace<'_> {
    /// w = R d(φ1B) at `c`: leg B's body axis in {A}; its z component says
    /// how fast ψB lifts hip pivot B off leg A's plane.
    fn w(&self, c: &PlanePoint) -> [f64; 3] {
        (self.rotation(c) * d(c.decision.phi1_b)).into()
    }

    /// θA of `c` on its sheet (rad), sin θA clamped to [−1, 1].
    fn theta_a(&self, c: &PlanePoint) -> f64 {
        let t = self.robot.geometry.t;
        let s = sin_theta_a(&c.position.z, &c.decision.psi_b, &self.w(c), t).clamp(-1.0, 1.0);
        s.atan2(cos_theta_a(&s, f64::from(c.sigma2)))
    }

    /// θA at `a` and its change to `b` the shorter way round (rad).
    pub(super) fn theta_and_change(&self, a: &PlanePoint, b: &PlanePoint) -> (f64, f64) {
        let theta = self.theta_a(a);
        (theta, wrap_angle(self.theta_a(b) - theta))
    }

    /// The configuration a fraction `f` of the way from `a` to `b` on
    /// different sheets: linear in position, γ, φ1B, αB and θA; ψB from
    /// θA (NaN, an invalid configuration, where w_z = 0); σ2 the sign of
    /// cos θA (`a`'s on the fold itself).
    pub(super) fn across(&self, a: &PlanePoint, b: &PlanePoint, f: f64) -> PlanePoint {
        let (theta_a, change) = self.theta_and_change(a, b);
        let (sin, cos) = (theta_a + f * change).sin_cos();
        let mut c = self.straight(a, b, f);
        c.decision.psi_b = self.psi_for_sin(&c, sin);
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
    fn psi_for_sin(&self, c: &PlanePoint, sin_ta: f64) -> f64 {
        let w_z = self.w(c)[2];
        if w_z.abs() < FLAT_W_Z {
            return f64::NAN;
        }
        psi_b_for_sin_theta_a(c.position.z, sin_ta, w_z, self.robot.geometry.t)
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
    pub(crate) fn fold_between(
        &self,
        a: &PlanePoint,
        b: &PlanePoint,
    ) -> Option<(PlanePoint, PlanePoint)> {
        self.fold(a, b).map(|([fa, fb], _)| (fa, fb))
    }

    /// [`PlaneSpace::fold_between`] with the two postures there.
    pub(super) fn fold(&self, a: &PlanePoint, b: &PlanePoint) -> Option<Fold> {
        match a.sigma2.cmp(&b.sigma2) {
            std::cmp::Ordering::Equal => None,
            std::cmp::Ordering::Greater => self.fold_from(a, b),
            std::cmp::Ordering::Less => self
                .fold_from(b, a)
                .map(|([fb, fa], [qb, qa])| ([fa, fb], [qa, qb])),
        }
    }

    /// [`PlaneSpace::fold`] from `a` (σ2 = +1) to `b`.
    fn fold_from(&self, a: &PlanePoint, b: &PlanePoint) -> Option<Fold> {
        let (theta_a, change) = self.theta_and_change(a, b);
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
        let psi = self.psi_for_sin(&at, (theta_a + f * change).sin().signum());
        if !psi.is_finite() {
            return None;
        }
        // Off the fold by FOLD_NUDGE, towards |sin θA| < 1, so that both
        // sheets solve.
        [FOLD_NUDGE, -FOLD_NUDGE].into_iter().find_map(|nudge| {
            at.decision.psi_b = psi + nudge;
            let on = [a.sigma2, b.sigma2].map(|sigma2| PlanePoint { sigma2, ..at });
            Some((on, [self.posture(&on[0])?, self.posture(&on[1])?]))
        })
    }
}
