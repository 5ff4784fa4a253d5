//! The workspace engine (paper Section 3): for every node of a slice's grid
//! and every IK branch, decide whether R_σ is empty, keep a witness posture,
//! then derive boundaries, internal barriers and connected components.
//!
//! [`compute`] is the entry point; [`Workspace`] holds the result.

pub mod bitset;
pub mod branch_change;
mod certified;
pub mod classify;
mod fast;
pub mod grid;
mod monte_carlo;
pub mod output;
#[cfg(feature = "parquet")]
pub mod parquet;
pub(crate) mod search;
pub mod slice;
pub mod stack;
pub mod surface;
pub mod table;

use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::collision::Obb;
use crate::error::{Error, Result};
use crate::feasibility::Witnesses;
use crate::feasibility::kernel::BranchSetup;
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::mechanism::leg_length_range;
pub use crate::progress::{Progress, Silent};
use crate::robot::Robot;
use crate::structure::Structure;
use bitset::NodeSet;
use grid::Grid;
pub use slice::Slice;

/// How R_σ is tested for emptiness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Ours: witness continuation from neighbouring nodes over the grid, a
    /// local search around their witnesses where it fails, and a stratified
    /// search matching Monte Carlo's budget there and at seed nodes (see
    /// `docs/fast-method.md`).
    Fast,
    /// The paper's algorithm: up to n_t uniform samples per (node, branch).
    MonteCarlo,
    /// The fast method, then a proof for every node it leaves unreachable:
    /// interval branch and prune over the decision variables
    /// ([`crate::certify`], `docs/certified.md`). Each (node, branch) ends
    /// reachable (a witness), unreachable (proved) or undecided.
    Certified,
}

impl Method {
    /// Name as written at the CLI and in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Fast => "fast",
            Method::MonteCarlo => "monte-carlo",
            Method::Certified => "certified",
        }
    }
}

/// Options of a workspace computation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
    /// Candidate decisions per (node, pair of branches) of the
    /// branch-change search (`branch_change`); 0 skips it.
    pub branch_change_samples: usize,
    /// Certified method: the width limit and box budgets of the proofs.
    pub certify: crate::certify::CertifyOptions,
}

impl Default for Options {
    /// The paper's budget (n_t = 5000) with the fast method, seed 1, and a
    /// 4 GiB memory limit: the defaults of scenes and of the command line.
    fn default() -> Self {
        Options {
            method: Method::Fast,
            samples: 5000,
            seed: 1,
            seed_spacing: 8.0,
            seed_samples: 0,
            local_samples: 100,
            max_memory: 4 << 30,
            branch_change_samples: 64,
            certify: crate::certify::CertifyOptions::default(),
        }
    }
}

impl Options {
    /// Checks the budgets: n_t ≥ 1 and a positive, finite seed spacing; the
    /// error names the option.
    pub fn validate(&self) -> Result<()> {
        if self.samples == 0 {
            return Err(Error::invalid(
                "samples",
                "0: at least one sample per (node, branch) is needed",
            ));
        }
        if !(self.seed_spacing.is_finite() && self.seed_spacing > 0.0) {
            return Err(Error::invalid(
                "seed_spacing",
                format!("{} must be a positive length in cm", self.seed_spacing),
            ));
        }
        self.certify.validate()
    }
}

/// The workspace of one branch over the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchWorkspace {
    /// The IK branch (σ1, σ2); σ1 = 0 in case 2.
    pub branch: Branch,
    /// Witness decision variables per node (none where unreachable).
    pub witnesses: Witnesses,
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
    /// Nodes the robot alone reaches on this branch and the structure
    /// closes (empty without a structure).
    pub closed_by_structure: NodeSet,
    /// The robot alone's witness at each node of `closed_by_structure` (a
    /// posture that the structure forbids); no nodes without a structure.
    pub closed: Witnesses,
    /// Certified method: nodes neither proved unreachable nor found
    /// reachable (empty for the other methods).
    pub undecided: NodeSet,
    /// Certified method: barrier nodes with an undecided face neighbour in
    /// this branch — the barrier there may be a gap in the proof.
    pub uncertain_barrier: NodeSet,
    /// Certified method: what the proofs of this branch did.
    pub proof: Option<ProofCounts>,
}

/// What the proofs of one branch did (`--method certified`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProofCounts {
    /// (node, branch) pairs proved unreachable.
    pub unreachable: usize,
    /// Pairs left undecided.
    pub undecided: usize,
    /// Pairs the fast method missed and the proof's search found reachable.
    pub found: usize,
    /// Decision boxes examined.
    pub boxes: u64,
    /// Total volume of the undecided leaves (deg²·cm in case 2, deg·cm in
    /// case 1).
    pub undecided_volume: f64,
    /// Wall time of this branch's proofs (s).
    pub time_s: f64,
}

impl BranchWorkspace {
    /// The witness decision variables at node `i`, if reachable.
    pub fn witness(&self, i: usize) -> Option<Decision> {
        self.witnesses.get(i).map(|w| w.decision())
    }

    /// The robot alone's witness at a node the structure closes.
    pub fn closed_witness(&self, i: usize) -> Option<Decision> {
        (i < self.closed.len())
            .then(|| self.closed.get(i))
            .flatten()
            .map(|w| w.decision())
    }
}

/// A computed workspace slice.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The slice (orientation, grid, beams).
    pub slice: Slice,
    /// The obstacles it was computed against: the slice's colliding beams.
    pub structure: Structure,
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
    /// One entry per branch, in the order of `docs/model.md`.
    pub branches: Vec<BranchWorkspace>,
    /// Nodes reached by at least one branch.
    pub union: NodeSet,
    /// Where two branches meet within the continuity bound
    /// ([`branch_change`]), in grid order per pair of branches.
    pub branch_changes: Vec<branch_change::BranchChange>,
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

    /// The IK case of the slice: 1 (four branches) or 2 (parallel planes,
    /// two branches).
    pub fn case(&self) -> u8 {
        if self.parallel { 2 } else { 1 }
    }

    /// A few lines for a terminal: grid, case, method, time, and per branch
    /// the reachable, boundary and barrier node counts and the largest
    /// component sizes.
    pub fn report(&self, scene_name: &str) -> String {
        let dims: Vec<String> = self
            .slice
            .grid
            .dims()
            .iter()
            .filter(|&&n| n > 1)
            .map(|n| n.to_string())
            .collect();
        let stack = match &self.slice.sweep {
            Some(sw) => format!(
                " × {} orientations (γ about {} from {}° by {}°)",
                sw.n,
                sw.axis_label(),
                sw.from_deg,
                sw.step_deg()
            ),
            None => String::new(),
        };
        let mut s = format!(
            "{scene_name}: {} grid{stack}, case {}, method {}, {:.2} s\n",
            dims.join("×"),
            self.case(),
            self.method.name(),
            self.elapsed.as_secs_f64()
        );
        for b in &self.branches {
            s += &format!(
                "  {:<22} reachable {:>6}  boundary {:>5}  barrier {:>5}  components {:?}\n",
                b.branch.label(),
                b.reachable.count(),
                b.boundary.count(),
                b.barrier.count(),
                &b.component_sizes[..b.component_sizes.len().min(6)]
            );
            if let Some(p) = &b.proof {
                s += &format!(
                    "  {:<22} proved unreachable {:>6}  undecided {:>4}  found reachable {:>4}  uncertain barrier {:>4}  ({} boxes, {:.2} s)\n",
                    "",
                    p.unreachable,
                    p.undecided,
                    p.found,
                    b.uncertain_barrier.count(),
                    p.boxes,
                    p.time_s
                );
            }
        }
        s += &self.branch_change_report();
        s.trim_end().to_string()
    }

    /// One line on the branch changes: how many nodes, or that none exists
    /// (and why, when the hip cannot reach cos θA = 0 anywhere).
    pub fn branch_change_report(&self) -> String {
        if self.branches.len() < 2 {
            return String::new();
        }
        if self.branch_changes.is_empty() {
            return "  branch changes: none (no node where two branches give the same posture within the continuity bound)\n".into();
        }
        let nodes: std::collections::BTreeSet<usize> =
            self.branch_changes.iter().map(|c| c.node).collect();
        format!(
            "  branch changes: {} (node, pair) at {} nodes\n",
            self.branch_changes.len(),
            nodes.len()
        )
    }
}

/// Bytes kept per (node, branch) by the engine: a 12-byte witness, a 4-byte
/// component label and three bits (reachable, boundary, barrier), rounded up.
pub const BYTES_PER_NODE_BRANCH: u64 = 17;

/// Bytes per (node, branch) kept meanwhile when the slice has a structure:
/// the witnesses of the robot alone (12 bytes), until the nodes the
/// structure closes are known.
pub const BYTES_PER_NODE_BRANCH_ALONE: u64 = 12;

/// Bytes per node of a branch being searched (the fast method's two
/// counters and its flags).
pub const BYTES_PER_NODE_SEARCH: u64 = 3;

/// Branches searched at the same time.
pub const BRANCHES_AT_ONCE: usize = 2;

/// Estimated peak memory (bytes) of a workspace over `grid` with `branches`
/// branches: what every branch keeps (and, with a `structure`, the robot
/// alone's witnesses meanwhile), what the branches searched at once use,
/// and one byte per node for the union and rounding.
pub fn memory_estimate(grid: &Grid, branches: usize, structure: bool) -> u64 {
    let nodes = grid.len() as u64;
    let at_once = branches.min(BRANCHES_AT_ONCE) as u64;
    let alone = if structure {
        BYTES_PER_NODE_BRANCH_ALONE
    } else {
        0
    };
    nodes
        * (branches as u64 * (BYTES_PER_NODE_BRANCH + alone) + at_once * BYTES_PER_NODE_SEARCH + 1)
}

/// Computes the workspace of `slice` for `robot`: every (node, branch)
/// tested with `options.method`, then boundaries, barriers and components.
/// With a structure (colliding beams) the robot alone is computed first,
/// with the same method and seed; its witnesses that clear the structure
/// are witnesses with it, and the nodes it reaches that the structure
/// leaves unreachable are the branch's `closed_by_structure`.
///
/// Errors before any work when the options or the structure are invalid
/// (foot A inside a beam) or the grid would need more than
/// `options.max_memory` bytes ([`Error::Memory`]).
pub fn compute(robot: &Robot, slice: &Slice, options: &Options) -> Result<Workspace> {
    compute_with_progress(robot, slice, options, &Silent)
}

/// [`compute`], reporting the (node, branch) pairs decided to `progress`.
pub fn compute_with_progress(
    robot: &Robot,
    slice: &Slice,
    options: &Options,
    progress: &dyn Progress,
) -> Result<Workspace> {
    options.validate()?;
    let structure = Structure::new(
        &slice.beams,
        &Obb::foot(
            robot,
            &nalgebra::Vector3::zeros(),
            &nalgebra::Matrix3::identity(),
        ),
    )?;
    let grid = slice.grid;
    let parallel = slice.case()?;
    let branches = Branch::all(parallel);
    let needed = memory_estimate(&grid, branches.len(), !structure.is_empty());
    if needed > options.max_memory {
        return Err(Error::Memory {
            nodes: grid.len(),
            branches: branches.len(),
            needed,
            limit: options.max_memory,
        });
    }
    let start = Instant::now();
    let runs = if structure.is_empty() { 1 } else { 2 };
    progress.start(
        options.method.name(),
        (runs * grid.len() * branches.len()) as u64,
    );
    let alone = (!structure.is_empty())
        .then(|| search(robot, slice, options, &Structure::none(), None, progress));
    let witnesses = search(
        robot,
        slice,
        options,
        &structure,
        alone.as_deref(),
        progress,
    );
    progress.finish();
    let (witnesses, proofs) = if options.method == Method::Certified {
        certified::certify_all(robot, slice, options, &structure, witnesses, progress)
    } else {
        let none = vec![None; witnesses.len()];
        (witnesses, none)
    };
    let reachable: Vec<NodeSet> = witnesses
        .iter()
        .map(|w| NodeSet::from_fn_par(grid.len(), |i| w.contains(i)))
        .collect();
    let union = reachable
        .iter()
        .fold(NodeSet::new(grid.len()), |acc, r| acc.union(r));
    let mut alone = alone.map(Vec::into_iter);
    let branches = branches
        .iter()
        .zip(witnesses)
        .zip(reachable)
        .zip(proofs)
        .map(|(((&branch, witnesses), reachable), proof)| {
            // The robot alone's witnesses where the structure closes the node.
            let mut closed = alone
                .as_mut()
                .and_then(Iterator::next)
                .unwrap_or_else(|| Witnesses::new(0));
            closed.remove_where(|i| reachable.contains(i));
            (branch, witnesses, reachable, closed, proof)
        })
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(branch, witnesses, reachable, closed, proof)| {
            let boundary = classify::boundary(&grid, &reachable);
            let barrier = classify::barrier(&grid, &boundary, &union);
            let (undecided, proof) = match proof {
                Some((set, counts)) => (set, Some(counts)),
                None => (NodeSet::new(grid.len()), None),
            };
            let uncertain_barrier = classify::uncertain(&grid, &barrier, &undecided);
            let (components, component_sizes) = classify::components(&grid, &reachable);
            BranchWorkspace {
                branch,
                witnesses,
                reachable,
                boundary,
                barrier,
                components,
                component_sizes,
                closed_by_structure: NodeSet::from_fn_par(grid.len(), |i| {
                    i < closed.len() && closed.contains(i)
                }),
                closed,
                undecided,
                uncertain_barrier,
                proof,
            }
        })
        .collect();
    let mut ws = Workspace {
        slice: slice.clone(),
        structure,
        method: options.method,
        samples: options.samples,
        seed: options.seed,
        elapsed: start.elapsed(),
        parallel,
        branches,
        union,
        branch_changes: Vec::new(),
    };
    if options.branch_change_samples > 0 {
        ws.branch_changes = branch_change::find(
            robot,
            &ws,
            &branch_change::BranchChangeOptions {
                samples: options.branch_change_samples,
                bound: crate::motion::ContinuityBound::default_step(),
                seed: options.seed,
            },
        );
    }
    ws.elapsed = start.elapsed();
    Ok(ws)
}

/// The witnesses of every branch of the slice against `structure`, up to
/// [`BRANCHES_AT_ONCE`] branches at once (the small rounds of one fill the
/// other's idle threads). `initial` witnesses (of the robot alone) that
/// clear the structure are kept as they are.
fn search(
    robot: &Robot,
    slice: &Slice,
    options: &Options,
    structure: &Structure,
    initial: Option<&[Witnesses]>,
    progress: &dyn Progress,
) -> Vec<Witnesses> {
    let branches = Branch::all(slice.case().unwrap_or(false));
    let psi_range = leg_length_range(robot);
    let rotations = slice.rotations();
    let search_branch = |b: usize, branch: Branch| {
        let setups: Vec<BranchSetup> = rotations
            .iter()
            .map(|r| BranchSetup::with_psi_range(robot, r.matrix(), branch, structure, psi_range))
            .collect();
        let initial = initial.map(|w| &w[b]);
        match options.method {
            Method::MonteCarlo => {
                monte_carlo::monte_carlo_branch(&setups, slice, b, options, initial, progress)
            }
            Method::Fast | Method::Certified if slice.grid.layers > 1 => {
                fast_by_layer(&setups, slice, b, options, initial, progress)
            }
            Method::Fast | Method::Certified => {
                fast::fast_branch(&setups, slice, b, options, initial, progress)
            }
        }
    };
    (0..branches.len())
        .step_by(BRANCHES_AT_ONCE)
        .flat_map(|first| {
            let group = first..(first + BRANCHES_AT_ONCE).min(branches.len());
            group
                .into_par_iter()
                .map(|b| search_branch(b, branches[b]))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The fast method over a stack, layer by layer: each layer is searched as
/// the plain slice at its orientation (so layer k of a stack is exactly the
/// slice at R_k), and the stack's classification then joins the layers.
/// Searching the layers together, continuing witnesses across them, took
/// twice as long for the same nodes give or take the fringe (the
/// continuation retries nodes whenever a neighbour in another layer is
/// found).
fn fast_by_layer(
    setups: &[BranchSetup],
    slice: &Slice,
    b: usize,
    options: &Options,
    initial: Option<&Witnesses>,
    progress: &dyn Progress,
) -> Witnesses {
    let grid = slice.grid;
    let n = grid.layer_len();
    let mut out = Witnesses::new(grid.len());
    for k in 0..grid.layers {
        let layer = Slice {
            rotation: slice.layer_rotation(k),
            sweep: None,
            grid: Grid::new(grid.axes),
            beams: slice.beams.clone(),
        };
        let initial = initial.map(|w| {
            let mut part = Witnesses::new(n);
            for i in 0..n {
                if let Some(x) = w.get(k * n + i) {
                    part.set(i, x);
                }
            }
            part
        });
        let found = fast::fast_branch(
            &setups[k..=k],
            &layer,
            b,
            options,
            initial.as_ref(),
            progress,
        );
        for i in 0..n {
            if let Some(x) = found.get(i) {
                out.set(k * n + i, x);
            }
        }
    }
    out
}
