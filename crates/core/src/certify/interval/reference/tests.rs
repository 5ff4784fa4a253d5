//! Tests of the reference itself: the error-free transformations and the
//! exact signs against integer arithmetic (i128), the double-double's
//! operations against exact sign tests, and its √, sin, cos, atan2 against
//! values computed with 300-bit mpmath and against identities.

use super::*;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::cmp::Ordering::{Equal, Greater, Less};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, SQRT_2};

/// A finite float as m·2^e with an odd integer m (or 0).
fn decompose(x: f64) -> (i128, i32) {
    let bits = x.to_bits();
    let (sign, e, m) = (
        bits >> 63,
        ((bits >> 52) & 0x7ff) as i32,
        bits & ((1 << 52) - 1),
    );
    let (m, e) = if e == 0 {
        (m, -1074)
    } else {
        (m | (1 << 52), e - 1075)
    };
    if m == 0 {
        return (0, 0);
    }
    let tz = m.trailing_zeros();
    let m = (m >> tz) as i128;
    (if sign == 1 { -m } else { m }, e + tz as i32)
}

/// The exact sign of Σ terms + Σ products, by integers; `None` when the
/// exponents are too far apart for an i128.
fn exact_sign(terms: &[f64], products: &[(f64, f64)]) -> Option<Ordering> {
    let mut parts: Vec<(i128, i32)> = terms.iter().map(|&t| decompose(t)).collect();
    for &(a, b) in products {
        let ((ma, ea), (mb, eb)) = (decompose(a), decompose(b));
        parts.push((ma * mb, ea + eb));
    }
    let parts: Vec<_> = parts.into_iter().filter(|p| p.0 != 0).collect();
    let Some(e0) = parts.iter().map(|p| p.1).min() else {
        return Some(Equal);
    };
    let mut sum: i128 = 0;
    for (m, e) in parts {
        let shifted = m.checked_mul(1i128.checked_shl((e - e0) as u32)?)?;
        if shifted.unsigned_abs() >= 1 << 120 {
            return None;
        }
        sum = sum.checked_add(shifted)?;
    }
    Some(sum.cmp(&0))
}

/// A random float: random sign and mantissa, exponent in [emin, emax].
fn float(rng: &mut SmallRng, emin: i32, emax: i32) -> f64 {
    let e = rng.random_range(emin..=emax);
    let m = 1.0 + (rng.random::<u64>() >> 12) as f64 / (1u64 << 52) as f64;
    let x = ldexp(m, e);
    if rng.random_bool(0.5) { -x } else { x }
}

#[test]
fn two_sum_and_two_prod_are_exact() {
    let mut rng = SmallRng::seed_from_u64(11);
    let mut checked = 0;
    for _ in 0..100_000 {
        let e = rng.random_range(-1070..960);
        let (a, b) = (float(&mut rng, e, e + 60), float(&mut rng, e, e + 60));
        let (s, err) = two_sum(a, b);
        assert_eq!(exact_sign(&[s, err, -a, -b], &[]), Some(Equal), "{a} + {b}");
        let e = rng.random_range(-480..480);
        let (a, b) = (float(&mut rng, e, e + 30), float(&mut rng, -e, -e + 30));
        let (p, err) = two_prod(a, b);
        if let Some(sign) = exact_sign(&[p, err], &[(-a, b)]) {
            assert_eq!(sign, Equal, "{a} · {b}");
            checked += 1;
        }
    }
    assert!(checked > 90_000);
}

#[test]
fn exact_signs_agree_with_integers() {
    let mut rng = SmallRng::seed_from_u64(12);
    let mut decided = [0; 3];
    for _ in 0..100_000 {
        // Sums of up to 8 terms, with cancellation.
        let e = rng.random_range(-1074..900);
        let n = rng.random_range(1..=8);
        let mut t: Vec<f64> = (0..n).map(|_| float(&mut rng, e, e + 50)).collect();
        if n >= 3 && rng.random_bool(0.5) {
            // A near-exact cancellation of the first two.
            let (s, err) = two_sum(t[0], t[1]);
            t[2] = -s;
            if n >= 4 {
                t[3] = -err;
            }
        }
        let want = exact_sign(&t, &[]).unwrap_or_else(|| panic!("{t:?}"));
        assert_eq!(sum_sign(&t), want, "{t:?}");
        decided[(want as i32 + 1) as usize] += 1;
        // x·y − b for b next to fl(x·y), at every magnitude.
        let ex = rng.random_range(-1074..1023);
        let ey = rng.random_range((-1074 - ex).max(-1074)..(1023 - ex).min(1023));
        let (x, y) = (float(&mut rng, ex, ex), float(&mut rng, ey, ey));
        let p = x * y;
        if p.is_finite() {
            let near = [p.next_down(), p, p.next_up(), 2.0 * p, p / 4.0, 0.0];
            for b in near.into_iter().filter(|b| b.is_finite()) {
                if let Some(want) = exact_sign(&[-b], &[(x, y)]) {
                    assert_eq!(sign_prod_minus(x, y, b), want, "{x}·{y} − {b}");
                }
            }
            if p != 0.0 {
                assert_eq!(sign_prod_minus(x, y, p.next_up()), Less, "{x}·{y}");
                assert_eq!(sign_prod_minus(x, y, p.next_down()), Greater, "{x}·{y}");
            }
        }
    }
    assert!(decided.iter().all(|&d| d > 1_000), "{decided:?}");
}

/// Whether v lies within rel·|hi| of hi + lo, decided exactly.
fn close(v: Dd, (hi, lo): Pair, rel: f64) -> bool {
    let d = rel * hi.abs();
    sum_sign(&[v.hi, v.lo, -hi, -lo, -d]) != Greater && sum_sign(&[v.hi, v.lo, -hi, -lo, d]) != Less
}

#[test]
fn double_double_arithmetic_is_accurate() {
    let mut rng = SmallRng::seed_from_u64(13);
    for _ in 0..20_000 {
        let dd = |rng: &mut SmallRng| {
            let h = float(rng, -60, 60);
            Dd::new(h, h * float(rng, -60, -54))
        };
        let (x, y) = (dd(&mut rng), dd(&mut rng));
        let bound = |v: Dd, rel: f64| rel * v.hi.abs();
        // Sum: x + y − s within 3u²·|s| (plus the exact value's own terms).
        let s = x.add(y);
        let d = bound(s, 1e-31);
        assert_eq!(
            sum_sign(&[x.hi, x.lo, y.hi, y.lo, -s.hi, -s.lo, d]),
            Greater
        );
        assert_eq!(sum_sign(&[x.hi, x.lo, y.hi, y.lo, -s.hi, -s.lo, -d]), Less);
        // Product: the four exact partial products.
        let p = x.mul(y);
        let d = bound(p, 1e-31);
        let mut terms = vec![-p.hi, -p.lo];
        for (a, b) in [(x.hi, y.hi), (x.hi, y.lo), (x.lo, y.hi), (x.lo, y.lo)] {
            let (ph, pl) = two_prod(a, b);
            terms.extend([ph, pl]);
        }
        terms.push(d);
        assert_eq!(sum_sign(&terms), Greater, "{x:?}·{y:?}");
        *terms.last_mut().unwrap() = -d;
        assert_eq!(sum_sign(&terms), Less, "{x:?}·{y:?}");
        // Quotient of floats: a − (q ± δ)·b changes sign.
        let (a, b) = (x.hi, y.hi);
        let q = Dd::from(a).div(Dd::from(b));
        let d = bound(q, 1e-31);
        let residual = |shift: f64| {
            let mut t = vec![a];
            for c in [q.hi, q.lo, shift] {
                let (ph, pl) = two_prod(-c, b);
                t.extend([ph, pl]);
            }
            sum_sign(&t) as i32 * if b > 0.0 { 1 } else { -1 }
        };
        assert_eq!((residual(-d), residual(d)), (1, -1), "{a}/{b}");
        // Root: (r − δ)² < a < (r + δ)².
        let a = a.abs();
        let r = Dd::from(a).sqrt();
        let d = bound(r, 1e-31);
        for (shift, want) in [(-d, Less), (d, Greater)] {
            let c = [r.hi, r.lo, shift];
            let mut t = vec![-a];
            for i in 0..3 {
                for j in 0..3 {
                    let (ph, pl) = two_prod(c[i], c[j]);
                    t.extend([ph, pl]);
                }
            }
            assert_eq!(sum_sign(&t), want, "√{a}");
        }
    }
    let consts = [
        (2.0, (SQRT_2, -9.667_293_313_452_913e-17)),
        (3.0, (1.732_050_807_568_877_2, 1.003_508_422_180_690_3e-16)),
        (0.1, (0.316_227_766_016_837_94, 8.004_969_469_767_158e-19)),
        (1e-20, (1e-10, -6.385_556_158_839_296e-27)),
        (1e300, (1e150, 4.541_678_395_516_483_7e133)),
        (5e-324, (2.222_758_749_485_077_5e-162, 0.0)),
    ];
    for (x, want) in consts {
        assert!(close(Dd::from(x).sqrt(), want, 1e-31), "√{x}");
    }
}

/// A double-double as (hi, lo).
type Pair = (f64, f64);

/// sin and cos at floats, by 300-bit mpmath: (x, sin x, cos x).
const SIN_COS: [(f64, Pair, Pair); 13] = [
    (
        1.0,
        (0.841_470_984_807_896_5, 1.776_845_092_935_536e-18),
        (0.540_302_305_868_139_8, -4.760_954_612_604_417e-17),
    ),
    (
        0.5,
        (0.479_425_538_604_203, -5.103_969_860_556_013e-18),
        (0.877_582_561_890_372_8, -4.262_314_986_428e-17),
    ),
    (
        3.0,
        (0.141_120_008_059_867_2, 8.577_269_787_017_502e-18),
        (-0.989_992_496_600_445_4, -4.206_026_156_609_973_4e-17),
    ),
    (1e-8, (1e-8, -1.666_666_666_666_666_8e-25), (1.0, -5e-17)),
    (1e-300, (1e-300, 0.0), (1.0, 0.0)),
    (
        355.0,
        (-3.014_435_335_948_845e-5, 1.301_264_399_104_634_7e-21),
        (-0.999_999_999_545_659, 1.057_461_284_664_352_1e-17),
    ),
    (
        1e6,
        (-0.349_993_502_171_292_94, -1.595_284_880_932_396_8e-17),
        (0.936_752_127_533_144_7, 4.637_088_260_214_747e-17),
    ),
    (
        1_099_511_627_776.0,
        (-0.405_705_011_532_828_73, 1.003_818_670_147_651_3e-17),
        (-0.914_004_071_991_557, -2.561_569_827_021_248_2e-17),
    ),
    (
        17_592_186_044_416.5,
        (0.783_833_494_722_857_9, -4.135_863_370_111_414e-17),
        (0.620_971_056_129_471_8, -3.763_922_076_683_053_3e-17),
    ),
    (
        -7.25,
        (-0.823_080_879_011_505_5, 4.782_695_371_371_335e-17),
        (0.567_924_173_288_694_8, 4.202_033_681_904_503e-17),
    ),
    (
        100.0,
        (-0.506_365_641_109_758_8, -3.050_947_053_792_115e-18),
        (0.862_318_872_287_683_9, 4.334_809_858_136_501e-17),
    ),
    // The floats nearest 10⁵·π and (10⁵ + ½)·π.
    (
        314_159.265_358_979_35,
        (2.424_700_691_716_521_4e-11, 6.807_209_262_185_678e-30),
        (1.0, -2.939_586_722_205_289e-22),
    ),
    (
        314_160.836_155_306_14,
        (1.0, -2.350_906_154_654_984_7e-22),
        (-2.168_366_276_557_069_5e-11, 2.835_777_114_716_391_4e-28),
    ),
];

/// atan2 at floats, by 300-bit mpmath: (y, x, atan2(y, x)).
const ATAN2: [(f64, f64, Pair); 10] = [
    (1.0, 1.0, (FRAC_PI_4, 3.061_616_997_868_383e-17)),
    (
        1.0,
        2.0,
        (0.463_647_609_000_806_1, 2.269_877_745_296_168_7e-17),
    ),
    (
        -1.0,
        -3.0,
        (-2.819_842_099_193_151, -5.903_613_615_775_535e-17),
    ),
    (1e-300, -1.0, (PI, 1.224_646_799_147_353_2e-16)),
    (
        0.5,
        -2.0,
        (2.896_613_990_462_929, 1.950_326_511_428_876e-16),
    ),
    (
        -3.0,
        0.25,
        (-1.487_655_094_906_455_3, -7.844_371_739_461_077e-17),
    ),
    (
        1e-5,
        1.0,
        (9.999_999_999_666_668e-6, -4.575_803_486_027_043e-22),
    ),
    (
        7.0,
        -1e-9,
        (1.570_796_326_937_753_8, -7.747_034_441_933_818e-17),
    ),
    (
        -1e-9,
        -7.0,
        (-3.141_592_653_446_936_3, 1.829_218_455_586_214_6e-16),
    ),
    (1e100, 3e-100, (FRAC_PI_2, 6.123_233_995_736_766e-17)),
];

#[test]
fn sin_cos_and_atan2_match_high_precision_values() {
    for (x, s, c) in SIN_COS {
        let (ds, dc) = Dd::from(x).sin_cos();
        assert!(close(ds, s, 1e-30), "sin {x}: {ds:?} ≠ {s:?}");
        assert!(close(dc, c, 1e-30), "cos {x}: {dc:?} ≠ {c:?}");
    }
    // sin and cos of the float π and π/2 (their distance to the real π).
    let pi_lo = Dd::PI.lo;
    assert!(close(
        Dd::from(PI).sin(),
        (pi_lo, -2.994_769_809_718_34e-33),
        1e-30
    ));
    assert!(close(
        Dd::from(FRAC_PI_2).cos(),
        (pi_lo / 2.0, -1.497_384_904_859_169_8e-33),
        1e-30
    ));
    assert!(close(
        Dd::from(FRAC_PI_2).sin(),
        (1.0, -1.874_699_728_327_322e-33),
        1e-32
    ));
    for (y, x, a) in ATAN2 {
        let d = Dd::atan2(Dd::from(y), Dd::from(x));
        assert!(close(d, a, 1e-30), "atan2({y}, {x}): {d:?} ≠ {a:?}");
    }
    assert!(close(
        Dd::wrap(7.0),
        (0.716_814_692_820_413_5, -2.288_475_490_443_932_7e-17),
        1e-30
    ));
    assert!(close(
        Dd::wrap(-1000.0),
        (-0.973_536_158_445_750_1, -2.505_995_145_716_353_3e-17),
        1e-30
    ));
}

#[test]
fn sin_cos_and_atan2_satisfy_identities() {
    let mut rng = SmallRng::seed_from_u64(14);
    let one = Dd::from(1.0);
    for n in 0..20_000 {
        let x = match n % 4 {
            0 => rng.random_range(-4.0..4.0),
            1 => float(&mut rng, -40, 44),
            // Next to a multiple of π/2 (sin or cos near 0 and ±1).
            2 => {
                let m = rng.random_range(-1_000_000_i64..1_000_000) as f64;
                let c = Dd::prod(m, HALF_PI[0]).add(Dd::prod(m, HALF_PI[1])).hi;
                c + rng.random_range(-4..=4) as f64 * c.abs().max(1.0) * f64::EPSILON
            }
            _ => rng.random_range(-1e-3..1e-3),
        };
        let (s, c) = Dd::from(x).sin_cos();
        // sin² + cos² = 1.
        let norm = s.mul(s).add(c.mul(c)).sub(one);
        assert!(norm.hi.abs() < 1e-30, "sin²+cos² {x}: {norm:?}");
        // sin 2x = 2 sin x cos x, cos 2x = 1 − 2 sin² x (2x is exact).
        if (2.0 * x).abs() < 2f64.powi(45) {
            let (s2, c2) = Dd::from(2.0 * x).sin_cos();
            let e1 = s2.sub(s.mul(c).mul_f64(2.0));
            let e2 = c2.sub(one.sub(s.mul(s).mul_f64(2.0)));
            assert!(
                e1.hi.abs() < 1e-30 && e2.hi.abs() < 1e-30,
                "double angle {x}"
            );
        }
        // atan2(ρ sin x, ρ cos x) = x for x in (−π, π), any ρ.
        let t = rng.random_range(-PI..PI);
        let (st, ct) = Dd::from(t).sin_cos();
        let rho = ldexp(1.0, rng.random_range(-400..400));
        let back = Dd::atan2(st.mul_f64(rho), ct.mul_f64(rho)).sub(Dd::from(t));
        assert!(back.hi.abs() < 1e-30, "atan2(sin {t}, cos {t}): {back:?}");
        // atan2(y, x) + atan2(x, y) = π/2 for x, y > 0; atan2(−y, x) = −atan2(y, x).
        let (y, x) = (
            float(&mut rng, -100, 100).abs(),
            float(&mut rng, -100, 100).abs(),
        );
        let sum = Dd::atan2(Dd::from(y), Dd::from(x)).add(Dd::atan2(Dd::from(x), Dd::from(y)));
        assert!(
            close(sum, (FRAC_PI_2, HALF_PI[1]), 1e-30),
            "atan2({y}, {x}) + atan2({x}, {y})"
        );
        let odd = Dd::atan2(Dd::from(-y), Dd::from(-x)).add(Dd::atan2(Dd::from(y), Dd::from(-x)));
        assert!(odd.hi.abs() < 1e-30, "atan2(±{y}, −{x})");
    }
}
