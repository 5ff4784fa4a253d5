//! Closed real intervals (cm or rad) and the few set operations the model
//! needs: the actuator-length interval I(φ), the Minkowski rule of a leg,
//! and the narrowed ψB ranges of the workspace engine (unions of at most two
//! intervals, chords of a disk along a line).
//!
//! These are plain floating-point intervals, exact up to the rounding of
//! their ends; they decide nothing near a bound by themselves (every
//! candidate is re-checked by the kernel).

use rand::Rng;
use rand::rngs::SmallRng;

/// A closed interval [lo, hi] of real numbers (cm or rad); empty when lo > hi.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// The empty interval.
    pub const EMPTY: Interval = Interval::new(f64::INFINITY, f64::NEG_INFINITY);

    /// The whole real line.
    pub const EVERYTHING: Interval = Interval::new(f64::NEG_INFINITY, f64::INFINITY);

    /// The interval [lo, hi] (may be empty).
    pub(crate) const fn new(lo: f64, hi: f64) -> Self {
        Interval { lo, hi }
    }

    /// True when no number lies in the interval.
    pub(crate) fn is_empty(&self) -> bool {
        // NaN ends make the interval empty too.
        self.lo
            .partial_cmp(&self.hi)
            .is_none_or(|o| o == std::cmp::Ordering::Greater)
    }

    /// True when `x` lies in the interval (ends included).
    pub(crate) fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Intersection of two intervals.
    pub(crate) fn intersect(&self, other: &Interval) -> Interval {
        Interval::new(self.lo.max(other.lo), self.hi.min(other.hi))
    }

    /// Minkowski sum {a + b : a ∈ self, b ∈ other}.
    pub(crate) fn minkowski_sum(&self, other: &Interval) -> Interval {
        Interval::new(self.lo + other.lo, self.hi + other.hi)
    }

    /// The interval shifted by `offset`: {x + offset : x ∈ self}.
    pub(crate) fn shifted(&self, offset: f64) -> Interval {
        Interval::new(self.lo + offset, self.hi + offset)
    }

    /// Midpoint (lo + hi)/2.
    pub(crate) fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Length hi − lo (negative when empty).
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// A uniform draw in a non-empty interval (its lower end when it is a point).
    pub(crate) fn draw(&self, rng: &mut SmallRng) -> f64 {
        if self.width() > 0.0 {
            rng.random_range(self.lo..=self.hi)
        } else {
            self.lo
        }
    }
}

/// A subset of the real line made of at most two disjoint closed intervals
/// (cm): a narrowed ψB range of the workspace engine.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pieces(pub(crate) [Interval; 2]);

impl Pieces {
    /// One interval.
    pub(crate) fn one(range: Interval) -> Self {
        Pieces([range, Interval::EMPTY])
    }

    /// The pieces minus the open interval `hole` (only a single piece is
    /// ever cut: callers cut once).
    pub(crate) fn minus(&self, hole: &Interval) -> Self {
        if hole.is_empty() || self.0[1].lo <= self.0[1].hi {
            return *self;
        }
        let r = self.0[0];
        Pieces([
            Interval::new(r.lo, r.hi.min(hole.lo)),
            Interval::new(r.lo.max(hole.hi), r.hi),
        ])
    }

    /// The pieces intersected with `window`.
    pub(crate) fn intersect(&self, window: &Interval) -> Self {
        Pieces(self.0.map(|r| r.intersect(window)))
    }

    fn lengths(&self) -> [f64; 2] {
        self.0.map(|r| r.width().max(0.0))
    }

    /// Total length.
    pub(crate) fn width(&self) -> f64 {
        let [a, b] = self.lengths();
        a + b
    }

    /// True when both pieces are empty.
    pub(crate) fn is_empty(&self) -> bool {
        self.0.iter().all(Interval::is_empty)
    }

    /// The non-empty pieces.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &Interval> {
        self.0.iter().filter(|r| !r.is_empty())
    }

    /// A uniform draw in the (non-empty) union.
    pub(crate) fn draw(&self, rng: &mut SmallRng) -> f64 {
        let [a, b] = self.lengths();
        let first = if self.0[1].is_empty() {
            true
        } else if self.0[0].is_empty() {
            false
        } else {
            rng.random::<f64>() * (a + b) < a
        };
        if first { self.0[0] } else { self.0[1] }.draw(rng)
    }
}

/// {ψ : a + ψ b ≥ −slack}, a half-line (or everything / nothing when b = 0).
pub(crate) fn half_line(a: f64, b: f64, slack: f64) -> Interval {
    let a = a + slack;
    if b > 0.0 {
        Interval::new(-a / b, f64::INFINITY)
    } else if b < 0.0 {
        Interval::new(f64::NEG_INFINITY, -a / b)
    } else if a >= 0.0 {
        Interval::EVERYTHING
    } else {
        Interval::EMPTY
    }
}

/// The line ψ ↦ c + ψ w in a plane (cm), prepared for chords of disks
/// centred at the origin.
pub(crate) struct Line {
    /// 1/|w|² (infinite when w = 0).
    inv_a: f64,
    /// (c·w)/|w|².
    b: f64,
    /// |c|².
    c2: f64,
}

impl Line {
    /// The line through `c` (ψ = 0) with direction `w`.
    pub(crate) fn new(c: [f64; 2], w: [f64; 2]) -> Self {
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
    pub(crate) fn chord(&self, r: f64) -> Interval {
        if !self.inv_a.is_finite() {
            return if self.c2 <= r * r {
                Interval::EVERYTHING
            } else {
                Interval::EMPTY
            };
        }
        let disc = self.b * self.b - (self.c2 - r * r) * self.inv_a;
        if disc < 0.0 {
            return Interval::EMPTY;
        }
        let root = disc.sqrt();
        Interval::new(-self.b - root, -self.b + root)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_and_half_line_hold_exactly_the_points_they_describe() {
        let line = Line::new([3.0, -4.0], [1.0, 0.5]);
        let chord = line.chord(10.0);
        for k in 0..=400 {
            let psi = -40.0 + 0.2 * f64::from(k);
            let q = [3.0 + psi, -4.0 + 0.5 * psi];
            let inside = q[0].hypot(q[1]) <= 10.0;
            assert!(
                inside == chord.contains(psi) || (q[0].hypot(q[1]) - 10.0).abs() < 1e-9,
                "ψ = {psi}"
            );
            let half = half_line(2.0, -0.5, 0.0);
            assert_eq!(half.contains(psi), 2.0 - 0.5 * psi >= 0.0, "ψ = {psi}");
        }
    }

    #[test]
    fn pieces_minus_a_hole_keep_both_sides() {
        let p = Pieces::one(Interval::new(0.0, 10.0)).minus(&Interval::new(3.0, 4.0));
        assert_eq!(p.0, [Interval::new(0.0, 3.0), Interval::new(4.0, 10.0)]);
        assert_eq!(p.width(), 9.0);
        assert!(!p.is_empty());
        assert_eq!(p.iter().count(), 2);
    }
}
