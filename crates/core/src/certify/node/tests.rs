//! The interval chain ([`IntervalNode::chain`], [`IntervalNode::posture`])
//! against the float chain ([`BranchIk::chain_point`], `BranchIk::solve`):
//! on random boxes, every float value at a point of the box lies in the
//! interval enclosure.

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::{DecisionBox, IntervalNode};
use crate::Robot;
use crate::certify::interval::Iv;
use crate::forward::sample_posture;
use crate::kinematics::{Branch, forward};
use crate::kinematics::{BranchIk, Decision, InverseKinematics, Pose, Posture, planes_parallel};
use crate::structure::Structure;

/// Whether `iv` contains the angle `a` modulo 2π. A shift by 2kπ rounds, so
/// a shifted angle gets that rounding's slack (4 ulp of 2π).
fn contains_angle(iv: &Iv, a: f64) -> bool {
    iv.contains(a)
        || [-2.0, -1.0, 1.0, 2.0]
            .iter()
            .any(|k| iv.widen(4.0 * f64::EPSILON * TAU).contains(a + k * TAU))
}

/// A random scene from a posture of `pool` (random postures within the
/// limits): foot B's pose by the forward kinematics (case 1), made parallel
/// (Δ = 0, or Δ = π with S ≈ 1e-16), made exactly planar (R a turn about z
/// or a flip, in its float entries), or with a random position instead;
/// with the posture (its decision variables, its branch).
fn scene(
    robot: &Robot,
    pool: &[Posture],
    rng: &mut SmallRng,
    kind: usize,
) -> (Matrix3<f64>, Vector3<f64>, Posture) {
    let mut q = pool[rng.random_range(0..pool.len())];
    q.theta_a = rng.random_range(-PI..PI);
    match kind {
        1 | 3 => q.theta_b = q.theta_a,
        2 => q.theta_b = q.theta_a - PI,
        _ => q.theta_b = rng.random_range(-PI..PI),
    }
    let pose = forward(robot, &q);
    let mut r = *pose.rotation.matrix();
    let mut p = pose.translation.vector;
    if kind == 3 {
        let (s, c) = r[(1, 0)].atan2(r[(0, 0)]).sin_cos();
        r = if rng.random_bool(0.5) {
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        } else {
            Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0)
        };
    }
    if kind == 4 {
        let t = robot.geometry.t;
        p = Vector3::new(
            rng.random_range(-100.0..100.0),
            rng.random_range(-100.0..100.0),
            rng.random_range(-1.5 * t..1.5 * t),
        );
    }
    (r, p, q)
}

/// An interval around `c`: half-width 10^[lo, hi), off-centre by up to
/// that; one in eight a point (where the enclosures are a few ulp wide and
/// the rounding is what is tested).
fn around(rng: &mut SmallRng, c: f64, lo: f64, hi: f64) -> Iv {
    if rng.random_range(0..8) == 0 {
        return Iv::point(c);
    }
    let w = 10f64.powf(rng.random_range(lo..hi));
    let off = rng.random_range(-1.0..1.0) * w;
    Iv::new(c + off - w, c + off + w)
}

/// A point of `iv`: an end (a corner of the box) when `corner` is `Some`,
/// else uniform inside.
fn pick(rng: &mut SmallRng, iv: &Iv, corner: Option<bool>) -> f64 {
    match corner {
        Some(false) => iv.lo,
        Some(true) => iv.hi,
        None => iv.lo + (iv.hi - iv.lo) * rng.random::<f64>(),
    }
}

/// What the test saw: boxes, points checked, and the paths taken.
#[derive(Default, Debug)]
struct Seen {
    boxes: usize,
    chained: usize,
    postured: usize,
    points: usize,
    parallel: usize,
    planar: usize,
    blocks: usize,
    /// ψB of the box within leg B's limits, checked to be kept.
    legal_psi_b: usize,
}

/// Every float value of the chain at a point of the box (`dv`, `p`)
/// lies in the interval chain's enclosure `c` (and `e`'s, after the
/// centred forms); the float IK's posture is the float chain's.
fn check_point(
    ik: &BranchIk,
    dv: &Decision,
    c: &super::ChainBox,
    e: Option<&super::IvPosture>,
    context: &dyn Fn() -> String,
) -> bool {
    let Ok(f) = ik.chain_point(dv) else {
        return false;
    };
    let q = ik.solve(dv).expect("the chain solved");
    let phi2_a = f.alpha_a - f.phi1_a;
    assert_eq!((q.phi1_a, q.psi_a), (f.phi1_a, f.psi_a), "{}", context());
    let checks = [
        ("sin θA", c.sin_ta.contains(f.sin_ta)),
        ("cos θA", c.cos_ta.contains(f.cos_ta)),
        ("Q_x", c.q[0].contains(f.q[0])),
        ("Q_y", c.q[1].contains(f.q[1])),
        ("ψA", c.psi_a.contains(f.psi_a)),
        ("αA", contains_angle(&c.alpha_a, f.alpha_a)),
        ("φ1A", contains_angle(&c.phi1_a, f.phi1_a)),
        ("φ2A", contains_angle(&c.phi2_a, phi2_a)),
        ("φ2A wrapped", contains_angle(&c.phi2_a, q.phi2_a)),
        ("sin αA", c.alpha_trig[0].contains(f.alpha_a.sin())),
        ("cos αA", c.alpha_trig[1].contains(f.alpha_a.cos())),
    ];
    for (name, ok) in checks {
        assert!(ok, "{name}: {f:?} not in {c:?} at {}", context());
    }
    if let Some(e) = e {
        let checks = [
            ("centred ψA", e.psi_a.contains(f.psi_a)),
            ("centred φ1A", contains_angle(&e.phi1_a, f.phi1_a)),
            ("centred φ2A", contains_angle(&e.phi2_a, phi2_a)),
            ("sin φ1A", e.trig.phi1_a[0].contains(f.phi1_a.sin())),
            ("cos φ1A", e.trig.phi1_a[1].contains(f.phi1_a.cos())),
            ("cos φ2A", e.trig.cos_phi2_a.contains(phi2_a.cos())),
        ];
        for (name, ok) in checks {
            assert!(ok, "{name}: {f:?} not in {:?} at {}", e.psi_a, context());
        }
    }
    true
}

/// 10⁵ random decision boxes (seeded; case 1, case 2 parallel, case 2
/// exactly planar, random positions; single nodes and blocks of them), each
/// checked at its corners and at random points inside: the interval
/// chain's enclosures of sin θA, cos θA, Q, ψA, αA, φ1A and φ2A (the
/// angles modulo 2π) contain the float chain's values, before and after
/// the centred forms, and leg B's narrowed ψB keeps every ψB within leg
/// B's limits.
#[test]
fn the_interval_chain_encloses_the_float_chain() {
    let robot = Robot::default();
    let none = Structure::none();
    let mut rng = SmallRng::seed_from_u64(3);
    let mut seen = Seen::default();
    let pool: Vec<Posture> = std::iter::repeat_with(|| sample_posture(&robot, &mut rng))
        .flatten()
        .take(2_000)
        .collect();
    for n in 0..100_000 {
        let kind = n % 5;
        let (r, p, posture) = scene(&robot, &pool, &mut rng, kind);
        let parallel = planes_parallel(&r);
        let branch = Branch::of_posture(&posture, crate::kinematics::Case::of_rotation(&r));
        let block = rng.random_bool(0.25);
        let half = if block {
            let h = 10f64.powf(rng.random_range(-3.0..0.0));
            Vector3::new(h, 0.7 * h, if rng.random_bool(0.5) { 0.0 } else { 0.3 * h })
        } else {
            Vector3::zeros()
        };
        let corners = [p - half, p + half];
        let node = IntervalNode::block(&robot, &none, &r, [&corners[0], &corners[1]], branch);
        let b = DecisionBox {
            phi1_b: around(&mut rng, posture.phi1_b, -6.0, -0.3),
            phi2_b: if parallel {
                around(&mut rng, posture.phi2_b, -6.0, -0.3)
            } else {
                Iv::point(0.0)
            },
            psi_b: around(&mut rng, posture.psi_b, -5.0, 0.7),
        };
        seen.boxes += 1;
        let Ok(c) = node.chain(&b) else {
            continue;
        };
        seen.chained += 1;
        seen.parallel += usize::from(parallel);
        seen.planar += usize::from(node.planar.is_some());
        seen.blocks += usize::from(block);
        let e = node.posture(&b).ok();
        seen.postured += usize::from(e.is_some());
        // The corners of (φ1B, φ2B, ψB narrowed, foot B's block), then points inside.
        let n_corners = if parallel { 8 } else { 4 };
        for k in 0..n_corners + 4 {
            let corner = |bit: usize| (k < n_corners).then_some(k >> bit & 1 == 1);
            let phi1_b = pick(&mut rng, &b.phi1_b, corner(0));
            let psi_b = pick(&mut rng, &c.psi_b, corner(1));
            let alpha_b = if parallel {
                phi1_b + pick(&mut rng, &b.phi2_b, corner(2))
            } else {
                0.0
            };
            let dv = Decision {
                phi1_b,
                psi_b,
                alpha_b,
            };
            let at = Vector3::from_fn(|i, _| {
                let side = rng.random_bool(0.5);
                pick(&mut rng, &Iv::new(corners[0][i], corners[1][i]), Some(side))
            });
            let pose =
                Pose::from_parts(Translation3::from(at), Rotation3::from_matrix_unchecked(r));
            let ik = InverseKinematics::new(&robot, &pose).branch(branch);
            let context = || format!("box {n} {b:?} point {dv:?} at {at} R {r}");
            seen.points += usize::from(check_point(&ik, &dv, &c, e.as_ref(), &context));
            // Leg B's narrowing: a ψB of the box within leg B's limits is kept.
            let dv = Decision {
                psi_b: pick(&mut rng, &b.psi_b, None),
                ..dv
            };
            if let Ok(q) = ik.solve(&dv)
                && q.leg_b().check_limits(&robot).is_ok()
            {
                assert!(c.psi_b.contains(dv.psi_b), "narrowed ψB at {}", context());
                seen.legal_psi_b += 1;
            }
        }
    }
    println!("{seen:?}");
    assert!(seen.chained > 60_000 && seen.postured > 40_000, "{seen:?}");
    assert!(seen.points > 500_000 && seen.parallel > 20_000, "{seen:?}");
    assert!(seen.planar > 10_000 && seen.blocks > 10_000, "{seen:?}");
    assert!(seen.legal_psi_b > 100_000, "{seen:?}");
}
