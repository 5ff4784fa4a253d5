//! The fast method's bookkeeping over one plane (`fast.rs`): where it
//! starts from (the candidate witnesses offered to each node, the nodes
//! searched at all), a witness and three bytes a node, and the found
//! neighbours whose witnesses a search starts from.

use nalgebra::Matrix3;
use rayon::prelude::*;

use super::Progress;
use super::bitset::NodeSet;
use super::grid::Grid;
use crate::feasibility::BranchSetup;
use crate::feasibility::kernel::FrameCache;
use crate::feasibility::{Witness, Witnesses};
use crate::kinematics::Decision;

/// Grid steps within which the fast method gathers distinct witnesses as
/// extra anchors at a node whose neighbours' witnesses fail.
const ANCHOR_RADIUS: usize = 3;

/// Full searches at a node before the fast method gives up on it: the first
/// with the stratified search, later ones (after new neighbours were found)
/// local only.
pub(super) const MAX_SEARCHES: u8 = 2;

/// Witnesses offered to the nodes of a plane before its search: node i of
/// the plane is offered `witnesses`' witness of node `start + i`, carried
/// from one orientation of foot B to another (`turn`: ᴬR_B before, after;
/// [`Decision::carried`]) or as it is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidates<'a> {
    pub witnesses: &'a Witnesses,
    pub start: usize,
    pub turn: Option<(Matrix3<f64>, Matrix3<f64>)>,
    /// Whether each witness is known feasible at its node but for statics
    /// (the same structure's without gravity): only the limits and statics
    /// are tested.
    pub geometric: bool,
}

impl<'a> Candidates<'a> {
    /// The witnesses of `witnesses` from node `start` on, as they are.
    pub(crate) fn at(witnesses: &'a Witnesses, start: usize) -> Self {
        Candidates {
            witnesses,
            start,
            turn: None,
            geometric: false,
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
    /// robot alone cannot reach, it cannot reach among obstacles either;
    /// the same structure's without gravity, for the search with it).
    pub within: Option<Candidates<'a>>,
}

/// The fast method's bookkeeping over one branch's grid: a witness and
/// three bytes a node.
pub(super) struct FastState {
    pub(super) witnesses: Witnesses,
    /// Full searches run at each node.
    pub(super) searches: Vec<u8>,
    /// Found neighbours at a node's last full search.
    pub(super) anchors_at_search: Vec<u8>,
    /// [`VISITED`], [`DEFERRED`], [`QUEUED`], [`OUTSIDE`] and [`FRESH`] bits
    /// per node.
    pub(super) flags: Vec<u8>,
}

/// The node was tested at all (for the progress bar).
pub(super) const VISITED: u8 = 1;
/// The node waits for the next expensive round.
pub(super) const DEFERRED: u8 = 2;
/// Scratch mark of [`FastState::unresolved_neighbours`].
pub(super) const QUEUED: u8 = 4;
/// The node is outside [`Start::within`]: never searched nor reached.
pub(super) const OUTSIDE: u8 = 8;
/// The node's witness was found in the last round (a cheap round tests
/// only these at its pending nodes).
pub(super) const FRESH: u8 = 16;

impl FastState {
    pub(super) fn new(len: usize) -> Self {
        FastState {
            witnesses: Witnesses::new(len),
            searches: vec![0; len],
            anchors_at_search: vec![0; len],
            flags: vec![0; len],
        }
    }

    /// Marks the nodes where `within` has no witness [`OUTSIDE`].
    pub(super) fn exclude_outside(&mut self, within: &Candidates) {
        for (i, flags) in self.flags.iter_mut().enumerate() {
            if !within.witnesses.contains(within.start + i) {
                *flags |= OUTSIDE;
            }
        }
    }

    /// Whether node `i` may still be found: no witness yet and not
    /// [`OUTSIDE`].
    #[inline]
    pub(super) fn open(&self, i: usize) -> bool {
        self.flags[i] & OUTSIDE == 0 && !self.witnesses.contains(i)
    }

    /// Takes at each node the first of the `initial` candidate witnesses
    /// that is feasible there (checked in parallel); returns those of the
    /// taken nodes that have a neighbour not taken: where the continuation
    /// goes on from.
    pub(super) fn adopt(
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
            let mut problem = None;
            for (c, last) in initial.iter().zip(last.iter_mut()) {
                let Some(w) = c.get(i, last) else {
                    continue;
                };
                let problem = problem.get_or_insert_with(|| setup.node(&grid.position(i)));
                let dv = w.decision();
                let holds = if c.geometric {
                    problem.holds_cached(&dv, cache)
                } else {
                    problem.feasible_cached(&dv, cache)
                };
                if holds {
                    return Some(w);
                }
            }
            None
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

    /// The polish's nodes: unresolved nodes searched fewer than
    /// [`MAX_SEARCHES`] times with at least two found face neighbours,
    /// pockets of the found set.
    pub(super) fn pockets(&self, grid: &Grid) -> Vec<usize> {
        (0..grid.len())
            .filter(|&i| {
                if !self.open(i) || self.searches[i] >= MAX_SEARCHES {
                    return false;
                }
                let mut faces = 0;
                grid.for_each_neighbour(i, true, |n| faces += u8::from(self.witnesses.contains(n)));
                faces >= 2
            })
            .collect()
    }

    /// Sets `bit` of node `i`; true when it was not set.
    pub(super) fn set(&mut self, i: usize, bit: u8) -> bool {
        let was = self.flags[i] & bit != 0;
        self.flags[i] |= bit;
        !was
    }

    pub(super) fn clear(&mut self, i: usize, bit: u8) {
        self.flags[i] &= !bit;
    }

    /// Marks node `i` visited; true the first time.
    pub(super) fn visit(&mut self, i: usize) -> bool {
        self.set(i, VISITED)
    }

    /// The unresolved neighbours of `nodes`, each once (the order within a
    /// round does not change any result).
    pub(super) fn unresolved_neighbours(&mut self, grid: &Grid, nodes: &[usize]) -> Vec<usize> {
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
pub(super) fn with_anchors<T>(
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
pub(super) fn found_neighbours(grid: &Grid, witnesses: &Witnesses, i: usize) -> u8 {
    let mut count = 0u8;
    grid.for_each_neighbour(i, false, |n| count += u8::from(witnesses.contains(n)));
    count
}

/// The distinct witnesses within [`ANCHOR_RADIUS`] steps of node `i` that
/// are not among its neighbours' `anchors`.
pub(super) fn farther_anchors(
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
