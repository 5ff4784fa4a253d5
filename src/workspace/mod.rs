//! The workspace engine (paper Section 3): for every node of a slice's grid
//! and every IK branch, decide whether R_σ is empty, keep a witness posture,
//! then derive boundaries, internal barriers and connected components.

pub mod bitset;
pub mod classify;
pub mod grid;
pub mod kernel;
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
use kernel::{BranchSetup, FrameCache};
use scene::Slice;
use search::{
    Lattice, LocalSearch, NO_WITNESS, Witness, equivalent_cells, exact_anchor_cached, fast_node,
    monte_carlo_node, node_rng, witness_decision,
};

/// How R_σ is tested for emptiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Ours: witness continuation from neighbouring nodes over the grid, a
    /// local search around their witnesses where it fails, and a stratified
    /// search matching Monte Carlo's budget there and at seed nodes (see
    /// the README).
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
    /// Fast method: the Monte Carlo budget (uniform draws) that the
    /// stratified search at a seed node matches; 0 means n_t, the budget
    /// matched at every other node the fast method searches.
    pub seed_samples: usize,
    /// Fast method: candidate angle pairs of the local search around the
    /// neighbours' witnesses, at a node where none of them is feasible.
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
            local_samples: 100,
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

/// Bytes kept per (node, branch) by the engine: a 12-byte witness, a 4-byte
/// component label and three bits (reachable, boundary, barrier), rounded up.
pub const BYTES_PER_NODE_BRANCH: u64 = 17;

/// Bytes per node of a branch being searched (the fast method's two
/// counters and its flags).
pub const BYTES_PER_NODE_SEARCH: u64 = 3;

/// Branches searched at the same time.
pub const BRANCHES_AT_ONCE: usize = 2;

/// Estimated peak memory (bytes) of a workspace over `grid` with `branches`
/// branches: what every branch keeps, what the branches searched at once use
/// meanwhile, and one byte per node for the union and rounding.
pub fn memory_estimate(grid: &Grid, branches: usize) -> u64 {
    let nodes = grid.len() as u64;
    let at_once = branches.min(BRANCHES_AT_ONCE) as u64;
    nodes * (branches as u64 * BYTES_PER_NODE_BRANCH + at_once * BYTES_PER_NODE_SEARCH + 1)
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
    let psi_range = leg_length_range(robot);
    // Branches are independent: search up to BRANCHES_AT_ONCE of them at
    // once, so that the small rounds of one fill the other's idle threads.
    let search_branch = |b: usize, branch: Branch| {
        let setup = BranchSetup::with_psi_range(robot, slice.rotation.matrix(), branch, psi_range);
        match options.method {
            Method::MonteCarlo => monte_carlo_branch(&setup, slice, b, options, &pb),
            Method::Fast => fast_branch(&setup, slice, b, options, &pb),
        }
    };
    let witnesses: Vec<Vec<Witness>> = (0..branches.len())
        .step_by(BRANCHES_AT_ONCE)
        .flat_map(|first| {
            let group = first..(first + BRANCHES_AT_ONCE).min(branches.len());
            group
                .into_par_iter()
                .map(|b| search_branch(b, branches[b]))
                .collect::<Vec<_>>()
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
        .par_iter()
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
    setup: &BranchSetup,
    slice: &Slice,
    b: usize,
    options: &Options,
    pb: &ProgressBar,
) -> Vec<Witness> {
    let psi_range = setup.psi_range();
    (0..slice.grid.len())
        .into_par_iter()
        .map(|i| {
            let problem = setup.node(&slice.grid.position(i));
            let mut rng = node_rng(options.seed, i, b);
            let w = monte_carlo_node(&problem, psi_range, options.samples, &mut rng);
            pb.inc(1);
            w.unwrap_or(NO_WITNESS)
        })
        .collect()
}

/// The fast method's lattice has this many times fewer cells than the
/// Monte-Carlo-equivalent count (each cell then draws more ψB candidates).
const LATTICE_COARSENING: f64 = 9.0;

/// The fast method's sampling density in the narrowed decision region, as a
/// multiple of Monte Carlo's.
const OVERSAMPLING: f64 = 1.0;

/// Continuation rounds with fewer nodes than this run on one thread.
const SERIAL_ROUND: usize = 128;

/// Grid steps within which the fast method gathers distinct witnesses as
/// extra anchors at a node whose neighbours' witnesses fail.
const ANCHOR_RADIUS: usize = 3;

/// Full searches at a node before the fast method gives up on it: the first
/// with the stratified search, later ones (after new neighbours were found)
/// local only.
const MAX_SEARCHES: u8 = 2;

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
    setup: &BranchSetup,
    slice: &Slice,
    b: usize,
    options: &Options,
    pb: &ProgressBar,
) -> Vec<Witness> {
    let robot = setup.robot();
    let grid = &slice.grid;
    let spacing = grid.axes.iter().map(|a| a.spacing()).fold(0.0, f64::max);
    // Where the local search fails (and at seed nodes) the stratified search
    // matches Monte Carlo's budget: its expected number of feasible
    // candidates is at least that of the paper's n_t draws (see
    // `search::stratified_search` and the README).
    let parallel = setup.is_parallel();
    let equivalent = equivalent_cells(options.samples, robot.phi_max(), parallel);
    let lattice = |equivalent: f64| {
        Lattice::new(
            equivalent / LATTICE_COARSENING,
            equivalent,
            OVERSAMPLING,
            parallel,
        )
    };
    let local = LocalSearch {
        local_samples: options.local_samples,
        lattice: Some(lattice(equivalent)),
        angle_radius: (20.0 * spacing).min(180.0).to_radians(),
        psi_radius: 2.0 * spacing,
    };
    let seed_search = LocalSearch {
        lattice: Some(if options.seed_samples == 0 {
            lattice(equivalent)
        } else {
            lattice(equivalent_cells(
                options.seed_samples,
                robot.phi_max(),
                parallel,
            ))
        }),
        ..local
    };
    // A node searched again because neighbours were found since.
    let retry = LocalSearch {
        lattice: None,
        local_samples: options.local_samples / 2,
        ..local
    };
    let polish = LocalSearch {
        lattice: None,
        ..local
    };
    let mut state = FastState::new(grid.len());
    let mut to_search = seed_nodes(grid, options.seed_spacing);
    let mut first_round = true;
    let mut polished = false;
    while !to_search.is_empty() {
        // Expensive round: the full search at nodes whose neighbours' exact
        // witnesses failed, once per new set of found neighbours.
        let results: Vec<Option<Witness>> = to_search
            .par_iter()
            .map(|&i| {
                let search = match (first_round, state.searches[i]) {
                    (true, _) => &seed_search,
                    (false, 0) => &local,
                    _ if polished => &polish,
                    _ => &retry,
                };
                let problem = setup.node(&grid.position(i));
                let mut rng = node_rng(options.seed, i, b + 8 * state.searches[i] as usize);
                with_anchors(grid, &state.witnesses, i, |anchors| {
                    let farther = || farther_anchors(grid, &state.witnesses, i, anchors);
                    fast_node(&problem, anchors, farther, search, &mut rng)
                })
            })
            .collect();
        first_round = false;
        let mut found = Vec::new();
        let mut first_visits = 0;
        for (&i, w) in to_search.iter().zip(results) {
            state.searches[i] = state.searches[i].saturating_add(1);
            state.anchors_at_search[i] = found_neighbours(grid, &state.witnesses, i);
            first_visits += u64::from(state.visit(i));
            if let Some(w) = w {
                state.witnesses[i] = w;
                found.push(i);
            }
        }
        pb.inc(first_visits);
        // Cheap rounds: continuation from the nodes just found, testing only
        // the neighbours' witnesses, until nothing new is found.
        let mut deferred = Vec::new();
        while !found.is_empty() {
            let pending = state.unresolved_neighbours(grid, &found);
            let step = |cache: &mut FrameCache, &i: &usize| {
                let problem = setup.node(&grid.position(i));
                if problem.feet_interfere() {
                    return None;
                }
                grid.find_map_neighbour(i, |n| {
                    witness_decision(&state.witnesses[n])
                        .and_then(|a| exact_anchor_cached(&problem, &a, cache))
                })
            };
            // Small rounds cost more to split across threads than to run.
            let results: Vec<Option<Witness>> = if pending.len() < SERIAL_ROUND {
                let mut cache = FrameCache::default();
                pending.iter().map(|i| step(&mut cache, i)).collect()
            } else {
                pending
                    .par_iter()
                    .map_init(FrameCache::default, step)
                    .collect()
            };
            found.clear();
            let mut first_visits = 0;
            for (&i, w) in pending.iter().zip(results) {
                first_visits += u64::from(state.visit(i));
                match w {
                    Some(w) => {
                        state.witnesses[i] = w;
                        found.push(i);
                    }
                    None if state.set(i, DEFERRED) => deferred.push(i),
                    None => {}
                }
            }
            pb.inc(first_visits);
        }
        // The next expensive round: deferred nodes still unresolved, with
        // more found neighbours than at their last search.
        to_search = deferred
            .into_iter()
            .filter(|&i| {
                state.clear(i, DEFERRED);
                state.witnesses[i][0].is_nan()
                    && state.searches[i] < MAX_SEARCHES
                    && found_neighbours(grid, &state.witnesses, i) > state.anchors_at_search[i]
            })
            .collect();
        if to_search.is_empty() && !polished {
            // Polish: one more local search (full budget, no stratified
            // search) at unresolved nodes with at least two found face
            // neighbours: pockets of the found set.
            polished = true;
            to_search = (0..grid.len())
                .filter(|&i| {
                    if !state.witnesses[i][0].is_nan() || state.searches[i] >= MAX_SEARCHES {
                        return false;
                    }
                    let mut faces = 0;
                    grid.for_each_neighbour(i, true, |n| {
                        faces += u8::from(!state.witnesses[n][0].is_nan())
                    });
                    faces >= 2
                })
                .collect();
        }
    }
    let unvisited = state.flags.iter().filter(|&&f| f & VISITED == 0).count();
    pb.inc(unvisited as u64);
    state.witnesses
}

/// The fast method's bookkeeping over one branch's grid: a witness and
/// three bytes a node.
struct FastState {
    witnesses: Vec<Witness>,
    /// Full searches run at each node.
    searches: Vec<u8>,
    /// Found neighbours at a node's last full search.
    anchors_at_search: Vec<u8>,
    /// [`VISITED`], [`DEFERRED`] and [`QUEUED`] bits per node.
    flags: Vec<u8>,
}

/// The node was tested at all (for the progress bar).
const VISITED: u8 = 1;
/// The node waits for the next expensive round.
const DEFERRED: u8 = 2;
/// Scratch mark of [`FastState::unresolved_neighbours`].
const QUEUED: u8 = 4;

impl FastState {
    fn new(len: usize) -> Self {
        FastState {
            witnesses: vec![NO_WITNESS; len],
            searches: vec![0; len],
            anchors_at_search: vec![0; len],
            flags: vec![0; len],
        }
    }

    /// Sets `bit` of node `i`; true when it was not set.
    fn set(&mut self, i: usize, bit: u8) -> bool {
        let was = self.flags[i] & bit != 0;
        self.flags[i] |= bit;
        !was
    }

    fn clear(&mut self, i: usize, bit: u8) {
        self.flags[i] &= !bit;
    }

    /// Marks node `i` visited; true the first time.
    fn visit(&mut self, i: usize) -> bool {
        self.set(i, VISITED)
    }

    /// The unresolved neighbours of `nodes`, each once (the order within a
    /// round does not change any result).
    fn unresolved_neighbours(&mut self, grid: &Grid, nodes: &[usize]) -> Vec<usize> {
        let mut next = Vec::new();
        for &i in nodes {
            grid.for_each_neighbour(i, false, |n| {
                if self.witnesses[n][0].is_nan() && self.flags[n] & QUEUED == 0 {
                    self.flags[n] |= QUEUED;
                    next.push(n);
                }
            });
        }
        for &n in &next {
            self.clear(n, QUEUED);
        }
        next
    }
}

/// Calls `f` with the witnesses of node `i`'s found neighbours (at most 26,
/// kept on the stack).
fn with_anchors<T>(
    grid: &Grid,
    witnesses: &[Witness],
    i: usize,
    f: impl FnOnce(&[Decision]) -> T,
) -> T {
    let mut buffer = [Decision::default(); 26];
    let mut count = 0;
    grid.for_each_neighbour(i, false, |n| {
        if let Some(dv) = witness_decision(&witnesses[n]) {
            buffer[count] = dv;
            count += 1;
        }
    });
    f(&buffer[..count])
}

/// Number of found neighbours of node `i`.
fn found_neighbours(grid: &Grid, witnesses: &[Witness], i: usize) -> u8 {
    let mut count = 0u8;
    grid.for_each_neighbour(i, false, |n| count += u8::from(!witnesses[n][0].is_nan()));
    count
}

/// The distinct witnesses within [`ANCHOR_RADIUS`] steps of node `i` that
/// are not among its neighbours' `anchors`.
fn farther_anchors(
    grid: &Grid,
    witnesses: &[Witness],
    i: usize,
    anchors: &[Decision],
) -> Vec<Decision> {
    let mut far: Vec<Decision> = Vec::new();
    grid.for_each_within(i, ANCHOR_RADIUS, |n| {
        if let Some(dv) = witness_decision(&witnesses[n])
            && !far.contains(&dv)
            && !anchors.contains(&dv)
        {
            far.push(dv);
        }
    });
    far
}
