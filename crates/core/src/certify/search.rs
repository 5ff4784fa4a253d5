//! Branch and prune over the decision domain of one (node, branch)
//! (`docs/certified.md`, "Branch and prune").

use super::interval::Iv;
use crate::certify::node::{DecisionBox, IntervalNode, Violation};
use crate::feasibility::Witness;
use crate::feasibility::kernel::NodeProblem;
use crate::kinematics::Decision;

/// Budgets of the proof of one (node, branch).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct CertifyOptions {
    /// Boxes narrower than this in every dimension (degrees for the angles,
    /// cm for ψB) are not bisected further: left undecided.
    pub min_width: f64,
    /// Boxes examined at most per (node, branch); the rest are left
    /// undecided.
    pub max_boxes: usize,
    /// Boxes examined at most for a block of nodes at once, before it is
    /// halved: the largest blocks' budget (`CertifyOptions::block_budget`).
    pub block_boxes: usize,
}

/// Boxes a block of nodes may examine per node it holds (within the
/// bounds of [`CertifyOptions::block_budget`]).
pub const BLOCK_BOXES_PER_NODE: usize = 64;

impl Default for CertifyOptions {
    /// 0.01° / 0.01 cm, 2 000 boxes a node, at most 500 a block.
    fn default() -> Self {
        CertifyOptions {
            min_width: 0.01,
            max_boxes: 2_000,
            block_boxes: 500,
        }
    }
}

impl CertifyOptions {
    /// The budget of a block of `nodes` nodes: `BLOCK_BOXES_PER_NODE` (64) a
    /// node, at least a quarter of [`CertifyOptions::block_boxes`] and at
    /// most all of it. A proof over a block stands for as many node proofs
    /// as it holds nodes, so a larger block may spend more before it is
    /// halved; a small one gives up sooner, since its halves' proofs cost
    /// little more.
    pub(crate) fn block_budget(&self, nodes: usize) -> usize {
        let floor = self.block_boxes / 4;
        (BLOCK_BOXES_PER_NODE * nodes).clamp(floor, self.block_boxes)
    }

    /// Checks the limits: a positive, finite width and non-zero budgets;
    /// the error names the option.
    pub(crate) fn validate(&self) -> crate::error::Result<()> {
        use crate::error::Error;
        if !(self.min_width.is_finite() && self.min_width > 0.0) {
            return Err(Error::invalid(
                "certify_width",
                format!("{} must be a positive width (degrees / cm)", self.min_width),
            ));
        }
        if self.max_boxes == 0 || self.block_boxes == 0 {
            return Err(Error::invalid(
                "certify_boxes",
                "0: every proof needs at least one box",
            ));
        }
        Ok(())
    }
}

/// How the proof of one (node, branch) ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Verdict {
    /// A box's midpoint passed the kernel: a witness.
    Reachable(Decision),
    /// Every leaf box violates a constraint: R_σ is empty.
    Unreachable {
        /// Boxes examined.
        boxes: usize,
    },
    /// Some boxes reached the width limit (or the budget ran out) with no
    /// constraint certainly violated and no witness at their midpoints;
    /// or, under gravity, a box's midpoint failed statics alone (such a box
    /// is never discarded: the search stops there).
    Undecided {
        /// Boxes examined.
        boxes: usize,
        /// Boxes left open: at the width limit, or not examined when the
        /// budget ran out.
        leaves: usize,
        /// Their total volume (deg·cm in case 1, deg²·cm in case 2).
        volume: f64,
    },
}

/// The leaves of a proof: every box where a constraint fails, with it
/// (kept only when asked for, for re-checking).
pub type Certificate = Vec<(DecisionBox, Violation)>;

/// The decision variables at the middle of a box: αB is the one the
/// orientation fixes in case 1 (`fixed_alpha_b`), φ1B + φ2B at the
/// middle in case 2.
pub(crate) fn midpoint(b: &DecisionBox, fixed_alpha_b: Option<f64>) -> Decision {
    let phi1_b = b.phi1_b.mid();
    Decision {
        phi1_b,
        psi_b: b.psi_b.mid(),
        alpha_b: fixed_alpha_b.unwrap_or(phi1_b + b.phi2_b.mid()),
    }
}

/// Proves R_σ empty at a node (or over a block of nodes), or finds a
/// witness, or leaves it undecided: boxes where a constraint certainly
/// fails are discarded, ψB is narrowed to leg B's length range, a box whose
/// midpoint (or, at the width limit, a lattice point) the kernel (`point`,
/// single nodes only) accepts ends the search, the others are bisected across their widest dimension (degrees
/// vs cm) down to `options.min_width`. With `keep`, the discarded leaves
/// are returned, the slabs the narrowing removed among them.
pub(crate) fn certify(
    node: &IntervalNode,
    point: Option<&NodeProblem>,
    options: &CertifyOptions,
    keep: bool,
) -> (Verdict, Certificate) {
    let search = certify_from(node, point, options, keep, vec![node.domain()]);
    (search.verdict, search.leaves)
}

/// What a search left: its verdict, its certificate (with `keep`), and the
/// boxes it did not settle (undecided leaves and, when the budget ran out,
/// the boxes not yet examined).
pub(crate) struct Search {
    /// How it ended.
    pub verdict: Verdict,
    /// The discarded leaves, with `keep`.
    pub leaves: Certificate,
    /// The boxes still open: every posture of R_σ lies in one of them.
    pub open: Vec<DecisionBox>,
}

/// [`certify`] from the boxes `start` instead of the whole domain: they must
/// cover every decision point not already proved infeasible for this node
/// (e.g. the open boxes of a block of nodes holding it, since a proof over
/// a block holds at each of its nodes). Stops when the budget runs out, or
/// under gravity at a box that cannot be proved ([`Probe::Unprovable`]),
/// returning the boxes not examined among the open ones.
pub(crate) fn certify_from(
    node: &IntervalNode,
    point: Option<&NodeProblem>,
    options: &CertifyOptions,
    keep: bool,
    start: Vec<DecisionBox>,
) -> Search {
    let parallel = node.is_parallel();
    let mut leaves = Vec::new();
    if let Some(v) = node.node_violation() {
        if keep {
            leaves.push((node.domain(), v));
        }
        return Search {
            verdict: Verdict::Unreachable { boxes: 1 },
            leaves,
            open: Vec::new(),
        };
    }
    let mut stack = start;
    let mut open = Vec::new();
    let (mut boxes, mut volume) = (0usize, 0.0);
    while let Some(b) = stack.pop() {
        if boxes >= options.max_boxes {
            stack.push(b);
            break;
        }
        boxes += 1;
        let Some(b) = pruned(node, b, keep, &mut leaves) else {
            continue;
        };
        let (k, widest) = widest(&b.scaled_widths(parallel));
        let at_limit = widest <= options.min_width;
        match point.map(|point| probe(&b, parallel, point, at_limit)) {
            Some(Probe::Witness(dv)) => {
                return Search {
                    verdict: Verdict::Reachable(dv),
                    leaves,
                    open: Vec::new(),
                };
            }
            Some(Probe::Unprovable) => {
                stack.push(b);
                break;
            }
            Some(Probe::Open) | None => {}
        }
        if at_limit {
            volume += b.volume(parallel);
            open.push(b);
            continue;
        }
        let (lo, hi) = b.bisect(k);
        stack.push(hi);
        stack.push(lo);
    }
    volume += stack.iter().map(|b| b.volume(parallel)).sum::<f64>();
    open.extend(stack);
    let verdict = if open.is_empty() {
        Verdict::Unreachable { boxes }
    } else {
        Verdict::Undecided {
            boxes,
            leaves: open.len(),
            volume,
        }
    };
    Search {
        verdict,
        leaves,
        open,
    }
}

/// `b` narrowed by the pruning, or `None` when a constraint certainly
/// fails on it; with `keep`, what the pruning discarded goes to `leaves`.
fn pruned(
    node: &IntervalNode,
    b: DecisionBox,
    keep: bool,
    leaves: &mut Certificate,
) -> Option<DecisionBox> {
    match node.prune(&b) {
        Err(v) => {
            if keep {
                leaves.push((b, v));
            }
            None
        }
        Ok(narrowed) => {
            if keep {
                leaves.extend(removed_slabs(&b, &narrowed).map(|s| (s, Violation::LegB)));
            }
            Some(narrowed)
        }
    }
}

/// The parts of `b` below and above `narrowed`'s ψB (empty parts left
/// out). Each shares one face with `narrowed`: leg B's length is violated
/// on the part except on that face, which `narrowed` covers.
fn removed_slabs(b: &DecisionBox, narrowed: &DecisionBox) -> impl Iterator<Item = DecisionBox> {
    let below = (narrowed.psi_b.lo > b.psi_b.lo).then(|| DecisionBox {
        psi_b: Iv::new(b.psi_b.lo, narrowed.psi_b.lo),
        ..*b
    });
    let above = (narrowed.psi_b.hi < b.psi_b.hi).then(|| DecisionBox {
        psi_b: Iv::new(narrowed.psi_b.hi, b.psi_b.hi),
        ..*b
    });
    below.into_iter().chain(above)
}

/// Branch and prune at one pose of foot B on one branch, against
/// `structure`: the proof that R_σ is empty there, or a witness, or
/// undecided (with the leaves of the proof when `keep`).
pub(crate) fn certify_pose(
    robot: &crate::robot::Robot,
    structure: &crate::structure::Structure,
    pose: &crate::kinematics::Pose,
    branch: crate::kinematics::Branch,
    options: &CertifyOptions,
    keep: bool,
) -> (Verdict, Certificate) {
    let rotation = pose.rotation.matrix();
    let position = pose.translation.vector;
    let setup = crate::feasibility::BranchSetup::new(robot, rotation, branch, structure);
    let point = setup.node(&position);
    let node = IntervalNode::new(robot, structure, rotation, &position, branch)
        .among(setup.beams_near_block([&position, &position]));
    certify(&node, Some(&point), options, keep)
}

/// The widest dimension of a box and its width (in the bisection's scale).
fn widest(w: &[f64; 3]) -> (usize, f64) {
    w.iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("three widths")
}

/// What the kernel says of a box the pruning kept.
enum Probe {
    /// A posture in it, as it will be stored (f32) and checked as stored,
    /// passes every constraint: its midpoint, or for a box at the width
    /// limit a point of a lattice of it ([`probe_leaf`]).
    Witness(Decision),
    /// Under gravity, its midpoint passes every constraint but statics:
    /// the pruning knows the geometry alone, so the box can never be
    /// discarded and no proof exists. The search stops undecided rather
    /// than spend its budget looking for a posture that holds, which the
    /// sampled tests look for already.
    Unprovable,
    /// Neither: bisect it.
    Open,
}

/// The [`Probe`] of box `b`: the midpoint's geometry tested once, then
/// (under gravity) its statics alone.
fn probe(b: &DecisionBox, parallel: bool, point: &NodeProblem, at_limit: bool) -> Probe {
    let mid = Witness::new(&midpoint(b, point.fixed_alpha_b())).decision();
    let geometric = point.feasible_geometrically(&mid);
    if geometric && (!point.under_gravity() || point.holds(&mid)) {
        return Probe::Witness(mid);
    }
    if let Some(dv) = at_limit.then(|| probe_leaf(b, parallel, point)).flatten() {
        return Probe::Witness(dv);
    }
    // Past the witness test a geometric midpoint failed statics.
    if geometric {
        Probe::Unprovable
    } else {
        Probe::Open
    }
}

/// Points of a leaf left at the width limit on a regular 4×4×4 lattice (its
/// midpoint was tried already): a witness in a sliver the midpoints miss.
fn probe_leaf(b: &DecisionBox, parallel: bool, point: &NodeProblem) -> Option<Decision> {
    let at = |v: &Iv, k: usize| v.lo + (k as f64 + 0.5) / 4.0 * v.width();
    for i in 0..4 {
        for j in 0..if parallel { 4 } else { 1 } {
            for k in 0..4 {
                let phi1_b = at(&b.phi1_b, i);
                let dv = Decision {
                    phi1_b,
                    psi_b: at(&b.psi_b, k),
                    alpha_b: point.fixed_alpha_b().unwrap_or(phi1_b + at(&b.phi2_b, j)),
                };
                let stored = Witness::new(&dv).decision();
                if point.feasible(&stored) {
                    return Some(stored);
                }
            }
        }
    }
    None
}
