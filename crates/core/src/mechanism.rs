//! One planar parallel mechanism of a leg (2RPR-PR, paper Fig. 2c).
//!
//! The mechanism joins two platforms by a passive revolute φ and a passive
//! prismatic ψ, and by two linear actuators u (joining the −x anchors) and v
//! (joining the +x anchors). Anchors sit at ±p/2 on the foot or hip-end
//! platform and at ±b/2 on the central body. Lengths in cm, angles in radians.

use nalgebra::Point3;

use crate::interval::Interval;
use crate::robot::Robot;

/// One of the two actuators of a mechanism: u joins the −x anchors, v the
/// +x anchors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Actuator {
    /// The actuator joining the anchors at x = −p/2 (platform) and −b/2 (body).
    U,
    /// The actuator joining the anchors at x = +p/2 (platform) and +b/2 (body).
    V,
}

impl Actuator {
    /// Both actuators, u first.
    pub const BOTH: [Actuator; 2] = [Actuator::U, Actuator::V];

    /// −1 for u, +1 for v: the side of the anchors along x.
    pub(crate) fn side(self) -> f64 {
        match self {
            Actuator::U => -1.0,
            Actuator::V => 1.0,
        }
    }
}

/// The anchor of `actuator` on a platform (foot or hip-end), in the
/// platform's frame: (∓p/2, 0, 0) (cm).
pub(crate) fn platform_anchor(robot: &Robot, actuator: Actuator) -> Point3<f64> {
    Point3::new(actuator.side() * 0.5 * robot.geometry.p, 0.0, 0.0)
}

/// The anchor of `actuator` on the central body at height `y` along the
/// body axis, in the body frame: (∓b/2, y, 0) (cm). The foot-side
/// mechanism's anchors sit at y = ψ1j, the hip-side one's at ψ1j + h.
pub(crate) fn body_anchor(robot: &Robot, actuator: Actuator, y: f64) -> Point3<f64> {
    Point3::new(actuator.side() * 0.5 * robot.geometry.b, y, 0.0)
}

/// Actuator lengths (u, v) in cm of a mechanism at revolute angle `phi` (rad)
/// and prismatic length `psi` (cm), for the robot's anchor widths b and p:
///
/// u² = (ψ − (p/2) sin φ)² + (b/2 − (p/2) cos φ)²,
/// v² = (ψ + (p/2) sin φ)² + (b/2 − (p/2) cos φ)².
pub(crate) fn actuator_lengths(robot: &Robot, phi: f64, psi: f64) -> (f64, f64) {
    let half_p = 0.5 * robot.geometry.p;
    let (s, c) = phi.sin_cos();
    let lateral = 0.5 * robot.geometry.b - half_p * c;
    let u = (psi - half_p * s).hypot(lateral);
    let v = (psi + half_p * s).hypot(lateral);
    (u, v)
}

/// Steps of the scan for the direct kinematics' roots over cos φ.
const ASSEMBLY_SCAN: usize = 128;

/// Bisection steps refining a root or an extremum of the direct kinematics.
const ASSEMBLY_BISECTIONS: usize = 60;

/// The direct kinematics of one mechanism: every (φ, ψ) (rad, cm) with
/// |φ| ≤ φ_max and ψ > 0 whose actuator lengths ([`actuator_lengths`]) are
/// (u, v) — the mechanism's assembly modes (zero, one, two or more).
///
/// From the two formulas, ψ sin φ = (v² − u²)/(2p) =: k, so sign φ = sign k
/// and ψ = |k| / |sin φ|; with c = cos φ, w = 1 − c² = sin²φ and
/// q = b/2 − (p/2) c, multiplying the sum of the squares by w leaves the
/// quartic P(c) = k² + w·((p/2)² w + q² − (u² + v²)/2) = 0. Its roots in
/// [cos φ_max, 1) are bracketed on a scan of 128 steps — a
/// step where P keeps its sign but P′ changes sign is split at the
/// extremum, so a pair of close roots is not missed — and refined by
/// bisection. When u = v, φ = 0 (and φ = π if φ_max allows it).
pub(crate) fn assemblies(robot: &Robot, u: f64, v: f64) -> Vec<(f64, f64)> {
    let (a, c0) = (0.5 * robot.geometry.p, 0.5 * robot.geometry.b);
    let k = (v * v - u * u) / (2.0 * robot.geometry.p);
    let m = 0.5 * (u * u + v * v);
    let phi_max = robot.phi_max();
    let mut out = Vec::new();
    if k == 0.0 {
        for (phi, lateral) in [(0.0, c0 - a), (std::f64::consts::PI, c0 + a)] {
            let psi2 = m - lateral * lateral;
            if phi <= phi_max && psi2 > 0.0 {
                out.push((phi, psi2.sqrt()));
            }
        }
        return out;
    }
    let p = |c: f64| {
        let (w, q) = (1.0 - c * c, c0 - a * c);
        k * k + w * (a * a * w + q * q - m)
    };
    let dp = |c: f64| {
        let (w, q) = (1.0 - c * c, c0 - a * c);
        -2.0 * c * (a * a * w + q * q - m) - 2.0 * w * (a * a * c + a * q)
    };
    let bisect = |f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64| {
        let sign_lo = f(lo).signum();
        for _ in 0..ASSEMBLY_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if f(mid).signum() == sign_lo {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let c_min = phi_max.min(std::f64::consts::PI).cos();
    let step = (1.0 - c_min) / ASSEMBLY_SCAN as f64;
    let mut roots = Vec::new();
    for i in 0..ASSEMBLY_SCAN {
        let (lo, hi) = (c_min + i as f64 * step, c_min + (i + 1) as f64 * step);
        let (p_lo, p_hi) = (p(lo), p(hi));
        if p_lo.signum() != p_hi.signum() {
            roots.push(bisect(&p, lo, hi));
        } else if dp(lo).signum() != dp(hi).signum() {
            let turn = bisect(&dp, lo, hi);
            if p(turn).signum() != p_lo.signum() {
                roots.push(bisect(&p, lo, turn));
                roots.push(bisect(&p, turn, hi));
            }
        }
    }
    // Near φ = 0 the cosine pins φ down poorly: polish each root with
    // Newton's method on the equation in φ itself.
    let g = |phi: f64| {
        let (s, c) = phi.sin_cos();
        let lateral = c0 - a * c;
        (k * k / (s * s) + a * a * s * s + lateral * lateral - m, {
            -2.0 * k * k * c / (s * s * s) + 2.0 * a * a * s * c + 2.0 * lateral * a * s
        })
    };
    for c in roots {
        let mut phi = c.clamp(-1.0, 1.0).acos();
        for _ in 0..4 {
            let (value, slope) = g(phi);
            let next = phi - value / slope;
            if !(next.is_finite() && next > 0.0 && g(next).0.abs() < value.abs()) {
                break;
            }
            phi = next;
        }
        let sin = phi.sin();
        if sin > 0.0 && phi <= phi_max {
            out.push((k.signum() * phi, k.abs() / sin));
        }
    }
    out
}

/// The exact interval I(φ) of prismatic lengths ψ (cm) for which both
/// actuators of a mechanism at angle `phi` (rad) lie in [p0, p0 + Δp] and
/// |φ| ≤ φ_max:
///
/// I(φ) = [(p/2)|sin φ| + √(L0² − K), −(p/2)|sin φ| + √(L1² − K)],
/// K = (b/2 − (p/2) cos φ)².
///
/// Returns an empty interval when the bounds cross or |φ| > φ_max. Exact
/// because the robot guarantees p0 ≥ (b + p)/2 (so L0² ≥ K + (p/2)² sin² φ).
pub(crate) fn psi_interval(robot: &Robot, phi: f64) -> Interval {
    if phi.abs() > robot.phi_max() {
        return Interval::EMPTY;
    }
    let (s, c) = phi.sin_cos();
    psi_interval_sc(robot, s, c)
}

/// [`psi_interval`] from a precomputed (sin φ, cos φ), without the φ_max test.
#[inline]
pub(crate) fn psi_interval_sc(robot: &Robot, sin_phi: f64, cos_phi: f64) -> Interval {
    Interval::new(
        psi_lower_sc(robot, sin_phi, cos_phi),
        psi_upper_sc(robot, sin_phi, cos_phi),
    )
}

/// The lower end of [`psi_interval_sc`]: (p/2)|sin φ| + √(L0² − K) (cm).
#[inline]
pub(crate) fn psi_lower_sc(robot: &Robot, sin_phi: f64, cos_phi: f64) -> f64 {
    let l0 = robot.l_min();
    0.5 * robot.geometry.p * sin_phi.abs() + (l0 * l0 - lateral_squared(robot, cos_phi)).sqrt()
}

/// The upper end of [`psi_interval_sc`]: −(p/2)|sin φ| + √(L1² − K) (cm).
#[inline]
pub(crate) fn psi_upper_sc(robot: &Robot, sin_phi: f64, cos_phi: f64) -> f64 {
    let l1 = robot.l_max();
    -(0.5 * robot.geometry.p * sin_phi.abs()) + (l1 * l1 - lateral_squared(robot, cos_phi)).sqrt()
}

/// K = (b/2 − (p/2) cos φ)², the squared lateral offset of the anchors (cm²).
#[inline]
fn lateral_squared(robot: &Robot, cos_phi: f64) -> f64 {
    let lateral = 0.5 * robot.geometry.b - 0.5 * robot.geometry.p * cos_phi;
    lateral * lateral
}

#[cfg(test)]
/// Whether both actuators at (φ, ψ) are within [p0, p0 + Δp] and |φ| ≤ φ_max,
/// by evaluating the actuator lengths directly (the definition I(φ) encodes).
pub(crate) fn within_limits(robot: &Robot, phi: f64, psi: f64) -> bool {
    if phi.abs() > robot.phi_max() {
        return false;
    }
    let (u, v) = actuator_lengths(robot, phi, psi);
    let ok = |l: f64| robot.l_min() <= l && l <= robot.l_max();
    ok(u) && ok(v)
}

/// Range of the leg length ψj (cm) over all feasible legs:
/// [h + 2 min I_lo, h + 2 max I_hi] over |φ| ≤ φ_max ([54, 69] cm for the
/// paper's robot). I(φ) is even in φ, so φ ∈ [0, φ_max] is scanned
/// densely (10 001 samples) and refined by golden-section search around the
/// best sample. The scan costs some 20 000 sines: the last robot's range
/// is kept per thread (the searches ask for it at every pose).
pub(crate) fn leg_length_range(robot: &Robot) -> Interval {
    thread_local! {
        static LAST: std::cell::Cell<Option<([u64; 6], Interval)>> = const { std::cell::Cell::new(None) };
    }
    let g = &robot.geometry;
    let key = [
        g.b,
        g.h,
        g.p,
        robot.actuators.p0,
        robot.actuators.stroke,
        robot.limits.phi_max_deg,
    ]
    .map(f64::to_bits);
    if let Some((k, range)) = LAST.get()
        && k == key
    {
        return range;
    }
    let range = scan_leg_length_range(robot);
    LAST.set(Some((key, range)));
    range
}

/// [`leg_length_range`] computed.
fn scan_leg_length_range(robot: &Robot) -> Interval {
    let phi_max = robot.phi_max();
    let lo = extreme_over_phi(phi_max, |phi| psi_interval(robot, phi).lo, false);
    let hi = extreme_over_phi(phi_max, |phi| psi_interval(robot, phi).hi, true);
    let h = robot.geometry.h;
    Interval::new(h + 2.0 * lo, h + 2.0 * hi)
}

fn extreme_over_phi(phi_max: f64, f: impl Fn(f64) -> f64, maximise: bool) -> f64 {
    const SAMPLES: usize = 10_001;
    let sign = if maximise { 1.0 } else { -1.0 };
    let g = |phi: f64| sign * f(phi);
    let step = phi_max / (SAMPLES - 1) as f64;
    let (mut best_phi, mut best) = (0.0, f64::NEG_INFINITY);
    for i in 0..SAMPLES {
        let phi = step * i as f64;
        let value = g(phi);
        if value > best {
            best = value;
            best_phi = phi;
        }
    }
    let (mut a, mut b) = ((best_phi - step).max(0.0), (best_phi + step).min(phi_max));
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let x1 = b - ratio * (b - a);
        let x2 = a + ratio * (b - a);
        if g(x1) >= g(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    sign * best.max(g(0.5 * (a + b)))
}
