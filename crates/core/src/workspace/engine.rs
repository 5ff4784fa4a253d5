//! The engine's entry point: the memory estimate, the emptiness tests of
//! every (node, branch) by the chosen method (the robot alone first when
//! the slice has a structure), then the classification of each branch.

use std::time::Instant;

use rayon::prelude::*;

use super::bitset::NodeSet;
use super::grid::Grid;
use super::{
    BranchWorkspace, Method, Options, Progress, ProofCounts, Silent, Slice, Workspace,
    branch_change, certified, classify, fast, fast_state, monte_carlo, planes,
};
use crate::collision::Obb;
use crate::error::{Error, Result};
use crate::feasibility::BranchSetup;
use crate::feasibility::Witnesses;
use crate::kinematics::{Branch, Case, InverseKinematics};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::statics::{StaticsParams, Support};
use crate::structure::Structure;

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
/// are witnesses with it (the fast method searches among the beams only
/// the nodes it reaches), and the nodes it reaches that the structure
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
    let prepared = prepare(robot, slice, options)?;
    let start = Instant::now();
    let runs = prepared.run_all(robot, slice, options, progress);
    let structure = prepared.structure;
    let (witnesses, proofs) = if options.method == Method::Certified {
        certified::certify_all(
            robot,
            slice,
            prepared.case,
            options,
            &structure,
            runs.witnesses,
            progress,
        )
    } else {
        let none = vec![None; runs.witnesses.len()];
        (runs.witnesses, none)
    };
    let reachable: Vec<NodeSet> = witnesses.iter().map(|w| reached(&slice.grid, w)).collect();
    // What the beams close is measured without gravity.
    let geometric: Vec<NodeSet> = match &runs.without_gravity {
        Some(ws) => ws.iter().map(|w| reached(&slice.grid, w)).collect(),
        None => reachable.clone(),
    };
    let union = reachable
        .iter()
        .fold(NodeSet::new(slice.grid.len()), |acc, r| acc.union(r));
    let per_branch = branch_runs(
        prepared.branches,
        witnesses,
        reachable,
        proofs,
        geometric,
        runs.alone,
    );
    let branches = per_branch
        .into_par_iter()
        .map(|runs| classify_branch(robot, slice, &structure, &union, runs))
        .collect();
    let mut ws = Workspace {
        slice: slice.clone(),
        structure,
        method: options.method,
        samples: options.samples,
        seed: options.seed,
        elapsed: start.elapsed(),
        case: prepared.case,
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

/// Each branch's searches and proofs together, with the robot alone's
/// witnesses where the structure closes the node (`alone`, per branch).
fn branch_runs(
    branches: &[Branch],
    witnesses: Vec<Witnesses>,
    reachable: Vec<NodeSet>,
    proofs: Vec<Option<(NodeSet, ProofCounts)>>,
    geometric: Vec<NodeSet>,
    alone: Option<Vec<Witnesses>>,
) -> Vec<BranchRuns> {
    let mut alone = alone.map(Vec::into_iter);
    branches
        .iter()
        .zip(witnesses)
        .zip(reachable)
        .zip(proofs)
        .zip(geometric)
        .map(|((((&branch, witnesses), reachable), proof), geometric)| {
            let closed = alone.as_mut().and_then(Iterator::next).map(|mut w| {
                w.remove_where(|i| geometric.contains(i));
                w
            });
            BranchRuns {
                branch,
                witnesses,
                reachable,
                closed,
                proof,
                geometric,
            }
        })
        .collect()
}

/// The nodes where `w` has a witness.
fn reached(grid: &Grid, w: &Witnesses) -> NodeSet {
    NodeSet::from_fn_par(grid.len(), |i| w.contains(i))
}

/// What [`compute`] checks and builds before any work.
struct Prepared {
    /// The beams without gravity (what the structure closes is measured
    /// against it).
    geometric: Structure,
    /// The beams with the support under gravity, if any.
    structure: Structure,
    support: Option<Support>,
    case: Case,
    branches: &'static [Branch],
}

/// The options, gravity and structure checked, the memory estimated
/// against `options.max_memory` ([`Error::Memory`]), before any work.
fn prepare(robot: &Robot, slice: &Slice, options: &Options) -> Result<Prepared> {
    options.validate()?;
    let support = support_of(robot, slice)?;
    if support.is_some() && options.method == Method::Certified {
        return Err(Error::invalid(
            "method",
            "the certified method cannot prove statics under gravity yet: use `fast` or \
             `monte-carlo` with gravity, or `--no-gravity` to certify the geometry",
        ));
    }
    let foot_a = Obb::foot(
        robot,
        &nalgebra::Vector3::zeros(),
        &nalgebra::Matrix3::identity(),
    );
    let geometric = Structure::new(&slice.beams, &foot_a)?;
    let structure = geometric.clone().with_support(support);
    let grid = slice.grid;
    let case = slice.case()?;
    let branches = Branch::all(case);
    let needed = memory_estimate(&grid, branches.len(), !geometric.is_empty())
        + gravity_memory(&grid, branches.len(), support.is_some());
    if needed > options.max_memory {
        return Err(Error::Memory {
            nodes: grid.len(),
            branches: branches.len(),
            needed,
            limit: options.max_memory,
        });
    }
    Ok(Prepared {
        geometric,
        structure,
        support,
        case,
        branches,
    })
}

/// The witnesses of the searches [`compute`] runs, per branch.
struct Runs {
    /// The robot alone's (with a structure).
    alone: Option<Vec<Witnesses>>,
    /// The beams' without gravity (with gravity).
    without_gravity: Option<Vec<Witnesses>>,
    /// The slice's own: beams and gravity.
    witnesses: Vec<Witnesses>,
}

impl Prepared {
    /// The robot alone (with a structure), the beams without gravity (with
    /// gravity), then the slice itself, each from the previous witnesses.
    fn run_all(
        &self,
        robot: &Robot,
        slice: &Slice,
        options: &Options,
        progress: &dyn Progress,
    ) -> Runs {
        let with_beams = !self.geometric.is_empty();
        let runs = 1 + usize::from(with_beams) + usize::from(self.support.is_some());
        let pairs = runs * slice.grid.len() * self.branches.len();
        progress.start(options.method.name(), pairs as u64);
        let run = |structure: &Structure, initial: Option<&[Witnesses]>, geometric: bool| {
            let initial = Initial {
                witnesses: initial,
                geometric,
            };
            search(
                robot, slice, self.case, options, structure, initial, progress,
            )
        };
        let alone = with_beams.then(|| run(&Structure::none(), None, false));
        let without_gravity = self
            .support
            .is_some()
            .then(|| run(&self.geometric, alone.as_deref(), false));
        // Under gravity the witnesses without it are the same beams': only
        // statics is left to test of them.
        let witnesses = match &without_gravity {
            Some(w) => run(&self.structure, Some(w), true),
            None => run(&self.structure, alone.as_deref(), false),
        };
        progress.finish();
        Runs {
            alone,
            without_gravity,
            witnesses,
        }
    }
}

/// One branch's searches and proofs, before classification.
struct BranchRuns {
    branch: Branch,
    witnesses: Witnesses,
    reachable: NodeSet,
    /// The robot alone's witnesses where the structure closes the node.
    closed: Option<Witnesses>,
    proof: Option<(NodeSet, ProofCounts)>,
    /// Reachable without gravity.
    geometric: NodeSet,
}

/// A branch classified: boundaries, barriers (against the `union` of the
/// branches), components, what the structure and gravity close, the load
/// factors and the proofs' undecided nodes.
fn classify_branch(
    robot: &Robot,
    slice: &Slice,
    structure: &Structure,
    union: &NodeSet,
    runs: BranchRuns,
) -> BranchWorkspace {
    let grid = slice.grid;
    let BranchRuns {
        branch,
        witnesses,
        reachable,
        closed,
        proof,
        geometric,
    } = runs;
    let support = structure.support();
    let load_factors = support.map(|s| load_factors(robot, slice, branch, &witnesses, s));
    let closed_by_gravity = match support {
        Some(_) => geometric.difference(&reachable),
        None => NodeSet::new(grid.len()),
    };
    let boundary = classify::boundary(&grid, &reachable);
    let barrier = classify::barrier(&grid, &boundary, union);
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
            closed.as_ref().is_some_and(|w| w.contains(i))
        }),
        closed,
        closed_by_gravity,
        load_factors,
        undecided,
        uncertain_barrier,
        proof,
    }
}

/// Bytes per (node, branch) kept with gravity: the witnesses without it
/// (12 bytes, meanwhile) and the load factors (4 bytes).
pub const BYTES_PER_NODE_BRANCH_GRAVITY: u64 = 16;

/// The memory [`compute`] needs besides [`memory_estimate`] when the slice
/// has gravity (bytes).
pub(crate) fn gravity_memory(grid: &Grid, branches: usize, gravity: bool) -> u64 {
    if gravity {
        grid.len() as u64 * branches as u64 * BYTES_PER_NODE_BRANCH_GRAVITY
    } else {
        0
    }
}

/// Gravity as foot A sees it with the robot's statics parameters: `None`
/// without gravity; an error naming the robot file's first missing key.
pub fn support_of(robot: &Robot, slice: &Slice) -> Result<Option<Support>> {
    slice
        .gravity
        .map(|gravity| {
            Ok(Support {
                gravity,
                params: StaticsParams::of(robot)?,
            })
        })
        .transpose()
}

/// The load factor k* of every witness of a branch (NaN where unreachable).
fn load_factors(
    robot: &Robot,
    slice: &Slice,
    branch: Branch,
    witnesses: &Witnesses,
    support: &Support,
) -> Vec<f32> {
    (0..slice.grid.len())
        .into_par_iter()
        .map(|i| {
            let Some(w) = witnesses.get(i) else {
                return f32::NAN;
            };
            let ik = InverseKinematics::new(robot, &slice.node_pose(i)).branch(branch);
            ik.solve(&w.decision())
                .map_or(f32::NAN, |q| support.load_factor(robot, &q).value() as f32)
        })
        .collect()
}

/// The witnesses a search of [`compute`] starts from, per branch: the
/// robot alone's (with a structure), or the same structure's without
/// gravity (`geometric`: only statics is left to test of them).
#[derive(Clone, Copy)]
struct Initial<'a> {
    witnesses: Option<&'a [Witnesses]>,
    geometric: bool,
}

/// The witnesses of every branch of the slice against `structure`, up to
/// [`BRANCHES_AT_ONCE`] branches at once (the small rounds of one fill the
/// other's idle threads). `initial` witnesses that hold among the
/// structure are kept as they are.
fn search(
    robot: &Robot,
    slice: &Slice,
    case: Case,
    options: &Options,
    structure: &Structure,
    initial: Initial,
    progress: &dyn Progress,
) -> Vec<Witnesses> {
    let branches = Branch::all(case);
    let psi_range = leg_length_range(robot);
    let rotations = slice.rotations();
    let search_branch = |b: usize, branch: Branch| {
        let setups: Vec<BranchSetup> = rotations
            .iter()
            .map(|r| BranchSetup::with_psi_range(robot, r.matrix(), branch, structure, psi_range))
            .collect();
        let geometric = initial.geometric;
        let initial = initial.witnesses.map(|w| &w[b]);
        match options.method {
            Method::MonteCarlo => {
                monte_carlo::monte_carlo_branch(&setups, slice, b, options, initial, progress)
            }
            Method::Fast | Method::Certified if planes::by_plane(&slice.grid) => {
                planes::fast_by_plane(&setups, slice, b, options, (initial, geometric), progress)
            }
            Method::Fast | Method::Certified => {
                let within = initial.map(|w| fast_state::Candidates {
                    geometric,
                    ..fast_state::Candidates::at(w, 0)
                });
                let candidates: Vec<fast_state::Candidates> = within.into_iter().collect();
                let start = fast_state::Start {
                    candidates: &candidates,
                    first: 0,
                    within,
                };
                fast::fast_branch(&setups[0], &slice.grid, b, options, &start, progress)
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
