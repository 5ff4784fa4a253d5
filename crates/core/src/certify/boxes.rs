//! The robot's boxes over a box of decision variables, and a certain
//! intersection test (`docs/certified.md`, "Interference").
//!
//! Two convex boxes intersect iff they share a point. Over a family of
//! configurations, a point x that lies in both boxes for **every**
//! configuration proves that every pair intersects. Each box is kept as a
//! rigid frame — a fixed rotation, then a turn about its z axis by an
//! angle interval (a joint angle: φ1A, φ1B, αA), then for the hip a tilt
//! about its y axis by θA — so that the local coordinates of x are
//! enclosed as ρ·cos(θ − β) and ρ·sin(β − θ), one angle interval each:
//! no wrapping effect from enclosing the axes component by component.
//! The point is chosen at the family's middle configuration, by
//! alternating projections onto the two middle boxes shrunk by a depth
//! (deepest first), else by clipping lines of one middle box against the
//! other. Failing that, the overlap on every separating axis over the
//! family is tried; against a beam, also the robot boxes' axes clipped
//! against it ([`segment_in_beam`]). Candidate points are screened in
//! floats first (`chord`). A margin of [`CERTAIN_MARGIN`] inside every
//! face covers the float frames (orthonormal to 1e-6, as validated)
//! against exact ones; for a beam, a point that deep inside both boxes
//! holds a ball of that radius, so the overlap along every axis
//! exceeds the penetration tolerance τ.

use nalgebra::{Matrix3, Vector3};

use super::interval::Iv;
use crate::collision::Obb;
use crate::robot::Robot;
use crate::structure::PENETRATION_DEPTH;
use chord::TurnChord;
mod chord;

/// How deep inside every face (cm) the common point must be.
pub const CERTAIN_MARGIN: f64 = 1e-4;

/// An oriented box whose pose and extents are enclosures: local
/// coordinates v = Y(θ)ᵀ · Rz(turn)ᵀ · frameᵀ · (x − origin) lie in
/// [lo, hi] along each axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IvBox {
    /// The frame's origin in {A} (cm).
    pub origin: [Iv; 3],
    /// A fixed rotation (float columns, taken as exact data).
    pub frame: Matrix3<f64>,
    /// The turn about the frame's z axis (rad).
    pub turn: Iv,
    /// Its sine and cosine, computed once (every point tested reads them).
    pub turn_sc: (Iv, Iv),
    /// sin and cos of the tilt about the turned y axis (the hip's θA;
    /// `None`: no tilt).
    pub tilt: Option<(Iv, Iv)>,
    /// Lower ends of the box along its local axes (cm).
    pub lo: [Iv; 3],
    /// Upper ends of the box along its local axes (cm).
    pub hi: [Iv; 3],
}

fn point3(v: &Vector3<f64>) -> [Iv; 3] {
    [Iv::point(v.x), Iv::point(v.y), Iv::point(v.z)]
}

/// Rᵀ·u in interval arithmetic.
fn transpose_mul(r: &Matrix3<f64>, u: &[Iv; 3]) -> [Iv; 3] {
    [0, 1, 2].map(|j| {
        u[0].scale(r[(0, j)])
            .add(&u[1].scale(r[(1, j)]))
            .add(&u[2].scale(r[(2, j)]))
    })
}

/// Rz(θ)ᵀ·u for every θ in `turn` and u in the box `u`: the naive form and
/// the polar form ρ·cos(θ − β), ρ·sin(β − θ), intersected (both enclose).
fn unturn(u: &[Iv; 3], turn: &Iv, (s, c): (Iv, Iv)) -> [Iv; 3] {
    let naive = [
        u[0].mul(&c).add(&u[1].mul(&s)),
        u[1].mul(&c).sub(&u[0].mul(&s)),
    ];
    let rho = u[0]
        .sqr()
        .add(&u[1].sqr())
        .sqrt()
        .expect("a sum of squares");
    let beta = Iv::atan2(&u[1], &u[0]);
    let polar = [
        rho.mul(&turn.sub(&beta).cos()),
        rho.mul(&beta.sub(turn).sin()),
    ];
    let best = |k: usize| naive[k].intersect(&polar[k]).unwrap_or(naive[k]);
    [best(0), best(1), u[2]]
}

impl IvBox {
    /// A box of fixed pose: local coordinates from `origin` along the
    /// columns of `frame`, within [lo, hi].
    fn fixed(origin: &[Iv; 3], frame: &Matrix3<f64>, lo: [f64; 3], hi: [f64; 3]) -> IvBox {
        IvBox {
            origin: *origin,
            frame: *frame,
            turn: Iv::point(0.0),
            turn_sc: (Iv::point(0.0).sin(), Iv::point(0.0).cos()),
            tilt: None,
            lo: lo.map(Iv::point),
            hi: hi.map(Iv::point),
        }
    }

    /// A foot's box, as [`Obb::foot`]: from the foot frame's origin, x
    /// within ±p/2, y within [−foot_height, 0], z within ±foot_depth/2.
    pub(crate) fn foot(robot: &Robot, origin: &[Iv; 3], axes: &Matrix3<f64>) -> IvBox {
        let c = &robot.collision;
        let half = [0.5 * robot.geometry.p, 0.0, 0.5 * c.foot_depth];
        IvBox::fixed(
            origin,
            axes,
            [-half[0], -c.foot_height, -half[2]],
            [half[0], 0.0, half[2]],
        )
    }

    /// A body box, as [`Obb::body`]: axes frame·Rz(turn) (its y column the
    /// body axis), from `origin` over the leg length ψ: x within ±w/2, y
    /// within [0, ψ], z within ±d/2.
    pub(crate) fn body(
        half_xz: [f64; 2],
        origin: &[Iv; 3],
        frame: &Matrix3<f64>,
        turn: &Iv,
        psi: &Iv,
    ) -> IvBox {
        IvBox {
            origin: *origin,
            frame: *frame,
            turn: *turn,
            turn_sc: (turn.sin(), turn.cos()),
            tilt: None,
            lo: [
                Iv::point(-half_xz[0]),
                Iv::point(0.0),
                Iv::point(-half_xz[1]),
            ],
            hi: [Iv::point(half_xz[0]), *psi, Iv::point(half_xz[1])],
        }
    }

    /// The hip box, as [`Obb::hip`]: axes Rz(αA)·Y(θA) (x from hip pivot A
    /// towards B, y along hip axis A), from hip pivot A `ha`: x within
    /// [0, t], y within ±h_h/2, z within ±d_h/2 (`half`: t/2, h_h/2, d_h/2).
    pub(crate) fn hip(half: [f64; 3], ha: &[Iv; 3], alpha_a: &Iv, tilt: (Iv, Iv)) -> IvBox {
        IvBox {
            origin: *ha,
            frame: Matrix3::identity(),
            turn: *alpha_a,
            turn_sc: (alpha_a.sin(), alpha_a.cos()),
            tilt: Some(tilt),
            lo: [Iv::point(0.0), Iv::point(-half[1]), Iv::point(-half[2])],
            hi: [
                Iv::point(2.0 * half[0]),
                Iv::point(half[1]),
                Iv::point(half[2]),
            ],
        }
    }

    /// A fixed box (a beam).
    pub(crate) fn from_obb(b: &Obb) -> IvBox {
        let h = b.half_extents;
        IvBox::fixed(
            &point3(&b.centre),
            &b.axes,
            [-h.x, -h.y, -h.z],
            [h.x, h.y, h.z],
        )
    }

    /// Enclosure of the local coordinates of `x` over the family.
    pub(crate) fn local(&self, x: &Vector3<f64>) -> [Iv; 3] {
        let d = [0, 1, 2].map(|i| Iv::point(x[i]).sub(&self.origin[i]));
        let u = unturn(&transpose_mul(&self.frame, &d), &self.turn, self.turn_sc);
        match &self.tilt {
            None => u,
            Some((s, c)) => [
                c.mul(&u[0]).sub(&s.mul(&u[2])),
                u[1],
                s.mul(&u[0]).add(&c.mul(&u[2])),
            ],
        }
    }

    /// The float box at the middle of every enclosure (for choosing a
    /// common point): centre, unit axes, half-extents.
    pub(crate) fn middle(&self) -> Option<Obb> {
        let turn = self.turn.mid();
        let mut axes = self.frame * Matrix3::new_rotation(turn);
        if let Some((s, c)) = &self.tilt {
            let (s, c) = (s.mid(), c.mid());
            let n = (s * s + c * c).sqrt();
            let (s, c) = (s / n, c / n);
            let y = Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c);
            axes *= y;
        }
        let lo = self.lo.map(|v| v.hi);
        let hi = self.hi.map(|v| v.lo);
        if (0..3).any(|k| hi[k] <= lo[k]) {
            return None;
        }
        let origin = Vector3::new(
            self.origin[0].mid(),
            self.origin[1].mid(),
            self.origin[2].mid(),
        );
        let local_centre = Vector3::new(
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        );
        Some(Obb {
            centre: origin + axes * local_centre,
            axes,
            half_extents: Vector3::new(
                0.5 * (hi[0] - lo[0]),
                0.5 * (hi[1] - lo[1]),
                0.5 * (hi[2] - lo[2]),
            ),
        })
    }

    /// Whether `x` lies inside the box, `margin` inside every face, for
    /// every box of the family.
    fn certainly_holds(&self, x: &Vector3<f64>, margin: f64) -> bool {
        let v = self.local(x);
        (0..3).all(|k| v[k].lo >= self.lo[k].hi + margin && v[k].hi <= self.hi[k].lo - margin)
    }
}

/// The point of the float box shrunk by `depth` nearest to `x`.
fn clamp_into(b: &Obb, depth: f64, x: &Vector3<f64>) -> Vector3<f64> {
    let d = x - b.centre;
    let mut out = b.centre;
    for k in 0..3 {
        let axis = b.axes.column(k);
        let h = (b.half_extents[k] - depth).max(0.0);
        out += axis * axis.dot(&d).clamp(-h, h);
    }
    out
}

/// A point inside both boxes at least `depth`/2 inside each, by
/// alternating projections onto them shrunk by `depth` (`None` when those
/// do not find one).
fn common_point(a: &Obb, b: &Obb, depth: f64) -> Option<Vector3<f64>> {
    let inside = |m: &Obb, x: &Vector3<f64>| {
        let d = x - m.centre;
        (0..3).all(|k| m.axes.column(k).dot(&d).abs() <= m.half_extents[k] - 0.5 * depth)
    };
    let mut x = 0.5 * (a.centre + b.centre);
    for _ in 0..60 {
        x = clamp_into(a, depth, &clamp_into(b, depth, &x));
        if inside(b, &x) {
            return inside(a, &x).then_some(x);
        }
    }
    None
}

/// The part [t0, t1] of the line x0 + t·u (t within `range`) inside the
/// float box shrunk by `depth` (slab clipping in the box's frame).
fn clip(
    b: &Obb,
    depth: f64,
    x0: &Vector3<f64>,
    u: &Vector3<f64>,
    range: (f64, f64),
) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = range;
    let d = x0 - b.centre;
    for k in 0..3 {
        let axis = b.axes.column(k);
        let (o, v) = (axis.dot(&d), axis.dot(u));
        let h = b.half_extents[k] - depth;
        if h < 0.0 {
            return None;
        }
        if v.abs() < 1e-12 {
            if o.abs() > h {
                return None;
            }
            continue;
        }
        let (a, c) = ((-h - o) / v, (h - o) / v);
        t0 = t0.max(a.min(c));
        t1 = t1.min(a.max(c));
        if t0 > t1 {
            return None;
        }
    }
    Some((t0, t1))
}

/// Common points of two float boxes by clipping lines of one against the
/// other: lines parallel to `a`'s longest axis through its centre and
/// through points halfway to its faces, each clipped to `a` and to `b`
/// shrunk by `depth`; the middle of each clipped part. Exact where
/// alternating projections converge slowly (long boxes meeting at a
/// shallow angle).
fn clipped_points(a: &Obb, b: &Obb, depth: f64) -> impl Iterator<Item = Vector3<f64>> {
    let long = (0..3)
        .max_by(|&i, &j| a.half_extents[i].total_cmp(&a.half_extents[j]))
        .expect("three axes");
    let (i, j) = ((long + 1) % 3, (long + 2) % 3);
    let u: Vector3<f64> = a.axes.column(long).into();
    let h = (a.half_extents[long] - depth).max(0.0);
    let a = *a;
    let b = *b;
    let offsets = [(0.0, 0.0), (0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)];
    offsets.into_iter().filter_map(move |(si, sj)| {
        let x0 = a.centre
            + a.axes.column(i) * (si * (a.half_extents[i] - depth).max(0.0))
            + a.axes.column(j) * (sj * (a.half_extents[j] - depth).max(0.0));
        let (t0, t1) = clip(&b, depth, &x0, &u, (-h, h))?;
        Some(x0 + u * (0.5 * (t0 + t1)))
    })
}

/// Whether the boxes share a point `margin` inside both, for every box of
/// both families: tries common points of the middle boxes from the deepest
/// down (nothing when the middle boxes do not overlap by `margin`).
fn certainly_share(a: &IvBox, b: &IvBox, margin: f64) -> bool {
    middles_meet(a, b, margin).is_some_and(|(ma, mb)| share_at(a, b, &ma, &mb, margin))
}

/// The families' middle boxes when they overlap by `2·margin` (a
/// configuration of the families where the boxes do not meet rules out
/// every certain test).
fn middles_meet(a: &IvBox, b: &IvBox, margin: f64) -> Option<(Obb, Obb)> {
    let (ma, mb) = (a.middle()?, b.middle()?);
    // `penetrates` rejects by bounding spheres first (most pairs).
    ma.penetrates(&mb, 2.0 * margin).then_some((ma, mb))
}

/// [`certainly_share`] with the middle boxes `ma`, `mb` already known to
/// overlap.
fn share_at(a: &IvBox, b: &IvBox, ma: &Obb, mb: &Obb, margin: f64) -> bool {
    let (ma, mb) = (*ma, *mb);
    let smallest = ma.half_extents.min().min(mb.half_extents.min());
    let Some(chords) = TurnChord::both(a, b, margin) else {
        return false;
    };
    let holds = |x: &Vector3<f64>| {
        chords.iter().all(|c| c.may_hold(x)) && [a, b].iter().all(|f| f.certainly_holds(x, margin))
    };
    for fraction in [0.3, 0.1] {
        let depth = (fraction * smallest).max(margin);
        if let Some(x) = common_point(&ma, &mb, depth)
            && holds(&x)
        {
            return true;
        }
    }
    for fraction in [0.3, 0.1] {
        let depth = (fraction * smallest).max(margin);
        if clipped_points(&ma, &mb, depth).any(|x| holds(&x))
            || clipped_points(&mb, &ma, depth).any(|x| holds(&x))
        {
            return true;
        }
    }
    false
}

/// The widest turn interval (rad, ≈ 3°) over which the per-axis test is
/// tried (allowing wider ones: 3 % fewer boxes and a quarter more time on
/// the case-1 scene at 200×200).
const SAT_TURN: f64 = 0.05;

/// An interval 3-vector.
type V3 = [Iv; 3];

fn dot(u: &V3, v: &V3) -> Iv {
    u[0].mul(&v[0]).add(&u[1].mul(&v[1])).add(&u[2].mul(&v[2]))
}

fn cross3(u: &V3, v: &V3) -> V3 {
    [
        u[1].mul(&v[2]).sub(&u[2].mul(&v[1])),
        u[2].mul(&v[0]).sub(&u[0].mul(&v[2])),
        u[0].mul(&v[1]).sub(&u[1].mul(&v[0])),
    ]
}

/// The family's boxes as (axes, centre, half-extents' lower bounds): the
/// axes frame·Rz(turn)·Y(tilt) as interval columns, the centre enclosed.
fn enclosed_frame(b: &IvBox) -> ([V3; 3], V3, [f64; 3]) {
    let (s, c) = b.turn_sc;
    let f = |i: usize, j: usize| b.frame[(i, j)];
    // frame·Rz(turn): columns frame·(c, s, 0), frame·(−s, c, 0), frame·e_z.
    let mut axes: [V3; 3] = [
        std::array::from_fn(|i| c.scale(f(i, 0)).add(&s.scale(f(i, 1)))),
        std::array::from_fn(|i| c.scale(f(i, 1)).sub(&s.scale(f(i, 0)))),
        std::array::from_fn(|i| Iv::point(f(i, 2))),
    ];
    if let Some((st, ct)) = &b.tilt {
        let (x, z) = (axes[0], axes[2]);
        axes[0] = std::array::from_fn(|i| ct.mul(&x[i]).sub(&st.mul(&z[i])));
        axes[2] = std::array::from_fn(|i| st.mul(&x[i]).add(&ct.mul(&z[i])));
    }
    let mid: [Iv; 3] = std::array::from_fn(|k| b.lo[k].add(&b.hi[k]).scale(0.5));
    let centre = std::array::from_fn(|i| {
        (0..3).fold(b.origin[i], |acc, k| acc.add(&axes[k][i].mul(&mid[k])))
    });
    let half = std::array::from_fn(|k| (0.5 * (b.hi[k].lo - b.lo[k].hi)).next_down().max(0.0));
    (axes, centre, half)
}

/// Whether the projections of the boxes overlap on all 15 axes of the
/// separating-axis test for every configuration of the families (touching
/// counts): then no axis separates any pair, and every pair intersects.
/// Each axis is enclosed as an interval vector (not normalised: the test is
/// homogeneous in it), the centres' distance along it from above, the
/// projected radii from below (with each box's smallest half-extents).
fn certainly_overlap_on_every_axis(a: &IvBox, b: &IvBox) -> bool {
    // Over wider turns the enclosed axes are too loose to pass: not tried.
    if a.turn.width() > SAT_TURN || b.turn.width() > SAT_TURN {
        return false;
    }
    let (aa, ca, ha) = enclosed_frame(a);
    let (ab, cb, hb) = enclosed_frame(b);
    let d: V3 = std::array::from_fn(|i| cb[i].sub(&ca[i]));
    let overlaps = |l: &V3| {
        let reach = |axes: &[V3; 3], half: &[f64; 3]| {
            (0..3).fold(0.0, |acc, k| {
                acc + (half[k] * dot(l, &axes[k]).abs().lo).next_down()
            })
        };
        let size = l.iter().map(|v| v.abs().hi).sum::<f64>();
        dot(l, &d).abs().hi + CERTAIN_MARGIN * size
            <= (reach(&aa, &ha) + reach(&ab, &hb)).next_down()
    };
    aa.iter().all(&overlaps)
        && ab.iter().all(&overlaps)
        && aa
            .iter()
            .all(|u| ab.iter().all(|v| overlaps(&cross3(u, v))))
}

/// Whether the boxes intersect for every configuration of the families
/// (the robot's own pairs: touching counts): a common point, or the
/// overlap on every separating axis.
pub(crate) fn certainly_intersect(a: &IvBox, b: &IvBox) -> bool {
    middles_meet(a, b, CERTAIN_MARGIN).is_some_and(|(ma, mb)| {
        share_at(a, b, &ma, &mb, CERTAIN_MARGIN) || certainly_overlap_on_every_axis(a, b)
    })
}

/// Whether the segment from `e0` to `e1` (enclosures, cm, {A}) — the axis
/// of a robot box whose half-extents across it are at least `half` and
/// whose length is at least `length` — meets the beam shrunk by a margin m
/// at a point at least m from both its ends, for every configuration: the
/// parameter windows in which the segment lies within each of the beam's
/// slabs (clipping, in interval arithmetic) certainly overlap inside
/// [m/length, 1 − m/length]. A ball of radius m about that point then lies
/// in both boxes, so they overlap by more than τ along every axis. m =
/// 2·max([`CERTAIN_MARGIN`], τ) also covers the float beam frame.
pub(crate) fn segment_in_beam(beam: &Obb, e0: &V3, e1: &V3, half: f64, length: f64) -> bool {
    let m = 2.0 * CERTAIN_MARGIN.max(PENETRATION_DEPTH);
    if half <= m || length <= 2.0 * m {
        return false;
    }
    let local = |e: &[Iv; 3]| {
        let d: [Iv; 3] = std::array::from_fn(|i| e[i].sub(&Iv::point(beam.centre[i])));
        transpose_mul(&beam.axes, &d)
    };
    let (l0, l1) = (local(e0), local(e1));
    let mut enter = m / length;
    let mut exit = 1.0 - m / length;
    for k in 0..3 {
        let h = Iv::point(beam.half_extents[k] - m);
        let d = l1[k].sub(&l0[k]);
        if d.lo > 0.0 || d.hi < 0.0 {
            // t where the segment crosses the shrunk slab's faces.
            let a = h.neg().sub(&l0[k]).div(&d);
            let b = h.sub(&l0[k]).div(&d);
            let (first, last) = if d.lo > 0.0 { (a, b) } else { (b, a) };
            enter = enter.max(first.hi);
            exit = exit.min(last.lo);
        } else if l0[k].abs().hi > h.lo || l1[k].abs().hi > h.lo {
            // Nearly parallel to the slab: only inside it as a whole.
            return false;
        }
        if enter >= exit {
            return false;
        }
    }
    true
}

/// Whether a box penetrates a beam by more than the tolerance τ for every
/// configuration of the family.
pub(crate) fn certainly_penetrate(a: &IvBox, beam: &IvBox) -> bool {
    certainly_share(a, beam, CERTAIN_MARGIN.max(PENETRATION_DEPTH))
}
