//! Certifying a branch of a workspace (`--method certified`): every node the
//! fast method left unreachable is proved unreachable, found reachable (a
//! witness), or left undecided.
//!
//! Blocks first: a block of neighbouring unreachable nodes is certified at
//! once, foot B's position an interval box over it (a proof over the box
//! holds at every node inside), with a small budget; a block that is not
//! proved is halved, down to single nodes, which get the full budget and
//! the witness check.

use std::ops::Range;
use std::time::Instant;

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::{Options, ProofCounts};
use crate::certify::node::DecisionBox;
use crate::certify::node::IntervalNode;
use crate::certify::search::{CertifyOptions, Verdict, certify_from};
use crate::feasibility::BranchSetup;
use crate::feasibility::{Witness, Witnesses};
use crate::kinematics::{Branch, Case, Decision};
use crate::mechanism::leg_length_range;
use crate::progress::Progress;
use crate::robot::Robot;
use crate::structure::Structure;
use crate::workspace::Slice;
use crate::workspace::bitset::NodeSet;

/// Side (nodes) of the tiles the grid is cut into for the threads.
const TILE: usize = 16;

/// What certifying one branch found.
#[derive(Debug, Clone)]
pub struct BranchProof {
    /// Nodes neither proved unreachable nor found reachable.
    pub undecided: NodeSet,
    /// Nodes the fast method missed, with the witness the proof's search
    /// found (grid index, decision variables).
    pub found: Vec<(usize, Decision)>,
    /// Nodes proved unreachable.
    pub proved: usize,
    /// Decision boxes examined, over every block and node.
    pub boxes: u64,
    /// Total volume of the undecided leaves (deg²·cm in case 2, deg·cm in
    /// case 1), over every undecided node.
    pub undecided_volume: f64,
    /// Time the threads spent on this branch's proofs, summed (s).
    pub seconds: f64,
}

/// The outcome of one block or node.
#[derive(Default)]
struct Tally {
    undecided: Vec<usize>,
    found: Vec<(usize, Decision)>,
    proved: usize,
    boxes: u64,
    volume: f64,
}

impl Tally {
    fn join(mut self, other: Tally) -> Tally {
        self.undecided.extend(other.undecided);
        self.found.extend(other.found);
        self.proved += other.proved;
        self.boxes += other.boxes;
        self.volume += other.volume;
        self
    }
}

/// Certifies every node of every branch of `branches` without a witness
/// in its `witnesses`, against `structure`: the tiles of every branch and
/// layer go to the threads together (one branch's tiles alone leave a
/// thread idle behind the slowest), each tile's result independent of
/// the others.
pub(crate) fn certify_branches(
    robot: &Robot,
    slice: &Slice,
    structure: &Structure,
    branches: &[Branch],
    witnesses: &[Witnesses],
    options: &CertifyOptions,
    progress: &dyn Progress,
) -> Vec<BranchProof> {
    let grid = slice.grid;
    let psi_range = leg_length_range(robot);
    let jobs: Vec<(usize, Job)> = (0..branches.len())
        .flat_map(|b| (0..grid.layers).map(move |layer| (b, layer)))
        .map(|(b, layer)| {
            let rotation = *slice.layer_rotation(layer).matrix();
            let branch = branches[b];
            let setup = BranchSetup::with_psi_range(robot, &rotation, branch, structure, psi_range);
            let job = Job {
                robot,
                structure,
                slice,
                layer,
                rotation,
                branch,
                setup,
                witnesses: &witnesses[b],
                options,
                progress,
            };
            (b, job)
        })
        .collect();
    let tiles = tiles(grid.dims());
    let work: Vec<(usize, &Job, &[Range<usize>; 3])> = jobs
        .iter()
        .flat_map(|(b, job)| tiles.iter().map(move |t| (*b, job, t)))
        .collect();
    let tallies: Vec<(usize, Tally, f64)> = work
        .par_iter()
        .map(|&(b, job, tile)| {
            let start = Instant::now();
            let tally = job.block(tile.clone(), None);
            (b, tally, start.elapsed().as_secs_f64())
        })
        .collect();
    let mut totals: Vec<(Tally, f64)> = (0..branches.len())
        .map(|_| (Tally::default(), 0.0))
        .collect();
    for (b, tally, seconds) in tallies {
        let (total, time) = &mut totals[b];
        *total = std::mem::take(total).join(tally);
        *time += seconds;
    }
    totals
        .into_iter()
        .map(|(total, seconds)| branch_proof(grid.len(), total, seconds))
        .collect()
}

/// One branch's proof from the tallies of its tiles (`seconds`: their
/// work, summed over the threads).
fn branch_proof(nodes: usize, mut total: Tally, seconds: f64) -> BranchProof {
    let mut undecided = NodeSet::new(nodes);
    for i in &total.undecided {
        undecided.insert(*i);
    }
    total.found.sort_by_key(|f| f.0);
    BranchProof {
        undecided,
        found: total.found,
        proved: total.proved,
        boxes: total.boxes,
        undecided_volume: total.volume,
        seconds,
    }
}

/// The grid cut into tiles of [`TILE`] nodes along each free axis.
fn tiles(dims: [usize; 3]) -> Vec<[Range<usize>; 3]> {
    let cuts = |n: usize| -> Vec<Range<usize>> {
        (0..n.div_ceil(TILE))
            .map(|k| k * TILE..((k + 1) * TILE).min(n))
            .collect()
    };
    let (xs, ys, zs) = (cuts(dims[0]), cuts(dims[1]), cuts(dims[2]));
    let mut out = Vec::new();
    for z in &zs {
        for y in &ys {
            for x in &xs {
                out.push([x.clone(), y.clone(), z.clone()]);
            }
        }
    }
    out
}

/// One layer of one branch being certified.
struct Job<'a> {
    robot: &'a Robot,
    structure: &'a Structure,
    slice: &'a Slice,
    layer: usize,
    /// The layer's orientation R_k.
    rotation: Matrix3<f64>,
    branch: Branch,
    setup: BranchSetup<'a>,
    witnesses: &'a Witnesses,
    options: &'a CertifyOptions,
    progress: &'a dyn Progress,
}

impl Job<'_> {
    /// The grid indices of the block.
    fn indices(&self, block: &[Range<usize>; 3]) -> Vec<usize> {
        let grid = &self.slice.grid;
        let mut out = Vec::new();
        for z in block[2].clone() {
            for y in block[1].clone() {
                for x in block[0].clone() {
                    out.push(grid.index_in([x, y, z], self.layer));
                }
            }
        }
        out
    }

    /// Certifies the unreachable nodes of a block: at once when they all
    /// are, by halves otherwise or when the block proof fails. `start`:
    /// the boxes a larger block holding this one left open (`None`: the
    /// whole domain); a proof over the larger block holds here, so the
    /// search goes on from them.
    fn block(&self, block: [Range<usize>; 3], start: Option<&[DecisionBox]>) -> Tally {
        let nodes = self.indices(&block);
        let open: Vec<usize> = nodes
            .iter()
            .copied()
            .filter(|&i| !self.witnesses.contains(i))
            .collect();
        if open.is_empty() {
            return Tally::default();
        }
        if nodes.len() == 1 {
            return self.node(nodes[0], start);
        }
        let mut tally = Tally::default();
        let mut left = None;
        if open.len() == nodes.len() {
            let grid = &self.slice.grid;
            let (a, b) = (
                grid.position(nodes[0]),
                grid.position(nodes[nodes.len() - 1]),
            );
            let lo = a.inf(&b);
            let hi = a.sup(&b);
            let problem = self.interval_node([&lo, &hi]);
            // Decision boxes narrower than the block (1° of an angle moves
            // a leg's end by about 1 cm) gain nothing from the block: its
            // positions' spread dominates their enclosures.
            let spread = (hi - lo).max();
            let options = CertifyOptions {
                max_boxes: self.options.block_budget(nodes.len()),
                min_width: self.options.min_width.max(spread),
                ..*self.options
            };
            let from = start.map_or_else(|| vec![problem.domain()], <[DecisionBox]>::to_vec);
            let search = certify_from(&problem, None, &options, false, from);
            match search.verdict {
                Verdict::Unreachable { boxes } => {
                    self.advance(nodes.len());
                    return Tally {
                        proved: nodes.len(),
                        boxes: boxes as u64,
                        ..Tally::default()
                    };
                }
                Verdict::Undecided { boxes, .. } => {
                    tally.boxes += boxes as u64;
                    left = Some(search.open);
                }
                Verdict::Reachable(_) => {}
            }
        }
        let start = left.as_deref().or(start);
        let (first, second) = halves(block);
        tally
            .join(self.block(first, start))
            .join(self.block(second, start))
    }

    /// Certifies one node with the full budget and the witness check, from
    /// `start` (see [`Job::block`]).
    fn node(&self, i: usize, start: Option<&[DecisionBox]>) -> Tally {
        let position = self.slice.grid.position(i);
        let problem = self.interval_node([&position, &position]);
        let point = self.setup.node(&position);
        // A long inherited list would eat the node's budget before its own
        // search starts: then from the whole domain.
        let from = match start {
            Some(open) if open.len() <= self.options.max_boxes / 4 => open.to_vec(),
            _ => vec![problem.domain()],
        };
        let search = certify_from(&problem, Some(&point), self.options, false, from);
        self.advance(1);
        match search.verdict {
            Verdict::Unreachable { boxes } => Tally {
                proved: 1,
                boxes: boxes as u64,
                ..Tally::default()
            },
            Verdict::Reachable(dv) => Tally {
                found: vec![(i, dv)],
                ..Tally::default()
            },
            Verdict::Undecided { boxes, volume, .. } => Tally {
                undecided: vec![i],
                boxes: boxes as u64,
                volume,
                ..Tally::default()
            },
        }
    }

    fn interval_node(&self, corners: [&Vector3<f64>; 2]) -> IntervalNode<'_> {
        IntervalNode::block(
            self.robot,
            self.structure,
            &self.rotation,
            corners,
            self.branch,
        )
        .among(self.setup.beams_near_block(corners))
    }

    fn advance(&self, n: usize) {
        self.progress.advance(n as u64);
    }
}

/// The block halved across its longest range.
fn halves(block: [Range<usize>; 3]) -> ([Range<usize>; 3], [Range<usize>; 3]) {
    let k = (0..3)
        .max_by_key(|&k| block[k].len())
        .expect("three ranges");
    let r = block[k].clone();
    let mid = r.start + r.len() / 2;
    let (mut a, mut b) = (block.clone(), block);
    a[k] = r.start..mid;
    b[k] = mid..r.end;
    (a, b)
}

/// The certified method's second stage: every node of every branch without
/// a witness is proved unreachable, found reachable (its witness added) or
/// left undecided, against `structure`.
#[allow(clippy::type_complexity)]
pub(super) fn certify_all(
    robot: &Robot,
    slice: &Slice,
    case: Case,
    options: &Options,
    structure: &Structure,
    mut witnesses: Vec<Witnesses>,
    progress: &dyn Progress,
) -> (Vec<Witnesses>, Vec<Option<(NodeSet, ProofCounts)>>) {
    let branches = Branch::all(case);
    let open: usize = witnesses
        .iter()
        .map(|w| (0..w.len()).filter(|&i| !w.contains(i)).count())
        .sum();
    progress.start("certifying", open as u64);
    let proved = certify_branches(
        robot,
        slice,
        structure,
        branches,
        &witnesses,
        &options.certify,
        progress,
    );
    let mut proofs = Vec::new();
    for (b, proof) in proved.into_iter().enumerate() {
        for (i, dv) in &proof.found {
            witnesses[b].set(*i, Witness::new(dv));
        }
        let counts = ProofCounts {
            unreachable: proof.proved,
            undecided: proof.undecided.count(),
            found: proof.found.len(),
            boxes: proof.boxes,
            undecided_volume: proof.undecided_volume,
            time_s: proof.seconds,
        };
        proofs.push(Some((proof.undecided, counts)));
    }
    progress.finish();
    (witnesses, proofs)
}
