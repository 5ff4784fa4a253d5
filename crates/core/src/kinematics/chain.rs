//! The closed-form inverse kinematics (`docs/model.md`, "Inverse
//! kinematics"; paper Eqs. 2–15, our signs), each formula once, generic
//! over the number type [`Real`]: [`BranchIk::solve`] evaluates it in
//! floats at one decision point, the certified method's
//! `IntervalNode::posture` (`certify/node.rs`) in intervals over a box of
//! decision variables. The workspace kernel (`feasibility/kernel.rs`) keeps
//! its own trig-free form for speed, tested against this one
//! (`feasibility/kernel_tests.rs`).
//!
//! Given foot B's pose (R, p) in frame {A} (R = ᴬR_B; p, foot B's pivot,
//! in cm), the branch (σ1, σ2) and the decision variables (φ1B, ψB, and αB
//! in case 2), in this order:
//!
//! - αB = atan2(−σ1 r32, −σ1 r31) in case 1 (`case1_alpha_b`);
//! - u = R d(αB), hip axis B, and w = R d(φ1B), leg B's body axis
//!   (`rotated_d`);
//! - αA = atan2(−u_x, u_y), hip axis A's direction (`hip_angle`;
//!   `hip_direction` for its cosine and sine);
//! - sin θA = −(p_z + ψB w_z)/t (`sin_theta_a`), then
//!   cos θA = σ2 √(1 − sin² θA) (`cos_theta_a`);
//! - Q = (p_x, p_y) + ψB (w_x, w_y) − t cos θA (cos αA, sin αA), hip pivot
//!   A (`hip_pivot_a`);
//! - ψA = |Q|, φ1A = atan2(−Q_x, Q_y) (`leg_a_polar`);
//! - φ2A = αA − φ1A, φ2B = αB − φ1B (`second_revolute`).
//!
//! d(φ) = (−sin φ, cos φ, 0) is the body axis of a leg at angle φ in its
//! foot's frame ([`super::d`]). Angles are in radians and not wrapped here
//! (the float IK wraps its outputs into (−π, π]; the interval tests work
//! modulo 2π).
//!
//! [`BranchIk::solve`]: super::BranchIk::solve

use nalgebra::Matrix3;

use super::Real;

/// R·d(φ), in {A}, from (sin φ, cos φ): the unit vector of foot B's frame
/// at angle φ from its y axis, seen in {A} (unitless). At φ = φ1B it is w,
/// leg B's body axis (hip pivot B is at p + ψB w); at φ = αB it is u, hip
/// axis B (u_z = 0 in exact arithmetic).
///
/// The full product Σ_j r_ij d_j in nalgebra's order, zero term included,
/// so that a float result is `R * d(φ)` bit for bit.
#[inline]
pub(crate) fn rotated_d<T: Real>(r: &Matrix3<f64>, sin: &T, cos: &T) -> [T; 3] {
    let d = [sin.neg(), *cos, T::cst(0.0)];
    [0, 1, 2].map(|i| {
        d[0].scale(r[(i, 0)])
            .add(&d[1].scale(r[(i, 1)]))
            .add(&d[2].scale(r[(i, 2)]))
    })
}

/// αB = atan2(−σ1 r32, −σ1 r31) (rad): hip axis B's direction in foot B's
/// frame, fixed by the orientation R in case 1 (planes not parallel,
/// σ1 = ±1 the sign of sin Δ).
#[inline]
pub(crate) fn case1_alpha_b<T: Real>(r: &Matrix3<f64>, sigma1: f64) -> T {
    T::cst(-sigma1 * r[(2, 1)]).atan2(&T::cst(-sigma1 * r[(2, 0)]))
}

/// The angle a (rad) of a direction `dir` = k (cos a, sin a), k > 0, of a
/// plane: atan2(dir_y, dir_x).
#[inline]
pub(crate) fn angle_of<T: Real>(dir: &[T; 2]) -> T {
    dir[1].atan2(&dir[0])
}

/// αA = atan2(−u_x, u_y) (rad): hip axis A's direction in leg A's plane
/// (foot A's frame, from its y axis), from u = R d(αB), hip axis B in {A}
/// (the hip axes are parallel, so u = d(αA)), or from any positive multiple
/// of u. The float IK takes αA = [`angle_of`]([`hip_direction`]`(u)`)
/// instead, the same angle of the normalised u.
#[inline]
pub(crate) fn hip_angle<T: Real>(u: &[T; 3]) -> T {
    angle_of(&[u[1], u[0].neg()])
}

/// (cos αA, sin αA) = (u_y, −u_x)/√(u_x² + u_y²): the unit direction of
/// hip axis A's angle αA (see [`hip_angle`]), from u = R d(αB), in the
/// xy plane of {A}.
#[inline]
pub(crate) fn hip_direction<T: Real>(u: &[T; 3]) -> [T; 2] {
    let norm = u[0]
        .sqr()
        .add(&u[1].sqr())
        .sqrt()
        .expect("a sum of squares has a root");
    let inv = T::cst(1.0).div(&norm);
    [u[1].mul(&inv), u[0].neg().mul(&inv)]
}

/// sin θA = −(p_z + ψB w_z)/t: hip joint A's sine, from the height (cm,
/// z of {A}) of hip pivot B, p_z + ψB w_z, which the hip link of length t
/// (cm) spans from leg A's plane z = 0 (w from [`rotated_d`] at φ1B). There
/// is no posture when |sin θA| > 1 ([`Real::unit_part`]).
#[inline]
pub(crate) fn sin_theta_a<T: Real>(p_z: &T, psi_b: &T, w: &[T; 3], t: f64) -> T {
    p_z.add(&psi_b.mul(&w[2])).neg().div(&T::cst(t))
}

/// ψB = −(t sin θA + p_z)/w_z (cm): the leg length at which hip joint A
/// has sine `sin_ta`, the inverse of [`sin_theta_a`] in ψB (w_z ≠ 0, the
/// z component of w at φ1B; `p_z` and `t` in cm).
#[inline]
pub(crate) fn psi_b_for_sin_theta_a(p_z: f64, sin_ta: f64, w_z: f64, t: f64) -> f64 {
    -(t * sin_ta + p_z) / w_z
}

/// cos θA = σ2 √(1 − sin² θA), hip joint A's cosine on branch σ2 = ±1 (the
/// sign of `sigma2`), from a sine within [−1, 1].
#[inline]
pub(crate) fn cos_theta_a<T: Real>(sin_ta: &T, sigma2: f64) -> T {
    let abs = T::cst(1.0).sub(&sin_ta.sqr()).sqrt().unwrap_or(T::cst(0.0));
    if sigma2 < 0.0 { abs.neg() } else { abs }
}

/// Q = (p_x, p_y) + ψB (w_x, w_y) − t cos θA (cos αA, sin αA): hip pivot
/// A in the xy plane of {A} (cm), where leg A's body ends. Hip pivot B is
/// p + ψB w; the hip link (t, cm) runs from A to B along
/// (cos θA cos αA, cos θA sin αA, −sin θA). `p` is (p_x, p_y) (cm), `hip`
/// is (cos αA, sin αA) ([`hip_direction`]), `w` from [`rotated_d`].
#[inline]
pub(crate) fn hip_pivot_a<T: Real>(
    p: [&T; 2],
    psi_b: &T,
    w: &[T; 3],
    cos_ta: &T,
    t: f64,
    hip: &[T; 2],
) -> [T; 2] {
    let offset = cos_ta.scale(t);
    [0, 1].map(|i| p[i].add(&psi_b.mul(&w[i])).sub(&offset.mul(&hip[i])))
}

/// (ψA, φ1A) of hip pivot A at Q (cm, xy of {A}; [`hip_pivot_a`]): leg
/// A's length ψA = |Q| (cm) and foot A's revolute φ1A = atan2(−Q_x, Q_y)
/// (rad), so that Q = ψA d(φ1A).
#[inline]
pub(crate) fn leg_a_polar<T: Real>(q: &[T; 2]) -> (T, T) {
    (q[0].hypot(&q[1]), angle_of(&[q[1], q[0].neg()]))
}

/// φ2j = αj − φ1j (rad, not wrapped): leg j's hip-side revolute, from its
/// hip axis direction αj and its foot revolute φ1j (both in foot j's
/// frame). φ2A from αA and φ1A; φ2B from αB and φ1B.
#[inline]
pub(crate) fn second_revolute<T: Real>(alpha: &T, phi1: &T) -> T {
    alpha.sub(phi1)
}
