//! Candidate decision points for the searches: the kernel's test
//! ([`NodeProblem::feasible`]) applied to draws of (φ1B, αB, ψB) that reuse
//! the trigonometry of the angles, with ψB drawn in the narrowed interval of
//! [`NodeProblem::narrowed_psi_b`].

use std::f64::consts::FRAC_PI_2;

use rand::Rng;
use rand::rngs::SmallRng;

use super::kernel::{AngleFrame, NodeProblem, Phi1, Phi2, wrap};
use super::setup::NARROWING_SLACK;
use crate::interval::{Interval, Line, Pieces, half_line};
use crate::kinematics::Decision;

/// Width (cm) of the band at the ends of a narrowed ψB interval where edge
/// draws fall.
const EDGE_BAND: f64 = 0.05;

/// φ_max up to 90° (within this, rad) keeps both cosines of leg A's angles
/// non-negative, which the narrowing uses.
const RIGHT_ANGLE_SLACK: f64 = 1e-12;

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

impl NodeProblem<'_> {
    /// A subset (one or two intervals) of [`NodeProblem::psi_b_interval`]
    /// that still holds every feasible ψB at the frame's (φ1B, αB).
    ///
    /// In case 2 the hip height does not depend on ψB, so hip A moves on a
    /// line, Q(ψB) = c + ψB w (cm, in {A}), and three necessary conditions
    /// of leg A are solved exactly along it: min ψ ≤ |Q| ≤ max ψ, and (when
    /// φ_max ≤ 90°) Q·y_A ≥ 0 and Q·d(αA) ≥ 0, i.e. cos φ1A ≥ 0 and
    /// cos φ2A ≥ 0.
    pub(crate) fn narrowed_psi_b(&self, f: &AngleFrame) -> Pieces {
        let mut range = self.leg_b_and_hip(f);
        // Case 2 only: there |w_z| ≤ S ≤ PARALLEL_PLANES_TOL and the kernel
        // takes the hip height as p_z ([`NodeProblem::rest`]).
        if range.is_empty() || self.setup.fixed.is_some() {
            return Pieces::one(range);
        }
        let p = &self.position;
        let tau = self.hip_offset;
        let c = [p.x - tau * f.hip[0], p.y - tau * f.hip[1]];
        let w = [f.w.x, f.w.y];
        if self.setup.phi_max <= FRAC_PI_2 + RIGHT_ANGLE_SLACK {
            range = range.intersect(&half_line(c[1], w[1], NARROWING_SLACK));
            if range.is_empty() {
                return Pieces::one(range);
            }
            let d_alpha_a = [-f.hip[1], f.hip[0]];
            range = range.intersect(&half_line(
                c[0] * d_alpha_a[0] + c[1] * d_alpha_a[1],
                w[0] * d_alpha_a[0] + w[1] * d_alpha_a[1],
                NARROWING_SLACK,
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
                for r in range.iter() {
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
        let expected = weight * range.width() / self.setup.psi_range().width();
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
        let phi1_b = rng.random_range(-self.phi_max()..=self.phi_max());
        let alpha_b = match self.fixed_alpha_b() {
            Some(a) => a,
            None => phi1_b + rng.random_range(-self.phi_max()..=self.phi_max()),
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
            psi_b: round(range.draw(rng)),
            alpha_b: self.fixed_alpha_b().unwrap_or(alpha_b),
        })
    }
}
/// Rounds to f32, the precision of stored witnesses.
#[inline]
pub(crate) fn round(x: f64) -> f64 {
    f64::from(x as f32)
}

/// A decision rounded to f32 in every variable, as witnesses are stored.
#[inline]
pub(crate) fn round_decision(dv: Decision) -> Decision {
    Decision {
        phi1_b: round(dv.phi1_b),
        psi_b: round(dv.psi_b),
        alpha_b: round(dv.alpha_b),
    }
}
