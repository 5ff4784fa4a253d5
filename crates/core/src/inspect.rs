//! Collision inspection: at a barrier node, the feasible posture that comes
//! closest to leg interference; at a node the structure closes, the posture
//! of the robot alone that the structure forbids.

use nalgebra::Vector3;
use rand::Rng;

use crate::collision::{InterferenceReport, Part, RobotBoxes};
use crate::feasibility::BranchSetup;
use crate::kinematics::{Decision, InverseKinematics, Posture};
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::structure::BeamHit;
use crate::workspace::Workspace;

/// Candidates searched per inspected node by default (half around the
/// current best, half over the reduced decision space).
pub const DEFAULT_SAMPLES: usize = 4000;

/// The closest-to-collision feasible posture found at a barrier node.
#[derive(Debug, Clone, PartialEq)]
pub struct BarrierInspection {
    /// Grid node index.
    pub node: usize,
    /// Position of foot B at the node, in {A} (cm).
    pub position: Vector3<f64>,
    /// Decision variables of the posture.
    pub decision: Decision,
    /// The feasible posture with the smallest leg separation found.
    pub posture: Posture,
    /// Its interference report (nearest pair, separations).
    pub report: InterferenceReport,
}

/// `n` barrier nodes of branch number `b`, spread evenly through the barrier
/// list in node order (all of them when there are fewer).
pub fn pick_barrier_nodes(ws: &Workspace, b: usize, n: usize) -> Vec<usize> {
    let all: Vec<usize> = ws.branches[b].barrier.iter().collect();
    if n == 0 || all.is_empty() {
        return Vec::new();
    }
    if all.len() <= n {
        return all;
    }
    (0..n).map(|k| all[k * all.len() / n]).collect()
}

/// For each node of `nodes` reachable on branch `b`, searches `samples`
/// candidates (half around the best posture so far, which starts as the
/// node's witness, half over the reduced decision space) for the feasible
/// posture with the smallest leg separation.
pub fn inspect_nodes(
    robot: &Robot,
    ws: &Workspace,
    b: usize,
    nodes: &[usize],
    samples: usize,
    seed: u64,
) -> Vec<BarrierInspection> {
    use rayon::prelude::*;
    let branch = ws.branches[b].branch;
    let psi_range = crate::mechanism::leg_length_range(robot);
    let setups: Vec<BranchSetup> = ws
        .slice
        .rotations()
        .iter()
        .map(|r| BranchSetup::with_psi_range(robot, r.matrix(), branch, &ws.structure, psi_range))
        .collect();
    nodes
        .par_iter()
        .filter_map(|&i| {
            let witness = ws.branches[b].witness(i)?;
            let pose = ws.pose(i);
            let problem = setups[ws.slice.grid.layer(i)].node(&pose.translation.vector);
            let mut rng = rng(seed, i, Stream::Inspection { branch: b });
            let separation = |q: &Posture| {
                RobotBoxes::with_foot_b(robot, &pose, q)
                    .report()
                    .min_separation
            };
            let mut best_q = problem.evaluate(&witness)?;
            let mut best = (separation(&best_q), witness);
            for k in 0..samples {
                let cand = if k % 2 == 0 {
                    let r = 0.5f64.powi((k / 2 % 6) as i32) * 0.5;
                    let phi1_b = best.1.phi1_b + rng.random_range(-r..=r);
                    let alpha_b = best.1.alpha_b + rng.random_range(-r..=r);
                    problem.draw_psi(phi1_b, alpha_b, Some((best.1.psi_b, 10.0 * r)), &mut rng)
                } else {
                    problem.draw_reduced(&mut rng)
                };
                let Some(dv) = cand else { continue };
                if let Some(q) = problem.evaluate(&dv) {
                    let s = separation(&q);
                    if s < best.0 {
                        best = (s, problem.normalise(dv));
                        best_q = q;
                    }
                }
            }
            Some(BarrierInspection {
                node: i,
                position: ws.slice.grid.position(i),
                decision: best.1,
                posture: best_q,
                report: RobotBoxes::with_foot_b(robot, &pose, &best_q).report(),
            })
        })
        .collect()
}

/// A posture of the robot alone that the structure forbids: the witness,
/// without the structure, of a node that the structure closes (paper Fig. 7).
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedPosture {
    /// Index of the branch in [`Workspace::branches`].
    pub branch: usize,
    /// Grid node index.
    pub node: usize,
    /// Position of foot B at the node, in {A} (cm).
    pub position: Vector3<f64>,
    /// The posture.
    pub posture: Posture,
    /// Its boxes in the structure's beams.
    pub hits: Vec<BeamHit>,
}

/// Up to `n` postures per branch that the structure forbids, spread evenly
/// through the closed nodes (node order), preferring those where only the
/// hip is in a beam (the paper's Fig. 7), then the hip among others, then
/// another box than foot B (foot B inside a beam is the plain case).
pub fn closed_postures(robot: &Robot, ws: &Workspace, n: usize) -> Vec<ClosedPosture> {
    let mut out = Vec::new();
    for (b, bw) in ws.branches.iter().enumerate() {
        let all: Vec<ClosedPosture> = bw
            .closed_by_structure
            .iter()
            .filter_map(|i| {
                let dv = bw.closed_witness(i)?;
                let pose = ws.pose(i);
                let q = InverseKinematics::new(robot, &pose)
                    .branch(bw.branch)
                    .solve(&dv)
                    .ok()?;
                let hits = ws
                    .structure
                    .hits(&RobotBoxes::with_foot_b(robot, &pose, &q));
                Some(ClosedPosture {
                    branch: b,
                    node: i,
                    position: ws.slice.grid.position(i),
                    posture: q,
                    hits,
                })
            })
            .collect();
        let rank = |c: &ClosedPosture| {
            let hip = c.hits.iter().any(|h| h.part == Part::Hip);
            if hip && c.hits.iter().all(|h| h.part == Part::Hip) {
                0
            } else if hip {
                1
            } else if c.hits.iter().any(|h| h.part != Part::FootB) {
                2
            } else {
                3
            }
        };
        let best = all.iter().map(rank).min().unwrap_or(3);
        let pool: Vec<ClosedPosture> = all.into_iter().filter(|c| rank(c) == best).collect();
        out.extend(spread(pool, n).into_iter().map(|c| (best, c)));
    }
    // The most telling first, whatever their branch.
    out.sort_by_key(|(rank, _)| *rank);
    out.into_iter().map(|(_, c)| c).collect()
}

/// `n` items spread evenly through `items` (all when there are fewer).
fn spread<T>(items: Vec<T>, n: usize) -> Vec<T> {
    let len = items.len();
    if len <= n {
        return items;
    }
    let picks: Vec<usize> = (0..n).map(|k| k * len / n).collect();
    items
        .into_iter()
        .enumerate()
        .filter(|(i, _)| picks.contains(i))
        .map(|(_, x)| x)
        .collect()
}
