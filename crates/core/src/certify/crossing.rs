//! Certain crossing of the two legs' bodies when the legs move in parallel
//! planes (`docs/certified.md`, "Interference: crossing bodies").
//!
//! When R's third row and column are exactly (0, 0, ±1) in its float
//! entries (case 2: R maps z_A to ±z_A), both body boxes are prisms along
//! z_A: body A over z ∈ [−d/2, d/2], body B
//! over p_z ± d/2 (d = `body_depth`). When those z ranges meet, the boxes
//! meet iff their rectangles in the (x, y) plane do. A segment inside
//! each rectangle — its axis from the foot pivot to the hip pivot, shifted
//! sideways by a fixed offset s (|s| < w/2) — and a proper crossing of the
//! two segments give a common point. The segments cross iff each one's
//! ends lie strictly on opposite sides of the other's line: four signs of
//! 2D cross products, and by the loop closure (hip pivot B = Q + k·e, with
//! Q = ψA·d(φ1A) hip pivot A, k = t cos θA, e = (cos αA, sin αA)) the leg
//! lengths ψA, ψB only scale them (both > 0): each sign is a function of
//! the angles alone,
//!
//! ```text
//! side of foot B   to A's line: (d_A × p) + s_B (d_A × n_B) + s_A
//! side of hip B    to A's line: k (d_A × e) + s_B (d_A × n_B) + s_A,  d_A × e = −cos φ2A
//! side of foot A   to B's line: s_A (d_B × n_A) − (d_B × p) − s_B (d_B × n_B)
//! side of hip A    to B's line: −k (d_B × e) + s_A (d_B × n_A) − s_B (d_B × n_B)
//! ```
//!
//! with d_j the body axis and n_j its sideways axis (d_A × n_A = −1 for a
//! rotation; d_B × n_B = −det of R's in-plane block, from R's entries).
//! These stay certain over boxes tens of degrees wide when the bodies cross
//! well, where a single common point needs boxes of a degree or two.

use nalgebra::Matrix3;

use super::boxes::CERTAIN_MARGIN;
use super::interval::Iv;

/// The enclosed quantities of a posture the crossing test reads, in {A}.
pub struct PlanarLegs<'a> {
    /// Foot B's pivot p (cm).
    pub p: &'a [Iv; 3],
    /// (sin, cos) of φ1A.
    pub phi1_a: [Iv; 2],
    /// cos φ2A.
    pub cos_phi2_a: Iv,
    /// (sin, cos) of φ1B.
    pub phi1_b: [&'a Iv; 2],
    /// (sin, cos) of αA.
    pub alpha_a: [&'a Iv; 2],
    /// k = t cos θA (cm), signed by σ2: hip pivot B = hip pivot A + k·e.
    pub k: Iv,
}

/// Either side of a line, certainly, and [`CERTAIN_MARGIN`] away from it:
/// `a` and `b` (signed distances, cm) of opposite signs. Each end of a
/// segment is then that far from the other segment's line, so the crossing
/// point is at least that far inside every end of both segments.
fn opposite(a: &Iv, b: &Iv) -> bool {
    let m = CERTAIN_MARGIN;
    (a.hi < -m && b.lo > m) || (a.lo > m && b.hi < -m)
}

/// u × v = u_x v_y − u_y v_x.
fn cross(u: [&Iv; 2], v: [&Iv; 2]) -> Iv {
    u[0].mul(v[1]).sub(&u[1].mul(v[0]))
}

/// Whether the two bodies' boxes meet for every posture of the enclosure,
/// by a proper crossing of two segments inside them (module docs). `r`
/// must map z_A to ±z_A exactly (third row and column (0, 0, ±1));
/// `half_width`, `depth`: the body boxes' half-width (x) and full depth
/// (z), cm.
pub(crate) fn bodies_cross(
    r: &Matrix3<f64>,
    legs: &PlanarLegs,
    half_width: f64,
    depth: f64,
) -> bool {
    // The z ranges meet (with a margin): |p_z| < d.
    if legs.p[2].abs().hi >= depth - CERTAIN_MARGIN {
        return false;
    }
    let [sa, ca] = &legs.phi1_a;
    let d_a = [sa.neg(), *ca];
    let n_a = [*ca, *sa];
    let [sb, cb] = legs.phi1_b;
    // d_B = R d(φ1B), n_B = R (cos φ1B, sin φ1B): the in-plane block.
    let row = |i: usize, x: &Iv, y: &Iv| x.scale(r[(i, 0)]).add(&y.scale(r[(i, 1)]));
    let d_b = [row(0, &sb.neg(), cb), row(1, &sb.neg(), cb)];
    let n_b = [row(0, cb, sb), row(1, cb, sb)];
    let det = Iv::point(r[(0, 0)])
        .mul(&Iv::point(r[(1, 1)]))
        .sub(&Iv::point(r[(0, 1)]).mul(&Iv::point(r[(1, 0)])));
    let p = [&legs.p[0], &legs.p[1]];
    let e = [legs.alpha_a[1], legs.alpha_a[0]];
    let a_p = cross([&d_a[0], &d_a[1]], p);
    let a_nb = cross([&d_a[0], &d_a[1]], [&n_b[0], &n_b[1]]);
    let a_e = legs.cos_phi2_a.neg();
    let b_na = cross([&d_b[0], &d_b[1]], [&n_a[0], &n_a[1]]);
    let b_p = cross([&d_b[0], &d_b[1]], p);
    let b_nb = det.neg();
    let b_e = cross([&d_b[0], &d_b[1]], e);
    let k = &legs.k;
    let s = half_width - CERTAIN_MARGIN;
    let offsets = [0.0, s, -s];
    offsets.iter().any(|&s_a| {
        offsets.iter().any(|&s_b| {
            let (s_a, s_b) = (Iv::point(s_a), Iv::point(s_b));
            let shared_a = a_nb.mul(&s_b).add(&s_a);
            let foot_b = a_p.add(&shared_a);
            let hip_b = k.mul(&a_e).add(&shared_a);
            if !opposite(&foot_b, &hip_b) {
                return false;
            }
            let shared_b = b_na.mul(&s_a).sub(&b_nb.mul(&s_b));
            let foot_a = shared_b.sub(&b_p);
            let hip_a = shared_b.sub(&k.mul(&b_e));
            opposite(&foot_a, &hip_a)
        })
    })
}
