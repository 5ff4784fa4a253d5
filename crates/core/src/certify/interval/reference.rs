//! The tests' reference arithmetic (test builds only): exact signs from
//! error-free transformations, and a double-double type with √, sin, cos
//! and atan2 accurate to ≈ 1e-30 (`docs/certified.md`, "The rounding
//! argument").
//!
//! - [`two_sum`] and [`two_prod`] (by `f64::mul_add`) give the rounding
//!   error of a + b and a·b exactly; [`sum_sign`] gives the exact sign of a
//!   sum of floats (Shewchuk's expansions), [`sign_prod_minus`] that of
//!   x·y − b (scaled by a power of two out of under- or overflow). These
//!   decide +, −, ×, ÷, x² and √ exactly: b ≤ x/y is a sign of x − b·y,
//!   b ≤ √x one of x − b².
//! - [`Dd`] is an unevaluated sum hi + lo of two floats (≈ 106 bits), with
//!   the accurate algorithms of Joldes, Muller and Popescu (2017) for + and
//!   ×, long division, and √ by Newton's step. sin and cos reduce by π/2
//!   held in three floats (≈ 160 bits; the argument must be below 2⁴⁵ in
//!   magnitude) and sum Taylor series; atan2 takes Newton steps on
//!   x·sin z − y·cos z from libm's value. Its own tests are in
//!   `reference/tests.rs`.

use std::cmp::Ordering;

/// s + e = a + b exactly, s = fl(a + b) (Knuth's TwoSum; no overflow).
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// s + e = a + b exactly when |a| ≥ |b| or a = 0 (Dekker's FastTwoSum).
#[inline]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// p + e = a·b exactly, p = fl(a·b) (by a fused multiply-add; exact when
/// a·b neither overflows nor comes within 2⁻⁹⁶⁹ of underflow).
#[inline]
pub(crate) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// The exact sign of the sum of `terms` (at most 32 finite floats whose
/// partial sums do not overflow): the sign of the top component of their
/// sum as a nonoverlapping expansion (Shewchuk's Grow-Expansion with zero
/// elimination).
pub(crate) fn sum_sign(terms: &[f64]) -> Ordering {
    assert!(terms.len() <= 32, "at most 32 terms");
    // Nonoverlapping components, increasing in magnitude, none zero.
    let mut e = [0.0; 32];
    let mut n = 0;
    for &b in terms {
        // Grow-Expansion in place (the write index never passes the read).
        let mut q = b;
        let mut m = 0;
        for i in 0..n {
            let (s, err) = two_sum(q, e[i]);
            if err != 0.0 {
                e[m] = err;
                m += 1;
            }
            q = s;
        }
        if q != 0.0 {
            e[m] = q;
            m += 1;
        }
        n = m;
    }
    assert!(
        e[..n].iter().all(|v| v.is_finite()),
        "overflow in {terms:?}"
    );
    if n == 0 {
        Ordering::Equal
    } else if e[n - 1] > 0.0 {
        Ordering::Greater
    } else {
        Ordering::Less
    }
}

/// The binary exponent of a nonzero finite float: |x| ∈ [2^e, 2^(e+1)).
pub(crate) fn ilogb(x: f64) -> i32 {
    let bits = x.abs().to_bits();
    let e = (bits >> 52) as i32;
    if e == 0 {
        // Subnormal: the leading bit of the mantissa.
        -1074 + 63 - bits.leading_zeros() as i32
    } else {
        e - 1023
    }
}

/// x·2^k, exact as long as the result is neither subnormal (when scaling
/// down) nor infinite (checked).
pub(crate) fn ldexp(x: f64, k: i32) -> f64 {
    let pow2 = |j: i32| f64::from_bits(((j + 1023) as u64) << 52);
    let (mut y, mut j) = (x, k);
    while j > 1000 {
        y *= pow2(1000);
        j -= 1000;
    }
    while j < -1000 {
        y *= pow2(-1000);
        j += 1000;
    }
    let y = y * pow2(j);
    assert!(y.is_finite(), "ldexp({x}, {k}) overflows");
    y
}

/// The sign of v (not NaN).
fn signum(v: f64) -> Ordering {
    v.partial_cmp(&0.0).expect("not NaN")
}

/// The exact sign of x·y − b for finite floats, whatever their magnitudes:
/// decided by exponents when |b| and |x·y| are far apart, otherwise by
/// [`two_prod`] and [`sum_sign`] after scaling x and b by one power of two
/// that brings |x·y| into [2⁻⁹⁰⁰, 2⁹⁰²).
pub(crate) fn sign_prod_minus(x: f64, y: f64, b: f64) -> Ordering {
    assert!(x.is_finite() && y.is_finite() && b.is_finite());
    if x == 0.0 || y == 0.0 {
        return signum(-b);
    }
    let xy_sign = if (x > 0.0) == (y > 0.0) {
        Ordering::Greater
    } else {
        Ordering::Less
    };
    if b == 0.0 {
        return xy_sign;
    }
    // |x·y| ∈ [2^e, 2^(e+2)).
    let e = ilogb(x) + ilogb(y);
    let eb = ilogb(b);
    if eb >= e + 2 {
        return signum(-b);
    }
    if eb < e {
        return xy_sign;
    }
    let k = if e < -900 {
        -900 - e
    } else if e > 900 {
        900 - e
    } else {
        0
    };
    let (xs, bs) = (ldexp(x, k), ldexp(b, k));
    let (p, r) = two_prod(xs, y);
    sum_sign(&[p, r, -bs])
}

/// A double-double: the unevaluated sum hi + lo, |lo| ≤ ulp(hi)/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dd {
    /// The leading float.
    pub hi: f64,
    /// The trailing float.
    pub lo: f64,
}

/// π/2 as P1 + P2 + P3 (error below 1e-49).
const HALF_PI: [f64; 3] = [
    std::f64::consts::FRAC_PI_2,
    6.123_233_995_736_766e-17,
    -1.497_384_904_859_169_8e-33,
];

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
}

impl Dd {
    /// π (error below 1e-32).
    pub const PI: Dd = Dd {
        hi: std::f64::consts::PI,
        lo: 1.224_646_799_147_353_2e-16,
    };

    /// 2π (error below 1e-31).
    pub const TAU: Dd = Dd {
        hi: std::f64::consts::TAU,
        lo: 2.449_293_598_294_706_4e-16,
    };

    /// The double-double of the pair (hi, lo), normalised.
    pub(crate) fn new(hi: f64, lo: f64) -> Dd {
        let (hi, lo) = two_sum(hi, lo);
        Dd { hi, lo }
    }

    /// The exact product of two floats.
    pub(crate) fn prod(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_prod(a, b);
        Dd { hi, lo }
    }

    /// The exact sign of (hi + lo) − b.
    pub(crate) fn cmp_f64(&self, b: f64) -> Ordering {
        sum_sign(&[self.hi, self.lo, -b])
    }

    /// −self (exact).
    pub(crate) fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    /// |self| (exact).
    pub(crate) fn abs(self) -> Dd {
        if self.hi < 0.0 { self.neg() } else { self }
    }

    /// Sum (AccurateDWPlusDW: relative error ≤ 3u², u = 2⁻⁵³).
    pub(crate) fn add(self, o: Dd) -> Dd {
        let (sh, sl) = two_sum(self.hi, o.hi);
        let (th, tl) = two_sum(self.lo, o.lo);
        let (vh, vl) = fast_two_sum(sh, sl + th);
        let (hi, lo) = fast_two_sum(vh, tl + vl);
        Dd { hi, lo }
    }

    /// Difference.
    pub(crate) fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    /// Product (DWTimesDW3: relative error ≤ 4u²).
    pub(crate) fn mul(self, o: Dd) -> Dd {
        let (ch, cl1) = two_prod(self.hi, o.hi);
        let tl0 = self.lo * o.lo;
        let tl1 = self.hi.mul_add(o.lo, tl0);
        let cl2 = self.lo.mul_add(o.hi, tl1);
        let (hi, lo) = fast_two_sum(ch, cl1 + cl2);
        Dd { hi, lo }
    }

    /// Product with a float (DWTimesFP3: relative error ≤ 2u²).
    pub(crate) fn mul_f64(self, b: f64) -> Dd {
        let (ch, cl1) = two_prod(self.hi, b);
        let (hi, lo) = fast_two_sum(ch, self.lo.mul_add(b, cl1));
        Dd { hi, lo }
    }

    /// Quotient by a float (DWDivFP3: relative error ≤ 3u²).
    pub(crate) fn div_f64(self, b: f64) -> Dd {
        let th = self.hi / b;
        let (ph, pl) = two_prod(th, b);
        let d = ((self.hi - ph) - pl) + self.lo;
        let (hi, lo) = fast_two_sum(th, d / b);
        Dd { hi, lo }
    }

    /// Quotient: three quotient digits of a long division.
    pub(crate) fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul_f64(q1));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul_f64(q2));
        let q3 = r.hi / o.hi;
        let (hi, lo) = fast_two_sum(q1, q2);
        Dd { hi, lo }.add(Dd::from(q3))
    }

    /// √self (self ≥ 0): libm's root and two Newton steps.
    pub(crate) fn sqrt(self) -> Dd {
        assert!(self.hi >= 0.0, "√ of a negative");
        if self.hi == 0.0 {
            return Dd::from(0.0);
        }
        let mut y = Dd::from(self.hi.sqrt());
        for _ in 0..2 {
            y = y.add(self.sub(y.mul(y)).div(y.mul_f64(2.0)));
        }
        y
    }

    /// m·π/2 for an integer float m (|m| < 2⁵³).
    pub(crate) fn half_pis(m: f64) -> Dd {
        Dd::from(0.0).minus_half_pis(-m)
    }

    /// self − m·π/2 for an integer float m (|m| < 2⁵³).
    fn minus_half_pis(self, m: f64) -> Dd {
        self.sub(Dd::prod(m, HALF_PI[0]))
            .sub(Dd::prod(m, HALF_PI[1]))
            .sub(Dd::from(m * HALF_PI[2]))
    }

    /// (sin self, cos self), |self| < 2⁴⁵: reduction by π/2 to
    /// |r| ≤ π/4, then Taylor series (relative error ≈ 1e-30).
    pub(crate) fn sin_cos(self) -> (Dd, Dd) {
        assert!(self.hi.abs() < 2f64.powi(45), "argument too large");
        let m = (self.hi / HALF_PI[0]).round();
        let r = self.minus_half_pis(m);
        let r2 = r.mul(r);
        let series = |first: Dd, next: &dyn Fn(f64) -> f64| {
            let (mut term, mut sum) = (first, first);
            let mut i = 1.0;
            while term.hi.abs() > 1e-36 * sum.hi.abs() {
                term = term.mul(r2).neg().div_f64(next(i));
                sum = sum.add(term);
                i += 1.0;
            }
            sum
        };
        let s = series(r, &|i| (2.0 * i) * (2.0 * i + 1.0));
        let c = series(Dd::from(1.0), &|i| (2.0 * i - 1.0) * (2.0 * i));
        match (m as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, s.neg()),
            2 => (s.neg(), c.neg()),
            _ => (c.neg(), s),
        }
    }

    /// sin self.
    pub(crate) fn sin(self) -> Dd {
        self.sin_cos().0
    }

    /// cos self.
    pub(crate) fn cos(self) -> Dd {
        self.sin_cos().1
    }

    /// The angle of (x, y) ≠ (0, 0) in [−π, π] (±π on the cut, to within
    /// the error): libm's atan2 and two Newton steps on
    /// f(z) = x·sin z − y·cos z, whose derivative is x·cos z + y·sin z.
    pub(crate) fn atan2(y: Dd, x: Dd) -> Dd {
        assert!(x.hi != 0.0 || y.hi != 0.0, "atan2 at the origin");
        let mut z = Dd::from(y.hi.atan2(x.hi));
        for _ in 0..2 {
            let (s, c) = z.sin_cos();
            let f = x.mul(s).sub(y.mul(c));
            let d = x.mul(c).add(y.mul(s));
            z = z.sub(f.div(d));
        }
        if z.sub(Dd::PI).hi > 0.0 {
            z = z.sub(Dd::TAU);
        } else if z.add(Dd::PI).hi < 0.0 {
            z = z.add(Dd::TAU);
        }
        z
    }

    /// x reduced to [−π, π] (about): x − 2kπ, k the nearest integer to
    /// x/2π (|x| < 2⁴⁵).
    pub(crate) fn wrap(x: f64) -> Dd {
        assert!(x.abs() < 2f64.powi(45), "argument too large");
        let k = (x / std::f64::consts::TAU).round();
        Dd::from(x).minus_half_pis(4.0 * k)
    }
}

mod tests;
