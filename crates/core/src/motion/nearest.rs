//! The feasible posture nearest a previous one at a pose: the follower's
//! local search (shells of growing radius around the previous decision,
//! then bisection towards it).

use rand::Rng;
use rand::rngs::SmallRng;

use super::scaled_distance;
use crate::feasibility::kernel::NodeProblem;
use crate::interval::Interval;
use crate::kinematics::{Decision, Posture};

/// The feasible decision nearest to `prev` within the bounds (angle rad, psi
/// cm) at the problem's pose: `prev` itself when feasible, else shells of
/// growing radius (1/64 … 1 of the bounds), then bisection towards `prev`.
pub(crate) fn nearest_feasible(
    problem: &NodeProblem,
    prev: &Decision,
    angle: f64,
    psi: f64,
    samples_per_shell: usize,
    rng: &mut SmallRng,
) -> Option<(Decision, Posture)> {
    nearest_accepted(problem, prev, angle, psi, samples_per_shell, rng, &|dv| {
        problem.evaluate(dv)
    })
}

/// [`nearest_feasible`] with another acceptance test (e.g. limits only).
pub(crate) fn nearest_accepted(
    problem: &NodeProblem,
    prev: &Decision,
    angle: f64,
    psi: f64,
    samples_per_shell: usize,
    rng: &mut SmallRng,
    accept: &dyn Fn(&Decision) -> Option<Posture>,
) -> Option<(Decision, Posture)> {
    let prev = problem.normalise(*prev);
    if let Some(q) = accept(&prev) {
        return Some((prev, q));
    }
    let mut best: Option<(f64, Decision, Posture)> = None;
    for shell in (0..=6).rev() {
        let r = 0.5f64.powi(shell);
        for _ in 0..samples_per_shell {
            let phi1_b = prev.phi1_b + rng.random_range(-r..=r) * angle;
            let alpha_b = problem
                .fixed_alpha_b()
                .unwrap_or_else(|| prev.alpha_b + rng.random_range(-r..=r) * angle);
            let window = Interval::new(prev.psi_b - r * psi, prev.psi_b + r * psi)
                .intersect(&problem.psi_b_interval(phi1_b, alpha_b));
            if window.is_empty() {
                continue;
            }
            let psi_b = window.draw(rng);
            let dv = Decision {
                phi1_b,
                psi_b,
                alpha_b,
            };
            if let Some(q) = accept(&dv) {
                let dist = scaled_distance(&dv, &prev, angle, psi);
                if best.as_ref().is_none_or(|b| dist < b.0) {
                    best = Some((dist, dv, q));
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    let (_, mut dv, mut q) = best?;
    // Bisection along the segment from the best sample (feasible, λ = 0)
    // towards `prev` (infeasible, λ = 1): the feasible set ends in between.
    let start = dv;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        let cand = Decision {
            phi1_b: start.phi1_b + mid * (prev.phi1_b - start.phi1_b),
            psi_b: start.psi_b + mid * (prev.psi_b - start.psi_b),
            alpha_b: start.alpha_b + mid * (prev.alpha_b - start.alpha_b),
        };
        match accept(&cand) {
            Some(cq) => {
                lo = mid;
                dv = cand;
                q = cq;
            }
            None => hi = mid,
        }
    }
    Some((dv, q))
}
