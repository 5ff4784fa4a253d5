//! Outward rounding, tested: for random intervals and points in them, the
//! exact value of the real function at the points must lie in the
//! interval operation's result. +, −, ×, ÷, x², √, scale, widen and width
//! are decided exactly by the error-free signs of [`super::reference`]; sin,
//! cos, atan2 and the wrap (in `tests/angles.rs`) against its
//! double-double. Point intervals are a third of the draws: their exact
//! result mostly lies strictly between two floats, so a bound rounded to
//! nearest instead of outward is on the wrong side about half the time, and
//! each test counts those cases to show that it would notice.

use super::reference::{sign_prod_minus, sum_sign};
use super::*;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::cmp::Ordering::{self, Equal, Greater, Less};

mod angles;

/// `n` in release builds, a tenth of it in debug builds.
fn count(n: usize) -> usize {
    if cfg!(debug_assertions) { n / 10 } else { n }
}

/// Random floats, intervals and points in them (seeded).
pub(super) struct Gen(pub(super) SmallRng);

impl Gen {
    /// A generator seeded with `seed`.
    pub(super) fn new(seed: u64) -> Gen {
        Gen(SmallRng::seed_from_u64(seed))
    }

    /// ±m·2^e, m a random mantissa in [1, 2), e in [emin, emax] (a
    /// subnormal below 2⁻¹⁰²²).
    pub(super) fn log_float(&mut self, emin: i32, emax: i32) -> f64 {
        let e = self.0.random_range(emin..=emax);
        let m = 1.0 + (self.0.random::<u64>() >> 12) as f64 * f64::EPSILON;
        let x = super::reference::ldexp(m, e);
        if self.0.random_bool(0.5) { -x } else { x }
    }

    /// A float of magnitude up to 2^emax: mostly 2^[emin, emax] with a
    /// random mantissa, else a moderate one, a short dyadic (exact
    /// results), a neighbour of ±1, or ±0.
    pub(super) fn float(&mut self, emin: i32, emax: i32) -> f64 {
        let x = match self.0.random_range(0..10) {
            0..=4 => self.log_float(emin, emax),
            5 | 6 => {
                let s = [1.0, 10.0, 100.0, 1e4][self.0.random_range(0..4)];
                self.0.random_range(-s..s)
            }
            7 => {
                let k = self.0.random_range(-64..=64) as f64;
                k * super::reference::ldexp(1.0, -self.0.random_range(0..8))
            }
            8 => {
                let k = self.0.random_range(-4..=4) as f64;
                let one = if self.0.random_bool(0.5) { 1.0 } else { -1.0 };
                one + k * f64::EPSILON
            }
            _ => {
                if self.0.random_bool(0.5) {
                    0.0
                } else {
                    -0.0
                }
            }
        };
        let top = super::reference::ldexp(1.0, emax + 1);
        x.clamp(-top, top)
    }

    /// An interval of floats from [`Gen::float`]: a point (a third), a few
    /// ulps, a relative width, two independent draws, across 0 or from 0.
    pub(super) fn interval(&mut self, emin: i32, emax: i32) -> Iv {
        let a = self.float(emin, emax);
        let top = super::reference::ldexp(1.0, emax + 1);
        let iv = match self.0.random_range(0..9) {
            0..=2 => Iv::point(a),
            3 => {
                let mut b = a;
                for _ in 0..self.0.random_range(1..8) {
                    b = b.next_up();
                }
                Iv::new(a, b)
            }
            4 | 5 => {
                let w = 10f64.powf(-self.0.random_range(0.0..16.0));
                Iv::new(a, a + a.abs() * w)
            }
            6 => Iv::new(a, self.float(emin, emax)),
            7 => Iv::new(-a.abs() * self.0.random::<f64>(), a.abs()),
            _ => Iv::new(0.0, a),
        };
        Iv::new(iv.lo.clamp(-top, top), iv.hi.clamp(-top, top))
    }

    /// Points of an interval: both ends, the float above the lower end, a
    /// random one inside, and 0 when inside.
    pub(super) fn points(&mut self, iv: &Iv) -> Vec<f64> {
        let t: f64 = self.0.random();
        let inner = (iv.lo + t * (iv.hi - iv.lo)).clamp(iv.lo, iv.hi);
        let mut p = vec![iv.lo, iv.hi, iv.lo.next_up().min(iv.hi), inner];
        if iv.contains(0.0) {
            p.push(0.0);
        }
        p
    }
}

/// Whether `r` contains the real v given by `sign(b)` = sign(v − b) for a
/// finite b (infinite ends compared directly).
pub(super) fn encloses(r: &Iv, sign: impl Fn(f64) -> Ordering) -> bool {
    let lo_ok = r.lo == f64::NEG_INFINITY || (r.lo.is_finite() && sign(r.lo) != Less);
    let hi_ok = r.hi == f64::INFINITY || (r.hi.is_finite() && sign(r.hi) != Greater);
    lo_ok && hi_ok
}

/// The exact operation behind a binary interval operation.
struct Binary {
    /// Its name in messages.
    name: &'static str,
    /// The interval operation.
    iv: fn(&Iv, &Iv) -> Iv,
    /// The float operation (rounded to nearest).
    float: fn(f64, f64) -> f64,
    /// sign(x ∘ y − b), exact.
    sign: fn(f64, f64, f64) -> Ordering,
    /// Whether the pair of operands is outside the operation's domain.
    skip: fn(&Iv, &Iv) -> bool,
}

/// Checks `op` on `n` random pairs of intervals and every pair of their
/// points; returns how many results of points were inexact (where a bound
/// rounded to nearest would have been wrong on one side).
fn check_binary(op: &Binary, seed: u64, n: usize) -> usize {
    let mut g = Gen::new(seed);
    let mut inexact = 0;
    for _ in 0..n {
        // Mostly operands of nearby magnitudes (cancellation, carries),
        // else anything from subnormal to 2¹⁰²⁰.
        let (e1, e2) = if g.0.random_bool(0.8) {
            let e = g.0.random_range(-1074..990);
            (e, e + 30)
        } else {
            (-1074, 1020)
        };
        let (a, b) = (g.interval(e1, e2), g.interval(e1, e2));
        if (op.skip)(&a, &b) {
            continue;
        }
        let r = (op.iv)(&a, &b);
        for &x in &g.points(&a) {
            for &y in &g.points(&b) {
                let ok = encloses(&r, |bound| (op.sign)(x, y, bound));
                assert!(
                    ok,
                    "{}: the exact value at x = {x:e}, y = {y:e} is outside [{:e}, {:e}] \
                     for {a:?}, {b:?}",
                    op.name, r.lo, r.hi
                );
                let f = (op.float)(x, y);
                if f.is_finite() && (op.sign)(x, y, f) != Equal {
                    inexact += 1;
                }
            }
        }
    }
    inexact
}

/// sign(x − b), floats.
fn cmp(x: f64, b: f64) -> Ordering {
    x.partial_cmp(&b).expect("not NaN")
}

const ADD: Binary = Binary {
    name: "add",
    iv: Iv::add,
    float: |x, y| x + y,
    sign: |x, y, b| sum_sign(&[x, y, -b]),
    skip: |_, _| false,
};

const SUB: Binary = Binary {
    name: "sub",
    iv: Iv::sub,
    float: |x, y| x - y,
    sign: |x, y, b| sum_sign(&[x, -y, -b]),
    skip: |_, _| false,
};

const MUL: Binary = Binary {
    name: "mul",
    iv: Iv::mul,
    float: |x, y| x * y,
    sign: sign_prod_minus,
    skip: |_, _| false,
};

/// sign(x/y − b) = sign(x − b·y)·sign(y).
const DIV: Binary = Binary {
    name: "div",
    iv: Iv::div,
    float: |x, y| x / y,
    sign: |x, y, b| {
        let s = sign_prod_minus(b, y, x).reverse();
        if y > 0.0 { s } else { s.reverse() }
    },
    skip: |_, b| b.contains(0.0),
};

/// x·k for a float k (the second operand, a point).
const SCALE: Binary = Binary {
    name: "scale",
    iv: |a, k| a.scale(k.lo),
    float: |x, k| x * k,
    sign: sign_prod_minus,
    skip: |_, k| k.lo != k.hi,
};

#[test]
fn add_encloses_the_exact_sum() {
    let inexact = check_binary(&ADD, 1, count(50_000));
    assert!(inexact > count(150_000), "{inexact}");
}

#[test]
fn sub_encloses_the_exact_difference() {
    let inexact = check_binary(&SUB, 2, count(50_000));
    assert!(inexact > count(150_000), "{inexact}");
}

#[test]
fn mul_encloses_the_exact_product() {
    let inexact = check_binary(&MUL, 3, count(50_000));
    assert!(inexact > count(150_000), "{inexact}");
}

#[test]
fn div_encloses_the_exact_quotient() {
    let inexact = check_binary(&DIV, 4, count(50_000));
    assert!(inexact > count(100_000), "{inexact}");
}

#[test]
fn scale_encloses_the_exact_product() {
    let inexact = check_binary(&SCALE, 5, count(30_000));
    assert!(inexact > count(30_000), "{inexact}");
}

#[test]
fn sqr_and_sqrt_enclose_the_exact_values() {
    let mut g = Gen::new(6);
    let (mut inexact_sqr, mut inexact_sqrt) = (0, 0);
    for _ in 0..count(100_000) {
        let a = g.interval(-1074, 1020);
        let sq = a.sqr();
        let root = a.sqrt();
        assert_eq!(root.is_none(), a.hi < 0.0, "sqrt {a:?}");
        for &x in &g.points(&a) {
            let ok = encloses(&sq, |b| sign_prod_minus(x, x, b));
            assert!(ok, "sqr: {x:e}² ∉ [{:e}, {:e}] for {a:?}", sq.lo, sq.hi);
            let f = x * x;
            if f.is_finite() && sign_prod_minus(x, x, f) != Equal {
                inexact_sqr += 1;
            }
            if x < 0.0 {
                continue;
            }
            // sign(√x − b) = sign(x − b²) for b ≥ 0; + for b < 0.
            let sign = |b: f64| {
                if b < 0.0 {
                    Greater
                } else {
                    sign_prod_minus(b, b, x).reverse()
                }
            };
            let r = root.expect("x ≥ 0 inside");
            assert!(
                encloses(&r, sign),
                "sqrt: √{x:e} ∉ [{:e}, {:e}] for {a:?}",
                r.lo,
                r.hi
            );
            if sign(x.sqrt()) != Equal {
                inexact_sqrt += 1;
            }
        }
    }
    assert!(inexact_sqr > count(80_000), "{inexact_sqr}");
    assert!(inexact_sqrt > count(50_000), "{inexact_sqrt}");
}

/// neg, abs, min, max, intersect, clamp_unit, widen, width, mid, bisect:
/// exact or rounded outward, at every point.
#[test]
fn the_other_operations_enclose_their_values() {
    let mut g = Gen::new(7);
    for _ in 0..count(50_000) {
        let (a, b) = (g.interval(-1074, 1020), g.interval(-1074, 1020));
        let (pa, pb) = (g.points(&a), g.points(&b));
        let (neg, abs, min, max) = (a.neg(), a.abs(), a.min(&b), a.max(&b));
        let unit = a.clamp_unit();
        let slack = g.float(-1074, 1020).abs();
        let wide = a.widen(slack);
        for &x in &pa {
            assert!(
                neg.contains(-x) && abs.contains(x.abs()),
                "neg/abs {x} {a:?}"
            );
            if x.abs() <= 1.0 {
                assert!(unit.contains(x), "clamp_unit {x} {a:?}");
            }
            for &y in &pb {
                assert!(
                    min.contains(x.min(y)) && max.contains(x.max(y)),
                    "min/max {a:?} {b:?}"
                );
                match a.intersect(&b) {
                    Some(i) => assert!(x != y || i.contains(x), "intersect {a:?} {b:?}"),
                    None => assert!(cmp(x, y) != Equal, "intersect {a:?} {b:?}"),
                }
            }
        }
        // [lo − slack, hi + slack] ⊆ widen; hi − lo ≤ width.
        let lo_ok = sum_sign(&[a.lo, -slack, -wide.lo]) != Less;
        let hi_ok = sum_sign(&[wide.hi, -a.hi, -slack]) != Less;
        assert!(lo_ok && hi_ok, "widen {a:?} by {slack:e}: {wide:?}");
        assert!(sum_sign(&[a.width(), -a.hi, a.lo]) != Less, "width {a:?}");
        let (l, r) = a.bisect();
        assert!(a.contains(a.mid()) && l.lo == a.lo && r.hi == a.hi && l.hi == r.lo);
    }
}

/// Points that are exactly representable give exact results: the interval
/// is the point itself widened by one step at most.
#[test]
fn outward_steps_are_single_ulps() {
    let i = Iv::point(1.0).add(&Iv::point(2.0));
    assert_eq!((i.lo, i.hi), (3f64.next_down(), 3f64.next_up()));
    let p = 0.1f64 * 3.0;
    let t = Iv::point(0.1).mul(&Iv::point(3.0));
    assert_eq!((t.lo, t.hi), (p.next_down(), p.next_up()));
}

#[test]
fn extrema_inside_are_included() {
    let i = Iv::new(1.0, 2.0);
    assert_eq!(i.sin().hi, 1.0);
    let j = Iv::new(-0.1, 0.1);
    assert_eq!(j.cos().hi, 1.0);
    let k = Iv::new(3.0, 3.3);
    assert_eq!(k.cos().lo, -1.0);
    assert!(Iv::new(0.5, 0.6).wrapped_abs_exceeds(0.4));
    assert!(!Iv::new(0.3, 0.6).wrapped_abs_exceeds(0.4));
    assert!(!Iv::new(6.0, 6.1).wrapped_abs_exceeds(0.4));
}
