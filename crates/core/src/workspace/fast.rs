//! The fast method (`docs/fast-method.md`): witness continuation over the
//! grid, a local search around the neighbours' witnesses where it fails,
//! and a stratified search matching Monte Carlo's budget there and at seed
//! nodes. Every round depends only on the previous one, so the result does
//! not depend on the thread count.

use rayon::prelude::*;

use super::fast_state::{
    DEFERRED, FRESH, FastState, MAX_SEARCHES, Start, VISITED, farther_anchors, found_neighbours,
    with_anchors,
};
use super::grid::{Axis, Grid};
use super::search::{Lattice, LocalSearch, equivalent_cells, exact_anchor_cached, fast_node};
use super::{Options, Progress};
use crate::feasibility::BranchSetup;
use crate::feasibility::kernel::FrameCache;
use crate::feasibility::{Witness, Witnesses};
use crate::random::{Stream, rng};

/// The fast method's lattice has this many times fewer cells than the
/// Monte-Carlo-equivalent count (each cell then draws more ψB candidates).
const LATTICE_COARSENING: f64 = 9.0;

/// Continuation rounds with fewer nodes than this run on one thread.
const SERIAL_ROUND: usize = 128;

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
    let run = Run {
        setup,
        grid,
        b,
        options,
        first: start.first,
        searches: Searches::new(setup, grid, options),
        progress,
    };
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
    let mut round = Round::Seeds;
    while !to_search.is_empty() || !adopted.is_empty() {
        let mut found = std::mem::take(&mut adopted);
        found.extend(run.expensive_round(&mut state, &to_search, round));
        let deferred = run.cheap_rounds(&mut state, found);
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
        round = match round {
            Round::Polish => Round::Polish,
            _ if to_search.is_empty() => {
                to_search = state.pockets(grid);
                Round::Polish
            }
            _ => Round::Later,
        };
    }
    let unvisited = state.flags.iter().filter(|&&f| f & VISITED == 0).count();
    progress.advance(unvisited as u64);
    state.witnesses
}

/// Which expensive round of [`fast_branch`] runs: the seeds' first, the
/// later ones, or (once nothing else is left) the polish and after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Round {
    Seeds,
    Later,
    Polish,
}

/// The searches of [`fast_branch`] at one node, by round and attempt.
struct Searches {
    /// A node's first full search: the local search, then the stratified
    /// search matched to Monte Carlo's budget.
    local: LocalSearch,
    /// At the seed nodes (the seed budget's stratified search).
    seed: LocalSearch,
    /// A node searched again because neighbours were found since: half
    /// the local budget, no stratified search.
    retry: LocalSearch,
    /// The polish of pockets: the full local budget, no stratified search.
    polish: LocalSearch,
}

impl Searches {
    fn new(setup: &BranchSetup, grid: &Grid, options: &Options) -> Searches {
        let robot = setup.robot();
        let spacing = grid.axes.iter().map(|a| a.spacing()).fold(0.0, f64::max);
        // Where the local search fails (and at seed nodes) the stratified
        // search matches Monte Carlo's budget: its expected number of
        // feasible candidates is at least that of the paper's n_t draws
        // (see `search::stratified_search` and the README).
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
        let seed = LocalSearch {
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
        Searches {
            local,
            seed,
            retry: LocalSearch {
                lattice: None,
                local_samples: options.local_samples / 2,
                ..local
            },
            polish: LocalSearch {
                lattice: None,
                ..local
            },
        }
    }

    /// The search at a node searched `searches` times before, in `round`.
    fn pick(&self, round: Round, searches: u8) -> &LocalSearch {
        match (round, searches) {
            (Round::Seeds, _) => &self.seed,
            (_, 0) => &self.local,
            (Round::Polish, _) => &self.polish,
            _ => &self.retry,
        }
    }
}

/// One [`fast_branch`] run: the branch's setup over the plane, its
/// options and searches.
struct Run<'a> {
    setup: &'a BranchSetup<'a>,
    grid: &'a Grid,
    b: usize,
    options: &'a Options,
    first: usize,
    searches: Searches,
    progress: &'a dyn Progress,
}

impl Run<'_> {
    /// The full search at the nodes `to_search` (in parallel): those whose
    /// neighbours' exact witnesses failed, once per new set of found
    /// neighbours. Returns the nodes found.
    fn expensive_round(
        &self,
        state: &mut FastState,
        to_search: &[usize],
        round: Round,
    ) -> Vec<usize> {
        let grid = self.grid;
        let results: Vec<Option<Witness>> = to_search
            .par_iter()
            .map(|&i| {
                let search = self.searches.pick(round, state.searches[i]);
                let problem = self.setup.node(&grid.position(i));
                let stream = Stream::Search {
                    branch: self.b,
                    attempt: state.searches[i],
                };
                let mut rng = rng(self.options.seed, self.first + i, stream);
                with_anchors(grid, &state.witnesses, i, |anchors| {
                    let farther = || farther_anchors(grid, &state.witnesses, i, anchors);
                    fast_node(&problem, anchors, farther, search, &mut rng)
                })
            })
            .collect();
        let mut found = Vec::new();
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
        self.progress.advance(first_visits);
        found
    }

    /// The cheap rounds: continuation from the nodes just `found`, testing
    /// only the neighbours' witnesses, until nothing new is found. A
    /// pending node tests only the witnesses found in the last round: it
    /// failed every older one of its neighbours' before (a witness is set
    /// once), so the first feasible one is the same. Returns the nodes
    /// deferred to the next expensive round.
    fn cheap_rounds(&self, state: &mut FastState, mut found: Vec<usize>) -> Vec<usize> {
        let grid = self.grid;
        let mut deferred = Vec::new();
        while !found.is_empty() {
            let pending = state.unresolved_neighbours(grid, &found);
            for &i in &found {
                state.set(i, FRESH);
            }
            let step = |cache: &mut FrameCache, &i: &usize| {
                let problem = self.setup.node(&grid.position(i));
                if problem.blocked() {
                    return None;
                }
                grid.find_map_neighbour(i, |n| {
                    if state.flags[n] & FRESH == 0 {
                        return None;
                    }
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
            for &i in &found {
                state.clear(i, FRESH);
            }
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
            self.progress.advance(first_visits);
        }
        deferred
    }
}
