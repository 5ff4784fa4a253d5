//! The workspace engine (paper Section 3): for every node of a slice's grid
//! and every IK branch, decide whether R_σ is empty, keep a witness posture,
//! then derive boundaries, internal barriers and connected components.

pub mod bitset;
pub mod classify;
pub mod grid;
pub mod output;
pub mod scene;
pub mod search;

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use bitset::NodeSet;
use grid::Grid;
use scene::Slice;
use search::{
    LocalSearch, NO_WITNESS, NodeProblem, Witness, fast_node, monte_carlo_node, node_rng,
    witness_decision,
};

/// How R_σ is tested for emptiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Ours: witness continuation from neighbouring nodes over the grid,
    /// seeded by a global search on a coarse lattice (see the README).
    Fast,
    /// The paper's algorithm: up to n_t uniform samples per (node, branch).
    MonteCarlo,
}

impl Method {
    /// Name as written at the CLI and in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Fast => "fast",
            Method::MonteCarlo => "monte-carlo",
        }
    }
}

/// Options of a workspace computation.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Emptiness test.
    pub method: Method,
    /// n_t: Monte-Carlo samples per (node, branch).
    pub samples: usize,
    /// Seed of every random draw.
    pub seed: u64,
    /// Fast method: spacing of the seed nodes (global search) along each free
    /// axis (cm); on a coarser grid every node is a seed.
    pub seed_spacing: f64,
    /// Fast method: global draws (reduced decision space) at a seed node;
    /// 0 means the frontier budget, n_t/4 (case 2) or n_t/2 (case 1).
    pub seed_samples: usize,
    /// Fast method: local draws around the neighbours' witnesses at a new node.
    pub local_samples: usize,
    /// Refuse grids whose estimated memory exceeds this many bytes.
    pub max_memory: u64,
    /// Draw a progress bar on stderr.
    pub progress: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Fast,
            samples: 5000,
            seed: 1,
            seed_spacing: 8.0,
            seed_samples: 0,
            local_samples: 200,
            max_memory: 4 << 30,
            progress: false,
        }
    }
}

/// The workspace of one branch over the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchWorkspace {
    /// The IK branch (σ1, σ2); σ1 = 0 in case 2.
    pub branch: Branch,
    /// Witness decision variables per node ([`NO_WITNESS`] when unreachable).
    pub witnesses: Vec<Witness>,
    /// Nodes the branch reaches (R_σ non-empty).
    pub reachable: NodeSet,
    /// Reachable nodes with an unreachable face neighbour in this branch.
    pub boundary: NodeSet,
    /// Boundary nodes whose face neighbours are all reachable by some branch.
    pub barrier: NodeSet,
    /// Component label per node, 1 = largest, 0 = unreachable.
    pub components: Vec<u32>,
    /// Component sizes (nodes), largest first.
    pub component_sizes: Vec<usize>,
}

impl BranchWorkspace {
    /// The witness decision variables at node `i`, if reachable.
    pub fn witness(&self, i: usize) -> Option<Decision> {
        witness_decision(&self.witnesses[i])
    }
}

/// A computed workspace slice.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The slice (orientation, grid).
    pub slice: Slice,
    /// Method used.
    pub method: Method,
    /// Samples n_t.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Wall time of the emptiness tests and the classification.
    pub elapsed: Duration,
    /// True in case 2 (parallel planes: two branches).
    pub parallel: bool,
    /// One entry per branch, in the order of `MODEL.md`.
    pub branches: Vec<BranchWorkspace>,
    /// Nodes reached by at least one branch.
    pub union: NodeSet,
}

impl Workspace {
    /// The pose of foot B at node `i`.
    pub fn pose(&self, i: usize) -> Pose {
        self.slice.node_pose(i)
    }

    /// The witness posture of node `i` on branch number `b`, re-solved.
    pub fn witness_posture(&self, robot: &Robot, b: usize, i: usize) -> Option<Posture> {
        let dv = self.branches[b].witness(i)?;
        let ik = InverseKinematics::new(robot, &self.pose(i)).branch(self.branches[b].branch);
        ik.solve(&dv).ok()
    }

    /// Index of a branch in [`Workspace::branches`].
    pub fn branch_index(&self, branch: Branch) -> Option<usize> {
        self.branches.iter().position(|b| b.branch == branch)
    }
}

/// Bytes needed per (node, branch) by the engine: a 12-byte witness, a 4-byte
/// component label, one attempt counter and four bits, rounded up.
pub const BYTES_PER_NODE_BRANCH: u64 = 18;

/// Estimated peak memory (bytes) of a workspace over `grid` with `branches` branches.
pub fn memory_estimate(grid: &Grid, branches: usize) -> u64 {
    let nodes = grid.len() as u64;
    nodes * branches as u64 * BYTES_PER_NODE_BRANCH + nodes
}

fn progress_bar(total: u64, enabled: bool, what: &str) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{msg:>24} [{bar:40.cyan/blue}] {pos}/{len} (node, branch) pairs  {elapsed_precise} eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Computes the workspace of `slice` for `robot`.
///
/// Errors before any work when the grid would need more than
/// `options.max_memory` bytes.
pub fn compute(robot: &Robot, slice: &Slice, options: &Options) -> Result<Workspace> {
    let grid = slice.grid;
    let parallel = slice_is_parallel(robot, slice);
    let branches: &[Branch] = if parallel {
        &Branch::CASE2
    } else {
        &Branch::CASE1
    };
    let estimate = memory_estimate(&grid, branches.len());
    if estimate > options.max_memory {
        return Err(Error::Memory(format!(
            "the grid of {} nodes × {} branches needs about {} MiB, more than --max-memory = {} MiB; use a coarser --grid or raise --max-memory",
            grid.len(),
            branches.len(),
            estimate >> 20,
            options.max_memory >> 20
        )));
    }
    let start = Instant::now();
    let pb = progress_bar(
        (grid.len() * branches.len()) as u64,
        options.progress,
        options.method.name(),
    );
    let witnesses: Vec<Vec<Witness>> = branches
        .iter()
        .enumerate()
        .map(|(b, &branch)| match options.method {
            Method::MonteCarlo => monte_carlo_branch(robot, slice, b, branch, options, &pb),
            Method::Fast => fast_branch(robot, slice, b, branch, options, &pb),
        })
        .collect();
    pb.finish_and_clear();
    let reachable: Vec<NodeSet> = witnesses
        .iter()
        .map(|w| NodeSet::from_fn_par(grid.len(), |i| !w[i][0].is_nan()))
        .collect();
    let union = reachable
        .iter()
        .fold(NodeSet::new(grid.len()), |acc, r| acc.union(r));
    let branches = branches
        .iter()
        .zip(witnesses)
        .zip(reachable)
        .map(|((&branch, witnesses), reachable)| {
            let boundary = classify::boundary(&grid, &reachable);
            let barrier = classify::barrier(&grid, &boundary, &union);
            let (components, component_sizes) = classify::components(&grid, &reachable);
            BranchWorkspace {
                branch,
                witnesses,
                reachable,
                boundary,
                barrier,
                components,
                component_sizes,
            }
        })
        .collect();
    Ok(Workspace {
        slice: slice.clone(),
        method: options.method,
        samples: options.samples,
        seed: options.seed,
        elapsed: start.elapsed(),
        parallel,
        branches,
        union,
    })
}

fn slice_is_parallel(robot: &Robot, slice: &Slice) -> bool {
    InverseKinematics::new(robot, &slice.node_pose(0)).is_parallel()
}

fn monte_carlo_branch(
    robot: &Robot,
    slice: &Slice,
    b: usize,
    branch: Branch,
    options: &Options,
    pb: &ProgressBar,
) -> Vec<Witness> {
    let psi_range = leg_length_range(robot);
    (0..slice.grid.len())
        .into_par_iter()
        .map(|i| {
            let problem = NodeProblem::new(robot, &slice.node_pose(i), branch);
            let mut rng = node_rng(options.seed, i, b);
            let w = monte_carlo_node(&problem, psi_range, options.samples, &mut rng);
            pb.inc(1);
            w.unwrap_or(NO_WITNESS)
        })
        .collect()
}

/// Attempts at a node before the fast method gives up on it: the first with
/// a global search, later ones (after new neighbours were found) local only.
const MAX_ATTEMPTS: u8 = 3;

fn seed_nodes(grid: &Grid, spacing: f64) -> Vec<usize> {
    let picks = |axis: &grid::Axis| -> Vec<usize> {
        let n = axis.n;
        let stride = if axis.spacing() > 0.0 {
            ((spacing / axis.spacing()).round() as usize).max(1)
        } else {
            1
        };
        let mut v: Vec<usize> = (0..n).step_by(stride).collect();
        if v.last() != Some(&(n - 1)) {
            v.push(n - 1);
        }
        v
    };
    let [px, py, pz] = grid.axes.each_ref().map(picks);
    let mut nodes = Vec::with_capacity(px.len() * py.len() * pz.len());
    for &iz in &pz {
        for &iy in &py {
            for &ix in &px {
                nodes.push(grid.index([ix, iy, iz]));
            }
        }
    }
    nodes
}

fn fast_branch(
    robot: &Robot,
    slice: &Slice,
    b: usize,
    branch: Branch,
    options: &Options,
    pb: &ProgressBar,
) -> Vec<Witness> {
    let grid = &slice.grid;
    let spacing = grid.axes.iter().map(|a| a.spacing()).fold(0.0, f64::max);
    // At a node next to the found set whose local search failed, draw n_t/4
    // (case 2) or n_t/2 (case 1) samples of the reduced decision space: their
    // density on R_σ is at least 4× (2×) Monte Carlo's, so this search finds a
    // witness at least as often as the paper's n_t draws (see the README).
    let parallel = slice_is_parallel(robot, slice);
    let frontier_samples = options.samples.div_ceil(if parallel { 4 } else { 2 });
    let local = LocalSearch {
        local_samples: options.local_samples,
        global_samples: frontier_samples,
        angle_radius: (20.0 * spacing).min(180.0).to_radians(),
        psi_radius: 2.0 * spacing,
    };
    let seed_search = LocalSearch {
        global_samples: if options.seed_samples == 0 {
            frontier_samples
        } else {
            options.seed_samples
        },
        ..local
    };
    let retry = LocalSearch {
        global_samples: 0,
        local_samples: options.local_samples / 2,
        ..local
    };
    let mut witnesses = vec![NO_WITNESS; grid.len()];
    let mut attempts = vec![0u8; grid.len()];
    let mut pending = seed_nodes(grid, options.seed_spacing);
    let mut first_pass = true;
    while !pending.is_empty() {
        let results: Vec<Option<Witness>> = pending
            .par_iter()
            .map(|&i| {
                // At most 26 neighbours: keep their witnesses on the stack.
                let mut buffer = [Decision {
                    phi1_b: 0.0,
                    psi_b: 0.0,
                    alpha_b: 0.0,
                }; 26];
                let mut count = 0;
                for dv in grid
                    .all_neighbours(i)
                    .filter_map(|n| witness_decision(&witnesses[n]))
                {
                    buffer[count] = dv;
                    count += 1;
                }
                let anchors = &buffer[..count];
                let search = match (first_pass, attempts[i]) {
                    (true, _) => &seed_search,
                    (false, 0) => &local,
                    _ => &retry,
                };
                let problem = NodeProblem::new(robot, &slice.node_pose(i), branch);
                let mut rng = node_rng(options.seed, i, b + 8 * attempts[i] as usize);
                fast_node(&problem, anchors, search, &mut rng)
            })
            .collect();
        let mut found = Vec::new();
        for (&i, w) in pending.iter().zip(results) {
            if attempts[i] == 0 {
                pb.inc(1);
            }
            attempts[i] = attempts[i].saturating_add(1);
            if let Some(w) = w {
                witnesses[i] = w;
                found.push(i);
            }
        }
        let mut next: Vec<usize> = found
            .iter()
            .flat_map(|&i| grid.all_neighbours(i))
            .filter(|&n| witnesses[n][0].is_nan() && attempts[n] < MAX_ATTEMPTS)
            .collect();
        next.sort_unstable();
        next.dedup();
        pending = next;
        first_pass = false;
    }
    let unvisited = attempts.iter().filter(|&&a| a == 0).count();
    pb.inc(unvisited as u64);
    witnesses
}
