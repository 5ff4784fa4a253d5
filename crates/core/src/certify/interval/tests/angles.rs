//! sin, cos, atan2 and `wrapped_abs_exceeds` against the double-double
//! reference, with angles next to the extrema of sin and cos (the floats
//! nearest m·π/2, up to m ≈ 2⁴⁰) and boxes next to the cut of atan2; and
//! libm's error against [`LIBM_SLACK`].

use super::super::reference::{Dd, ilogb, ldexp};
use super::super::{Iv, LIBM_SLACK};
use super::{Gen, count, encloses};
use rand::Rng;
use std::cmp::Ordering::Equal;
use std::f64::consts::FRAC_PI_2;

/// The reference's domain for angles: |x| < 2⁴⁴.
const ANGLE_TOP: f64 = 17_592_186_044_416.0;

/// x moved by k ulps.
fn steps(x: f64, k: i32) -> f64 {
    let mut y = x;
    for _ in 0..k.abs() {
        y = if k > 0 { y.next_up() } else { y.next_down() };
    }
    y
}

/// 10^−u for u uniform in [lo, hi).
fn scale(g: &mut Gen, lo: f64, hi: f64) -> f64 {
    10f64.powf(-g.0.random_range(lo..hi))
}

/// The float nearest m·π/2 (an extremum of sin or cos, or a zero).
fn near_half_pi(m: f64) -> f64 {
    Dd::half_pis(m).hi
}

/// A random angle: moderate, large (to 2⁴⁴), tiny, or next to m·π/2.
fn angle(g: &mut Gen) -> f64 {
    match g.0.random_range(0..6) {
        0 => g.0.random_range(-10.0..10.0),
        1 => g.0.random_range(-1e3..1e3),
        2 => g.log_float(-60, 43),
        3 | 4 => {
            let range: f64 = [8.0, 1e3, 1e6, 1e12][g.0.random_range(0..4)];
            let c = near_half_pi(g.0.random_range(-range..range).round());
            if g.0.random_bool(0.5) {
                steps(c, g.0.random_range(-3..=3))
            } else {
                c + scale(g, 0.0, 18.0) * if g.0.random_bool(0.5) { 1.0 } else { -1.0 }
            }
        }
        _ => g.log_float(-1074, -10),
    }
}

/// An interval of angles: a point, a few ulps, a width from 10⁻¹⁸ to 10
/// about an angle, or up to 7 rad from it.
fn angle_interval(g: &mut Gen) -> Iv {
    let a = angle(g);
    let iv = match g.0.random_range(0..5) {
        0 | 1 => Iv::point(a),
        2 => Iv::new(a, steps(a, g.0.random_range(1..8))),
        3 => {
            let w = scale(g, -1.0, 18.0);
            Iv::new(a - w * g.0.random::<f64>(), a + w * g.0.random::<f64>())
        }
        _ => Iv::new(a, a + g.0.random_range(0.0..7.0)),
    };
    Iv::new(iv.lo.max(-ANGLE_TOP), iv.hi.min(ANGLE_TOP))
}

/// [`Gen::points`] and the floats nearest the first few m·π/2 inside
/// (with their neighbours), where sin and cos reach ±1 or 0.
fn angle_points(g: &mut Gen, iv: &Iv) -> Vec<f64> {
    let mut p = g.points(iv);
    let m0 = (iv.lo / FRAC_PI_2).floor();
    for m in 0..5 {
        let c = near_half_pi(m0 + f64::from(m));
        p.extend(
            [c.next_down(), c, c.next_up()]
                .into_iter()
                .filter(|x| iv.contains(*x)),
        );
    }
    p
}

#[test]
fn sin_and_cos_enclose_the_true_values() {
    let mut g = Gen::new(21);
    let mut inexact = 0;
    for _ in 0..count(40_000) {
        let a = angle_interval(&mut g);
        let (s, c) = (a.sin(), a.cos());
        for x in angle_points(&mut g, &a) {
            let (ts, tc) = Dd::from(x).sin_cos();
            let ok = encloses(&s, |b| ts.cmp_f64(b));
            assert!(
                ok,
                "sin: sin({x:e}) = {ts:?} ∉ [{:e}, {:e}] for {a:?}",
                s.lo, s.hi
            );
            let ok = encloses(&c, |b| tc.cmp_f64(b));
            assert!(
                ok,
                "cos: cos({x:e}) = {tc:?} ∉ [{:e}, {:e}] for {a:?}",
                c.lo, c.hi
            );
            inexact += usize::from(ts.cmp_f64(x.sin()) != Equal);
        }
    }
    assert!(inexact > count(60_000), "{inexact}");
}

/// atan2(y, x) by the reference, (y, x) scaled by a power of two to near 1
/// (the angle unchanged).
fn true_angle(y: f64, x: f64) -> Dd {
    let e = [y, x].into_iter().filter(|v| *v != 0.0).map(ilogb).max();
    let k = -e.expect("not the origin");
    Dd::atan2(Dd::from(ldexp(y, k)), Dd::from(ldexp(x, k)))
}

/// A coordinate interval next to 0: ±0, tiny, across 0, from or to ±0.
fn near_zero(g: &mut Gen) -> Iv {
    let t = g.log_float(-1074, 0).abs();
    let u = g.log_float(-1074, 0).abs();
    match g.0.random_range(0..8) {
        0 => Iv::point(0.0),
        1 => Iv::point(-0.0),
        2 => Iv::new(-t, u),
        3 => Iv::new(0.0, t),
        4 => Iv::new(-t, 0.0),
        5 => Iv::new(-0.0, t),
        6 => Iv::new(-t, -0.0),
        _ => Iv::point(if g.0.random_bool(0.5) { t } else { -t }),
    }
}

/// A box (y, x): general, across the cut (x < 0, y next to 0), or next to
/// an axis.
fn atan2_box(g: &mut Gen) -> (Iv, Iv) {
    let e = g.0.random_range(-1000..960);
    let (e1, e2) = if g.0.random_bool(0.7) {
        (e, e + 60)
    } else {
        (-1074, 1020)
    };
    match g.0.random_range(0..4) {
        0 | 1 => (g.interval(e1, e2), g.interval(e1, e2)),
        2 => {
            let x = g.interval(-60, 60);
            let x = Iv::new(-x.hi.abs() - 1e-300, -x.lo.abs() - 1e-300);
            (near_zero(g), x)
        }
        _ => {
            let (a, b) = (near_zero(g), g.interval(e1, e2));
            if g.0.random_bool(0.5) { (a, b) } else { (b, a) }
        }
    }
}

#[test]
fn atan2_encloses_the_true_angles() {
    let mut g = Gen::new(22);
    let mut inexact = 0;
    for _ in 0..count(20_000) {
        let (y, x) = atan2_box(&mut g);
        let t = Iv::atan2(&y, &x);
        for &py in &g.points(&y) {
            for &px in &g.points(&x) {
                if px == 0.0 && py == 0.0 {
                    continue;
                }
                // The angle modulo 2π (the box's angles in one interval).
                let v = true_angle(py, px);
                let ok = [v, v.add(Dd::TAU), v.sub(Dd::TAU)]
                    .iter()
                    .any(|w| encloses(&t, |b| w.cmp_f64(b)));
                assert!(
                    ok,
                    "atan2: atan2({py:e}, {px:e}) = {v:?} ∉ [{:e}, {:e}] for y ∈ {y:?}, x ∈ {x:?}",
                    t.lo, t.hi
                );
                inexact += usize::from(v.cmp_f64(py.atan2(px)) != Equal);
            }
        }
    }
    assert!(inexact > count(100_000), "{inexact}");
}

/// glibc's sin, cos and atan2 are off by less than half of [`LIBM_SLACK`]
/// (their documented error is below 1 ulp).
#[test]
fn libm_errors_are_well_within_the_slack() {
    let mut g = Gen::new(24);
    let mut worst = [0.0f64; 3];
    let mut note = |i: usize, libm: f64, exact: Dd| {
        let err = Dd::from(libm).sub(exact).hi.abs();
        worst[i] = worst[i].max(err);
    };
    for _ in 0..count(100_000) {
        let x = angle(&mut g);
        let (s, c) = Dd::from(x).sin_cos();
        note(0, x.sin(), s);
        note(1, x.cos(), c);
        let (y, x) = (g.float(-1074, 1020), g.float(-1074, 1020));
        if x != 0.0 || y != 0.0 {
            note(2, y.atan2(x), true_angle(y, x));
        }
    }
    assert!(
        worst.iter().all(|w| *w <= LIBM_SLACK / 2.0),
        "sin, cos, atan2: {worst:?}"
    );
}

/// Whether |wrap(x)| > limit is true whenever `wrapped_abs_exceeds` says so,
/// for intervals next to the windows' edges 2kπ ± limit.
#[test]
fn wrapped_abs_exceeds_only_when_true() {
    let mut g = Gen::new(23);
    let mut claims = 0;
    for _ in 0..count(100_000) {
        let limit = g.0.random_range(0.01..3.0);
        let range: f64 = [1.0, 3.0, 1e3, 1e6, 1e10][g.0.random_range(0..5)];
        let k = g.0.random_range(-range..range).round();
        let side = if g.0.random_bool(0.5) { limit } else { -limit };
        let edge = Dd::half_pis(4.0 * k).add(Dd::from(side)).hi;
        let a = edge + scale(&mut g, 0.0, 18.0) * if g.0.random_bool(0.5) { 1.0 } else { -1.0 };
        let b = if g.0.random_bool(0.5) {
            steps(a, g.0.random_range(0..8))
        } else {
            a + scale(&mut g, -0.5, 12.0)
        };
        let iv = Iv::new(a, b);
        if !iv.wrapped_abs_exceeds(limit) {
            continue;
        }
        claims += 1;
        let mut points = g.points(&iv);
        points.extend(
            [edge.next_down(), edge, edge.next_up()]
                .into_iter()
                .filter(|x| iv.contains(*x)),
        );
        for x in points {
            let w = Dd::wrap(x);
            assert!(
                w.abs().cmp_f64(limit).is_gt(),
                "wrap: |wrap({x:e})| = {:?} ≤ {limit} but {iv:?} was claimed beyond it",
                w.abs()
            );
        }
    }
    assert!(claims > count(10_000), "{claims}");
}
