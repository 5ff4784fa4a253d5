//! The fast method (`docs/fast-method.md`): witness continuation over the
//! grid, a local search around the neighbours' witnesses where it fails,
//! and a stratified search matching Monte Carlo's budget there and at seed
//! nodes. Every round depends only on the previous one, so the result does
//! not depend on the thread count.

use nalgebra::Matrix3;
use rayon::prelude::*;

use super::bitset::NodeSet;
use super::grid::{Axis, Grid};
use super::search::{Lattice, LocalSearch, equivalent_cells, exact_anchor_cached, fast_node};
use super::{Options, Progress};
use crate::feasibility::kernel::{BranchSetup, FrameCache};
use crate::feasibility::{Witness, Witnesses};
use crate::kinematics::Decision;
use crate::random::{Stream, rng};

/// The fast method's lattice has this many times fewer cells than the
/// Monte-Carlo-equivalent count (each cell then draws more ψB candidates).
const LATTICE_COARSENING: f64 = 9.0;

/// Continuation rounds with fewer nodes than this run on one thread.
const SERIAL_ROUND: usize = 128;

/// Grid steps within which the fast method gathers distinct witnesses as
/// extra anchors at a node whose neighbours' witnesses fail.
const ANCHOR_RADIUS: usize = 3;

/// Full searches at a node before the fast method gives up on it: the first
/// with the stratified search, later ones (after new neighbours were found)
/// local only.
const MAX_SEARCHES: u8 = 2;

/// The seed nodes: a lattice every `spacing` cm along each free axis (the
/// last node of each axis too).
fn seed_nodes(grid: &Grid, spacing: f64) -> Vec<usize> {
    let picks = |axis: &Axis| -> Vec<usize> {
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

/// The fast method over every node of a plane (or line) `grid` of one
/// orientation for the branch of index `b` (`setup`: the branch at that
/// orientation; see `docs/fast-method.md`): seeds, continuation rounds and
/// expensive rounds until nothing new is found. Volumes and stacks are
/// searched plane by plane (`workspace::planes`). At each node the first of
/// the `initial` candidate witnesses that is feasible there is found from
/// the start, and the continuation begins from them; nodes outside
/// `start.within` are neither searched nor reached. Node `i` draws its
/// random numbers as node `start.first + i` of the whole grid.
pub(crate) fn fast_branch(
    setup: &BranchSetup,
    grid: &Grid,
    b: usize,
    options: &Options,
    start: &Start,
    progress: &dyn Progress,
) -> Witnesses {
    debug_assert!(grid.layers == 1 && grid.dimension() <= 2, "a plane");
    let robot = setup.robot();
    let spacing = grid.axes.iter().map(|a| a.spacing()).fold(0.0, f64::max);
    // Where the local search fails (and at seed nodes) the stratified search
    // matches Monte Carlo's budget: its expected number of feasible
    // candidates is at least that of the paper's n_t draws (see
    // `search::stratified_search` and the README).
    let parallel = setup.is_parallel();
    let equivalent = equivalent_cells(options.samples, robot.phi_max(), parallel);
    let lattice =
        |equivalent: f64| Lattice::new(equivalent / LATTICE_COARSENING, equivalent, parallel);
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
    let first = start.first;
    let mut state = FastState::new(grid.len());
    if let Some(within) = &start.within {
        state.exclude_outside(within);
    }
    let mut adopted = if start.candidates.is_empty() {
        Vec::new()
    } else {
        state.adopt(setup, grid, start.candidates, progress)
    };
    let mut to_search: Vec<usize> = seed_nodes(grid, options.seed_spacing)
        .into_iter()
        .filter(|&i| state.open(i))
        .collect();
    let mut first_round = true;
    let mut polished = false;
    while !to_search.is_empty() || !adopted.is_empty() {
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
                let stream = Stream::Search {
                    branch: b,
                    attempt: state.searches[i],
                };
                let mut rng = rng(options.seed, first + i, stream);
                with_anchors(grid, &state.witnesses, i, |anchors| {
                    let farther = || farther_anchors(grid, &state.witnesses, i, anchors);
                    fast_node(&problem, anchors, farther, search, &mut rng)
                })
            })
            .collect();
        first_round = false;
        let mut found = std::mem::take(&mut adopted);
        let mut first_visits = 0;
        for (&i, w) in to_search.iter().zip(results) {
            state.searches[i] = state.searches[i].saturating_add(1);
            state.anchors_at_search[i] = found_neighbours(grid, &state.witnesses, i);
            first_visits += u64::from(state.visit(i));
            if let Some(w) = w {
                state.witnesses.set(i, w);
                found.push(i);
            }
        }
        progress.advance(first_visits);
        // Cheap rounds: continuation from the nodes just found, testing only
        // the neighbours' witnesses, until nothing new is found.
        let mut deferred = Vec::new();
        while !found.is_empty() {
            let pending = state.unresolved_neighbours(grid, &found);
            let step = |cache: &mut FrameCache, &i: &usize| {
                let problem = setup.node(&grid.position(i));
                if problem.blocked() {
                    return None;
                }
                grid.find_map_neighbour(i, |n| {
                    let anchor = state.witnesses.get(n)?.decision();
                    exact_anchor_cached(&problem, &anchor, cache)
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
                        state.witnesses.set(i, w);
                        found.push(i);
                    }
                    None if state.set(i, DEFERRED) => deferred.push(i),
                    None => {}
                }
            }
            progress.advance(first_visits);
        }
        // The next expensive round: deferred nodes still unresolved, with
        // more found neighbours than at their last search.
        to_search = deferred
            .into_iter()
            .filter(|&i| {
                state.clear(i, DEFERRED);
                !state.witnesses.contains(i)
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
                    if !state.open(i) || state.searches[i] >= MAX_SEARCHES {
                        return false;
                    }
                    let mut faces = 0;
                    grid.for_each_neighbour(i, true, |n| {
                        faces += u8::from(state.witnesses.contains(n))
                    });
                    faces >= 2
                })
                .collect();
        }
    }
    let unvisited = state.flags.iter().filter(|&&f| f & VISITED == 0).count();
    progress.advance(unvisited as u64);
    state.witnesses
}

/// Witnesses offered to the nodes of a plane before its search: node i of
/// the plane is offered `witnesses`' witness of node `start + i`, carried
/// from one orientation of foot B to another (`turn`: ᴬR_B before, after;
/// [`Decision::carried`]) or as it is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidates<'a> {
    pub witnesses: &'a Witnesses,
    pub start: usize,
    pub turn: Option<(Matrix3<f64>, Matrix3<f64>)>,
}

impl<'a> Candidates<'a> {
    /// The witnesses of `witnesses` from node `start` on, as they are.
    pub fn at(witnesses: &'a Witnesses, start: usize) -> Self {
        Candidates {
            witnesses,
            start,
            turn: None,
        }
    }

    /// The candidate for node `i` of the plane, if any. `last` holds the
    /// last witness carried and what it became: witnesses are copied from
    /// node to node, so neighbouring nodes often carry the same one.
    #[inline]
    fn get(&self, i: usize, last: &mut Option<(Witness, Witness)>) -> Option<Witness> {
        let w = self.witnesses.get(self.start + i)?;
        let Some((from, to)) = &self.turn else {
            return Some(w);
        };
        match *last {
            Some((before, after)) if before == w => Some(after),
            _ => {
                let after = Witness::new(&w.decision().carried(from, to));
                *last = Some((w, after));
                Some(after)
            }
        }
    }
}

/// Where the fast method over one plane starts from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Start<'a> {
    /// Offered at each node before the search, in this order; the first
    /// feasible there is taken.
    pub candidates: &'a [Candidates<'a>],
    /// Index in the whole grid of the plane's node 0: node `i` of the
    /// plane draws its random numbers as node `first + i`.
    pub first: usize,
    /// When set, only the nodes where these witnesses have one are searched
    /// (the robot alone's, for the search with a structure: a node the
    /// robot alone cannot reach, it cannot reach among obstacles either).
    pub within: Option<Candidates<'a>>,
}

/// The fast method's bookkeeping over one branch's grid: a witness and
/// three bytes a node.
struct FastState {
    witnesses: Witnesses,
    /// Full searches run at each node.
    searches: Vec<u8>,
    /// Found neighbours at a node's last full search.
    anchors_at_search: Vec<u8>,
    /// [`VISITED`], [`DEFERRED`], [`QUEUED`] and [`OUTSIDE`] bits per node.
    flags: Vec<u8>,
}

/// The node was tested at all (for the progress bar).
const VISITED: u8 = 1;
/// The node waits for the next expensive round.
const DEFERRED: u8 = 2;
/// Scratch mark of [`FastState::unresolved_neighbours`].
const QUEUED: u8 = 4;
/// The node is outside [`Start::within`]: never searched nor reached.
const OUTSIDE: u8 = 8;

impl FastState {
    fn new(len: usize) -> Self {
        FastState {
            witnesses: Witnesses::new(len),
            searches: vec![0; len],
            anchors_at_search: vec![0; len],
            flags: vec![0; len],
        }
    }

    /// Marks the nodes where `within` has no witness [`OUTSIDE`].
    fn exclude_outside(&mut self, within: &Candidates) {
        for (i, flags) in self.flags.iter_mut().enumerate() {
            if !within.witnesses.contains(within.start + i) {
                *flags |= OUTSIDE;
            }
        }
    }

    /// Whether node `i` may still be found: no witness yet and not
    /// [`OUTSIDE`].
    #[inline]
    fn open(&self, i: usize) -> bool {
        self.flags[i] & OUTSIDE == 0 && !self.witnesses.contains(i)
    }

    /// Takes at each node the first of the `initial` candidate witnesses
    /// that is feasible there (checked in parallel); returns those of the
    /// taken nodes that have a neighbour not taken: where the continuation
    /// goes on from.
    fn adopt(
        &mut self,
        setup: &BranchSetup,
        grid: &Grid,
        initial: &[Candidates],
        progress: &dyn Progress,
    ) -> Vec<usize> {
        // Witnesses are copied from node to node: consecutive nodes often
        // test the same decision, whose angle frame the cache keeps.
        // Per thread: the angle frames' cache and each candidate list's last
        // carried witness.
        type Scratch = (FrameCache, Vec<Option<(Witness, Witness)>>);
        let first_feasible = |(cache, last): &mut Scratch, i: usize| {
            if self.flags[i] & OUTSIDE != 0 {
                return None;
            }
            let candidates = initial.iter().zip(last.iter_mut());
            let mut candidates = candidates.filter_map(|(w, last)| w.get(i, last)).peekable();
            candidates.peek()?;
            let problem = setup.node(&grid.position(i));
            candidates.find(|w| problem.feasible_cached(&w.decision(), cache))
        };
        let scratch = || (FrameCache::default(), vec![None; initial.len()]);
        let taken: Vec<Option<Witness>> = (0..grid.len())
            .into_par_iter()
            .map_init(scratch, first_feasible)
            .collect();
        let kept = NodeSet::from_fn_par(grid.len(), |i| taken[i].is_some());
        for i in kept.iter() {
            self.witnesses.set(i, taken[i].expect("kept"));
            self.visit(i);
        }
        progress.advance(kept.count() as u64);
        kept.iter()
            .filter(|&i| {
                let mut open = false;
                grid.for_each_neighbour(i, false, |n| open |= !kept.contains(n));
                open
            })
            .collect()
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
                if self.open(n) && self.flags[n] & QUEUED == 0 {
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

/// Calls `f` with the witnesses of node `i`'s found neighbours (at most 8
/// in a plane; room for 26, kept on the stack).
fn with_anchors<T>(
    grid: &Grid,
    witnesses: &Witnesses,
    i: usize,
    f: impl FnOnce(&[Decision]) -> T,
) -> T {
    // Filler: only the first `count` entries are read.
    let unused = Decision {
        phi1_b: 0.0,
        psi_b: 0.0,
        alpha_b: 0.0,
    };
    let mut buffer = [unused; 26];
    let mut count = 0;
    grid.for_each_neighbour(i, false, |n| {
        if let Some(w) = witnesses.get(n) {
            buffer[count] = w.decision();
            count += 1;
        }
    });
    f(&buffer[..count])
}

/// Number of found neighbours of node `i`.
fn found_neighbours(grid: &Grid, witnesses: &Witnesses, i: usize) -> u8 {
    let mut count = 0u8;
    grid.for_each_neighbour(i, false, |n| count += u8::from(witnesses.contains(n)));
    count
}

/// The distinct witnesses within [`ANCHOR_RADIUS`] steps of node `i` that
/// are not among its neighbours' `anchors`.
fn farther_anchors(
    grid: &Grid,
    witnesses: &Witnesses,
    i: usize,
    anchors: &[Decision],
) -> Vec<Decision> {
    let mut far: Vec<Decision> = Vec::new();
    grid.for_each_within(i, ANCHOR_RADIUS, |n| {
        if let Some(dv) = witnesses.get(n).map(|w| w.decision())
            && !far.contains(&dv)
            && !anchors.contains(&dv)
        {
            far.push(dv);
        }
    });
    far
}
