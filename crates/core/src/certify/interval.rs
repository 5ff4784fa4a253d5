//! Interval arithmetic with outward rounding: every operation returns an
//! interval that contains the exact result of the operation on every pair
//! of reals in its operands (`docs/certified.md`, "Rounding").
//!
//! +, −, ×, ÷ and √ are correctly rounded in IEEE 754, so one step of
//! [`f64::next_down`] / [`f64::next_up`] on each end of their result
//! encloses the exact value. sin, cos and atan2 come from the platform's
//! libm, which is not correctly rounded: their values are widened by
//! [`LIBM_SLACK`], far more than the documented error of glibc's (at most
//! 1 ulp on x86-64; 4·ε ≥ 4 ulp for |value| ≤ 1, and ≥ 2 ulp of π for
//! atan2). Extrema inside an angle interval are added whenever the interval
//! comes within [`ANGLE_SLACK`] of one, so the rounding of π never loses
//! one.
//!
//! The tests (`interval/tests.rs`, `interval/tests/angles.rs`) check every
//! operation at points of random intervals against the exact result:
//! decided by error-free transformations for +, −, ×, ÷, x² and √, and by a
//! double-double reference (≈ 1e-30) for sin, cos and atan2
//! (`interval/reference.rs`, itself tested against integer arithmetic,
//! mpmath values and identities).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Absolute widening of a libm value of sin, cos (at most 1 in magnitude)
/// and atan2 (at most π): 4ε ≈ 8.9e-16.
pub const LIBM_SLACK: f64 = 4.0 * f64::EPSILON;

/// How close (rad) an angle interval may come to a critical angle (an
/// extremum of sin or cos, the cut of atan2) before it is treated as
/// containing it.
pub const ANGLE_SLACK: f64 = 1e-12;

/// A closed interval [lo, hi] of reals, lo ≤ hi, both finite (a NaN input
/// makes the interval the whole line: nothing is claimed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iv {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

#[inline]
fn down(x: f64) -> f64 {
    x.next_down()
}

#[inline]
fn up(x: f64) -> f64 {
    x.next_up()
}

impl Iv {
    /// The whole real line (what a NaN turns into).
    pub const ENTIRE: Iv = Iv {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// [lo, hi]; the ends are swapped if needed.
    #[inline]
    pub(crate) fn new(lo: f64, hi: f64) -> Iv {
        if lo.is_nan() || hi.is_nan() {
            Iv::ENTIRE
        } else if lo <= hi {
            Iv { lo, hi }
        } else {
            Iv { lo: hi, hi: lo }
        }
    }

    /// The point interval [x, x] (exact: x is a float).
    #[inline]
    pub(crate) fn point(x: f64) -> Iv {
        Iv::new(x, x)
    }

    /// Width hi − lo (rounded up).
    #[inline]
    pub(crate) fn width(&self) -> f64 {
        up(self.hi - self.lo)
    }

    /// Midpoint (a float inside the interval).
    #[inline]
    pub(crate) fn mid(&self) -> f64 {
        let m = 0.5 * self.lo + 0.5 * self.hi;
        m.clamp(self.lo, self.hi)
    }

    #[cfg(test)]
    /// Whether x ∈ [lo, hi].
    #[inline]
    pub(crate) fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// The two halves at the midpoint.
    #[inline]
    pub(crate) fn bisect(&self) -> (Iv, Iv) {
        let m = self.mid();
        (Iv::new(self.lo, m), Iv::new(m, self.hi))
    }

    /// Whether the interval is [0, 0].
    #[inline]
    pub(crate) fn is_zero(&self) -> bool {
        self.lo == 0.0 && self.hi == 0.0
    }

    /// Sum.
    #[inline]
    pub(crate) fn add(&self, o: &Iv) -> Iv {
        // x + 0 is exact (and widening 0 would breed subnormals, which are
        // slow).
        if o.is_zero() {
            return *self;
        }
        if self.is_zero() {
            return *o;
        }
        Iv::new(down(self.lo + o.lo), up(self.hi + o.hi))
    }

    /// Difference.
    #[inline]
    pub(crate) fn sub(&self, o: &Iv) -> Iv {
        if o.is_zero() {
            return *self;
        }
        Iv::new(down(self.lo - o.hi), up(self.hi - o.lo))
    }

    /// Negation (exact).
    #[inline]
    pub(crate) fn neg(&self) -> Iv {
        Iv::new(-self.hi, -self.lo)
    }

    /// Product.
    #[inline]
    pub(crate) fn mul(&self, o: &Iv) -> Iv {
        // 0 · x = 0 exactly for finite x.
        if (self.is_zero() && o.lo.is_finite() && o.hi.is_finite())
            || (o.is_zero() && self.lo.is_finite() && self.hi.is_finite())
        {
            return Iv { lo: 0.0, hi: 0.0 };
        }
        Iv::outward_hull([
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ])
    }

    /// The hull of four rounded end-point results (of × or ÷), widened by
    /// one step each way; the whole line when one is NaN (0·∞, ∞/∞).
    #[inline]
    fn outward_hull(p: [f64; 4]) -> Iv {
        if p.iter().any(|v| v.is_nan()) {
            return Iv::ENTIRE;
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Iv::new(down(lo), up(hi))
    }

    /// Product with a float (exact constant).
    #[inline]
    pub(crate) fn scale(&self, k: f64) -> Iv {
        self.mul(&Iv::point(k))
    }

    /// Quotient; the whole line when the divisor contains 0.
    #[inline]
    pub(crate) fn div(&self, o: &Iv) -> Iv {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Iv::ENTIRE;
        }
        Iv::outward_hull([
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ])
    }

    /// The square {x² : x ∈ self} (tighter than self·self).
    #[inline]
    pub(crate) fn sqr(&self) -> Iv {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo <= 0.0 && self.hi >= 0.0 {
            Iv::new(0.0, up(a.max(b)))
        } else {
            Iv::new(down(a.min(b)).max(0.0), up(a.max(b)))
        }
    }

    /// |x| over the interval.
    #[inline]
    pub(crate) fn abs(&self) -> Iv {
        if self.lo >= 0.0 {
            *self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Iv::new(0.0, (-self.lo).max(self.hi))
        }
    }

    /// √x over the part of the interval with x ≥ 0; `None` when it is
    /// entirely negative.
    #[inline]
    pub(crate) fn sqrt(&self) -> Option<Iv> {
        if self.hi < 0.0 {
            return None;
        }
        let lo = if self.lo <= 0.0 {
            0.0
        } else {
            down(self.lo.sqrt()).max(0.0)
        };
        Some(Iv::new(lo, up(self.hi.sqrt())))
    }

    #[cfg(test)]
    /// The smallest interval containing min(x, y).
    #[cfg(test)]
    #[inline]
    pub(crate) fn min(&self, o: &Iv) -> Iv {
        Iv::new(self.lo.min(o.lo), self.hi.min(o.hi))
    }

    /// The smallest interval containing max(x, y).
    #[cfg(test)]
    #[inline]
    pub(crate) fn max(&self, o: &Iv) -> Iv {
        Iv::new(self.lo.max(o.lo), self.hi.max(o.hi))
    }

    /// The intersection, `None` when empty.
    #[inline]
    pub(crate) fn intersect(&self, o: &Iv) -> Option<Iv> {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        (lo <= hi).then_some(Iv { lo, hi })
    }

    /// Whether the interval contains a point c + 2kπ for some integer k
    /// (within [`ANGLE_SLACK`]).
    fn meets_angle(&self, c: f64) -> bool {
        if self.width() >= TAU {
            return true;
        }
        // The smallest c + 2kπ ≥ lo − slack.
        let k = ((self.lo - ANGLE_SLACK - c) / TAU).ceil();
        let x = c + k * TAU;
        x <= self.hi + ANGLE_SLACK
            || c + (k - 1.0) * TAU >= self.lo - ANGLE_SLACK
            || c + (k + 1.0) * TAU <= self.hi + ANGLE_SLACK
    }

    /// sin over the interval (rad).
    #[inline]
    pub(crate) fn sin(&self) -> Iv {
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            return Iv::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.sin(), self.hi.sin());
        let mut lo = a.min(b) - LIBM_SLACK;
        let mut hi = a.max(b) + LIBM_SLACK;
        if self.meets_angle(FRAC_PI_2) {
            hi = 1.0;
        }
        if self.meets_angle(-FRAC_PI_2) {
            lo = -1.0;
        }
        Iv::new(down(lo).max(-1.0), up(hi).min(1.0))
    }

    /// cos over the interval (rad).
    #[inline]
    pub(crate) fn cos(&self) -> Iv {
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            return Iv::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.cos(), self.hi.cos());
        let mut lo = a.min(b) - LIBM_SLACK;
        let mut hi = a.max(b) + LIBM_SLACK;
        if self.meets_angle(0.0) {
            hi = 1.0;
        }
        if self.meets_angle(PI) {
            lo = -1.0;
        }
        Iv::new(down(lo).max(-1.0), up(hi).min(1.0))
    }

    /// atan2(y, x) over the box y × x, in (−π, π]: the angle of the points
    /// of the box. A box touching the origin gives [−π, π]; a box across the
    /// cut (x < 0, y through 0) gives an interval past π (its angles taken
    /// in (0, 2π)), so that it stays one interval.
    #[inline]
    pub(crate) fn atan2(y: &Iv, x: &Iv) -> Iv {
        // The ends as reals: −0 is 0 (libm's atan2(−0, x) is −π for x < 0,
        // the angle of (x, 0) is π; an end −0 would lose the angles near π).
        let unsigned = |i: &Iv| Iv {
            lo: i.lo + 0.0,
            hi: i.hi + 0.0,
        };
        let (y, x) = (&unsigned(y), &unsigned(x));
        if x.lo <= 0.0 && x.hi >= 0.0 && y.lo <= 0.0 && y.hi >= 0.0 {
            return Iv::new(-PI, PI).widen(LIBM_SLACK);
        }
        let corners = [(y.lo, x.lo), (y.lo, x.hi), (y.hi, x.lo), (y.hi, x.hi)];
        let across_cut = x.hi < 0.0 && y.lo < 0.0 && y.hi >= 0.0;
        let angle = |(yy, xx): (f64, f64)| {
            let a = yy.atan2(xx);
            if across_cut && a < 0.0 { a + TAU } else { a }
        };
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in corners {
            let a = angle(c);
            lo = lo.min(a);
            hi = hi.max(a);
        }
        // A box across the positive y or x axes is covered by its corners:
        // the angle is monotone along each edge of a box that misses the
        // origin, so its extremes are at corners.
        Iv::new(lo, hi).widen(
            LIBM_SLACK
                + if across_cut {
                    4.0 * f64::EPSILON * TAU
                } else {
                    0.0
                },
        )
    }

    /// The part within [−1, 1] (a sine or cosine).
    pub(crate) fn clamp_unit(&self) -> Iv {
        Iv::new(self.lo.max(-1.0), self.hi.min(1.0))
    }

    /// The interval widened by `slack` on both sides (outward rounded).
    #[inline]
    pub(crate) fn widen(&self, slack: f64) -> Iv {
        Iv::new(down(self.lo - slack), up(self.hi + slack))
    }

    /// Whether |wrap(x)| > `limit` for every x in the interval, wrap being
    /// the reduction to (−π, π]: the interval meets no [2kπ − limit, 2kπ +
    /// limit].
    #[inline]
    pub(crate) fn wrapped_abs_exceeds(&self, limit: f64) -> bool {
        if self.width() >= TAU - 2.0 * limit {
            return false;
        }
        let k = ((self.lo - limit) / TAU).ceil();
        // Windows [2kπ − limit, 2kπ + limit] that could meet the interval.
        for kk in [k - 1.0, k, k + 1.0] {
            // Contains kk·2π too: TAU = 2π(1 − 3.9e-17), so kk·(2π − TAU)
            // is below half an ulp of kk·TAU, within the outward step.
            let centre = Iv::point(kk).mul(&Iv::point(TAU));
            let window = centre.widen(limit);
            if window.hi >= self.lo - ANGLE_SLACK && window.lo <= self.hi + ANGLE_SLACK {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
