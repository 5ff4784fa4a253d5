//! The number type of the inverse-kinematics chain ([`super::chain`]): the
//! operations the chain needs and no more, for a float (`f64`, one point
//! evaluation, here) and for an interval (`certify::Iv`, an enclosure with
//! outward rounding, in `certify/real.rs`).
//!
//! The methods take `&self` and `&Self` as `Iv`'s own methods do, so that
//! the trait's impl for `Iv` is a plain delegation and an `Iv` method call
//! never changes meaning when the trait is in scope.

/// A number the IK chain can be evaluated in: a float, or an interval that
/// encloses the chain's values over a box.
///
/// For `f64` every operation is IEEE 754's (+, −, ×, ÷, √ correctly
/// rounded) or libm's (`hypot`, `atan2`). For an interval each operation
/// returns an interval containing the operation's result at every point of
/// its operands — and so the float's result there too (the rounding of
/// +, −, ×, ÷, √ is monotone; libm's error is within the interval type's
/// slack): the interval chain over a box encloses the float chain at every
/// point of the box.
///
/// Angles are in radians; the trait knows no units otherwise.
pub trait Real: Copy {
    /// The constant `x` (exact: a point for an interval).
    fn cst(x: f64) -> Self;

    /// Sum.
    fn add(&self, o: &Self) -> Self;

    /// Difference `self − o`.
    fn sub(&self, o: &Self) -> Self;

    /// Product.
    fn mul(&self, o: &Self) -> Self;

    /// Quotient `self / o` (an interval divisor containing 0 gives the
    /// whole line).
    fn div(&self, o: &Self) -> Self;

    /// Negation (exact).
    fn neg(&self) -> Self;

    /// Product with the exact constant `k`.
    fn scale(&self, k: f64) -> Self;

    /// The square x² (for an interval, {x² : x ∈ self}: tighter than
    /// `self.mul(self)`).
    fn sqr(&self) -> Self;

    /// √x over the part of the operand with x ≥ 0; `None` when there is
    /// none (an interval entirely below 0). A float is always `Some` (NaN
    /// for x < 0, as `f64::sqrt`).
    fn sqrt(&self) -> Option<Self>;

    /// √(x² + y²), the length of the vector (self, y): `f64::hypot` for a
    /// float.
    fn hypot(&self, y: &Self) -> Self;

    /// atan2(self, x): the angle (rad) of the vector (x, self), in
    /// (−π, π] for a float. An interval across the cut (x < 0, self
    /// through 0) may extend past π: its angles are the float's modulo 2π.
    fn atan2(&self, x: &Self) -> Self;

    /// The part of a sine within [−1, 1]; `None` when there is none (the
    /// value certainly outside). A float is returned unchanged when
    /// |x| ≤ 1 (also NaN, which no test rejects); an interval is clamped.
    fn unit_part(&self) -> Option<Self>;
}

impl Real for f64 {
    #[inline]
    fn cst(x: f64) -> f64 {
        x
    }

    #[inline]
    fn add(&self, o: &f64) -> f64 {
        self + o
    }

    #[inline]
    fn sub(&self, o: &f64) -> f64 {
        self - o
    }

    #[inline]
    fn mul(&self, o: &f64) -> f64 {
        self * o
    }

    #[inline]
    fn div(&self, o: &f64) -> f64 {
        self / o
    }

    #[inline]
    fn neg(&self) -> f64 {
        -self
    }

    #[inline]
    fn scale(&self, k: f64) -> f64 {
        self * k
    }

    #[inline]
    fn sqr(&self) -> f64 {
        self * self
    }

    #[inline]
    fn sqrt(&self) -> Option<f64> {
        Some(f64::sqrt(*self))
    }

    #[inline]
    fn hypot(&self, y: &f64) -> f64 {
        f64::hypot(*self, *y)
    }

    #[inline]
    fn atan2(&self, x: &f64) -> f64 {
        f64::atan2(*self, *x)
    }

    #[inline]
    fn unit_part(&self) -> Option<f64> {
        // `!(|x| > 1)` rather than `|x| ≤ 1`: NaN passes, as it always has
        // in the IK (it fails the limit tests downstream).
        if self.abs() > 1.0 { None } else { Some(*self) }
    }
}
