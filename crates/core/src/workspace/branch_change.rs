//! Where IK branches meet (`docs/model.md`, "Stacks and branch changes").
//!
//! Two branches with the same σ1 and opposite σ2 give the same posture where
//! cos θA = 0: there the IK's two solutions coincide. A *branch change* at
//! a node is a decision feasible on both branches whose two postures are
//! within the continuity bound of each other in every joint
//! ([`ContinuityBound::posture_distance`] ≤ 1): the robot can switch branch
//! there without a jump.
//!
//! Along the search, sin θA = −(p_z + ψB·w_z)/t with w = R·d(φ1B); a
//! posture pair within the bound needs |cos θA| ≤ c_max = min(sin(angle/2),
//! psi/(2t)) (θA differs by 2·acos|sin θA| between the branches and hip
//! pivot A moves by 2t|cos θA|). The search draws (φ1B, αB), then |cos θA|
//! uniform in [0, c_max], solves ψB from it, and keeps the first decision
//! feasible on both branches with the postures within the bound. Nodes
//! where no ψB in the leg's range can reach that band are skipped at once:
//! for R = I in the plane p_z = 0, sin θA = 0 at every decision and no
//! branch change exists (the answer to the paper's Fig. 5(b)).

use std::f64::consts::PI;

use nalgebra::Vector3;
use rand::Rng;
use rand::rngs::SmallRng;
use rayon::prelude::*;

use crate::feasibility::BranchSetup;
use crate::feasibility::kernel::NodeProblem;
use crate::kinematics::{Decision, chain, planes_sine};
use crate::mechanism::leg_length_range;
use crate::motion::ContinuityBound;
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::workspace::Workspace;
use crate::workspace::result::BranchChange;

/// How branch changes are searched.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct BranchChangeOptions {
    /// Candidate decisions per (node, pair of branches) after the two
    /// witnesses (0: no search).
    pub samples: usize,
    /// The continuity bound the two postures must keep.
    pub bound: ContinuityBound,
    /// Seed of the draws.
    pub seed: u64,
}

/// The pairs of branches that can meet: same σ1, σ2 = +1 then −1.
pub(crate) fn meeting_pairs(ws: &Workspace) -> Vec<[usize; 2]> {
    let mut out = Vec::new();
    for (a, ba) in ws.branches.iter().enumerate() {
        for (b, bb) in ws.branches.iter().enumerate() {
            if ba.branch.sigma1() == bb.branch.sigma1()
                && ba.branch.sigma2() > 0
                && bb.branch.sigma2() < 0
            {
                out.push([a, b]);
            }
        }
    }
    out
}

/// |cos θA| that a branch change can have at most (see the module docs).
pub(crate) fn cos_theta_a_max(bound: &ContinuityBound, t: f64) -> f64 {
    (0.5 * bound.angle).sin().min(bound.psi / (2.0 * t))
}

/// Every branch change of `ws`: per pair of [`meeting_pairs`] and per node
/// reachable on both, the first decision found. In grid order, pair by pair.
pub(crate) fn find(
    robot: &Robot,
    ws: &Workspace,
    options: &BranchChangeOptions,
) -> Vec<BranchChange> {
    let grid = &ws.slice.grid;
    let psi_range = leg_length_range(robot);
    let t = robot.geometry.t;
    let c_max = cos_theta_a_max(&options.bound, t);
    let rotations = ws.slice.rotations();
    let mut out = Vec::new();
    for pair in meeting_pairs(ws) {
        let setups: Vec<[BranchSetup; 2]> = rotations
            .iter()
            .map(|r| {
                pair.map(|b| {
                    BranchSetup::with_psi_range(
                        robot,
                        r.matrix(),
                        ws.branches[b].branch,
                        &ws.structure,
                        psi_range,
                    )
                })
            })
            .collect();
        let sines: Vec<f64> = rotations.iter().map(|r| planes_sine(r.matrix())).collect();
        let [ra, rb] = pair.map(|b| &ws.branches[b].reachable);
        let nodes: Vec<usize> = ra.iter().filter(|&i| rb.contains(i)).collect();
        let found: Vec<BranchChange> = nodes
            .par_iter()
            .filter_map(|&i| {
                let k = grid.layer(i);
                let p = grid.position(i);
                if !band_reachable(p.z, sines[k], psi_range.hi, t, c_max) {
                    return None;
                }
                let problems = [setups[k][0].node(&p), setups[k][1].node(&p)];
                let witnesses = pair.map(|b| ws.branches[b].witness(i));
                let mut rng = rng(options.seed, i, Stream::BranchChange { pair: pair[1] });
                let candidates = witnesses.into_iter().flatten().chain(
                    (0..options.samples)
                        .filter_map(|_| draw_in_band(&problems[0], &p, t, c_max, &mut rng)),
                );
                for dv in candidates {
                    if let Some(jump) = meet(&problems, &dv, &options.bound) {
                        return Some(BranchChange {
                            node: i,
                            branches: pair,
                            decision: problems[0].normalise(dv),
                            jump,
                        });
                    }
                }
                None
            })
            .collect();
        out.extend(found);
    }
    out
}

/// Whether some ψB ≤ `psi_max` and some φ1B can put |sin θA| in
/// [√(1 − c_max²), 1] at height `p_z`, where |w_z| ≤ S = `sine`.
fn band_reachable(p_z: f64, sine: f64, psi_max: f64, t: f64, c_max: f64) -> bool {
    let s0 = (1.0 - c_max * c_max).sqrt() * t;
    let reach = psi_max * sine;
    p_z.abs() + reach >= s0 && p_z.abs() - reach <= t
}

/// The scaled distance between the two branches' postures at `dv` when it
/// is feasible on both and within the bound, else `None`.
pub(crate) fn meet(
    problems: &[NodeProblem; 2],
    dv: &Decision,
    bound: &ContinuityBound,
) -> Option<f64> {
    let qa = problems[0].evaluate(dv)?;
    let qb = problems[1].evaluate(dv)?;
    let d = bound.posture_distance(&qa, &qb);
    (d <= 1.0).then_some(d)
}

/// A decision near the meeting set: (φ1B, αB) uniform, |cos θA| uniform in
/// [0, c_max] with either sign of sin θA, and ψB solved from it; `None`
/// when that ψB is outside leg B's interval.
fn draw_in_band(
    problem: &NodeProblem,
    p: &Vector3<f64>,
    t: f64,
    c_max: f64,
    rng: &mut SmallRng,
) -> Option<Decision> {
    let phi1_b = rng.random_range(-PI..PI);
    let alpha_b = problem
        .fixed_alpha_b()
        .unwrap_or_else(|| rng.random_range(-PI..PI));
    let interval = problem.psi_b_interval(phi1_b, alpha_b);
    if interval.is_empty() {
        return None;
    }
    let w_z = problem.leg_b_axis_z(phi1_b);
    let psi_b = if w_z.abs() < 1e-12 {
        // sin θA = −p_z/t whatever ψB: the band is met or not.
        let c = (1.0 - (p.z / t).powi(2)).max(0.0).sqrt();
        if c > c_max {
            return None;
        }
        interval.draw(rng)
    } else {
        let c: f64 = rng.random_range(0.0..=c_max);
        let s = if rng.random_bool(0.5) { 1.0 } else { -1.0 } * (1.0 - c * c).sqrt();
        chain::psi_b_for_sin_theta_a(p.z, s, w_z, t)
    };
    interval.contains(psi_b).then_some(Decision {
        phi1_b,
        psi_b,
        alpha_b,
    })
}
