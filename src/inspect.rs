//! Collision inspection near internal barriers: at a barrier node, the
//! feasible posture that comes closest to leg interference.

use nalgebra::Vector3;
use rand::Rng;

use crate::collision::{InterferenceReport, RobotBoxes};
use crate::kinematics::{Decision, Posture};
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::workspace::Workspace;
use crate::workspace::kernel::BranchSetup;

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
    let setup = BranchSetup::new(robot, ws.slice.rotation.matrix(), branch);
    nodes
        .par_iter()
        .filter_map(|&i| {
            let witness = ws.branches[b].witness(i)?;
            let pose = ws.pose(i);
            let problem = setup.node(&pose.translation.vector);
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
