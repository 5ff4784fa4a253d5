//! Branch and prune over the decision domain of one (node, branch)
//! (`docs/certified.md`, "Branch and prune").

use super::interval::Iv;
use super::node::{DecisionBox, IntervalNode, Violation};
use crate::kinematics::Decision;
use crate::workspace::kernel::NodeProblem;
use crate::workspace::witness::Witness;

/// Budgets of the proof of one (node, branch).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifyOptions {
    /// Boxes narrower than this in every dimension (degrees for the angles,
    /// cm for ψB) are not bisected further: left undecided.
    pub min_width: f64,
    /// Boxes examined at most per (node, branch); the rest are left
    /// undecided.
    pub max_boxes: usize,
    /// Boxes examined at most for a block of nodes at once, before it is
    /// halved.
    pub block_boxes: usize,
}

impl Default for CertifyOptions {
    /// 0.05° / 0.05 cm, 200 000 boxes a node, 2 000 a block.
    fn default() -> Self {
        CertifyOptions {
            min_width: 0.05,
            max_boxes: 200_000,
            block_boxes: 2_000,
        }
    }
}

impl CertifyOptions {
    /// Checks the limits: a positive, finite width and non-zero budgets;
    /// the error names the option.
    pub fn validate(&self) -> crate::error::Result<()> {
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
pub enum Verdict {
    /// A box's midpoint passed the kernel: a witness.
    Reachable(Decision),
    /// Every leaf box violates a constraint: R_σ is empty.
    Unreachable {
        /// Boxes examined.
        boxes: usize,
    },
    /// Some boxes reached the width limit (or the budget ran out) with no
    /// constraint certainly violated and no witness at their midpoints.
    Undecided {
        /// Boxes examined.
        boxes: usize,
        /// Leaf boxes left undecided.
        leaves: usize,
        /// Their total volume (deg·cm in case 1, deg²·cm in case 2).
        volume: f64,
    },
}

/// The leaves of a proof: every box where a constraint fails, with it
/// (kept only when asked for, for re-checking).
pub type Certificate = Vec<(DecisionBox, Violation)>;

/// The decision variables at the middle of a box.
pub fn midpoint(b: &DecisionBox, parallel: bool) -> Decision {
    let phi1_b = b.phi1_b.mid();
    Decision {
        phi1_b,
        psi_b: b.psi_b.mid(),
        alpha_b: if parallel {
            phi1_b + b.phi2_b.mid()
        } else {
            0.0
        },
    }
}

/// Proves R_σ empty at a node (or over a block of nodes), or finds a
/// witness, or leaves it undecided: boxes where a constraint certainly
/// fails are discarded, ψB is narrowed to leg B's length range, a box whose
/// midpoint the kernel (`point`, single nodes only) accepts ends the
/// search, the others are bisected across their widest dimension (degrees
/// vs cm) down to `options.min_width`. With `keep`, the discarded leaves
/// are returned, the slabs the narrowing removed among them.
pub(crate) fn certify(
    node: &IntervalNode,
    point: Option<&NodeProblem>,
    options: &CertifyOptions,
    keep: bool,
) -> (Verdict, Certificate) {
    let parallel = node.is_parallel();
    let mut leaves = Vec::new();
    let domain = node.domain();
    if let Some(v) = node.node_violation() {
        if keep {
            leaves.push((domain, v));
        }
        return (Verdict::Unreachable { boxes: 1 }, leaves);
    }
    let mut stack = vec![domain];
    let (mut boxes, mut undecided, mut volume) = (0usize, 0usize, 0.0);
    while let Some(b) = stack.pop() {
        boxes += 1;
        let b = match node.prune(&b) {
            Err(v) => {
                if keep {
                    leaves.push((b, v));
                }
                continue;
            }
            Ok(narrowed) => {
                if keep {
                    leaves.extend(removed_slabs(&b, &narrowed).map(|s| (s, Violation::LegB)));
                }
                narrowed
            }
        };
        if let Some(point) = point {
            // The witness as it will be stored (f32), checked as stored.
            let mid = Witness::new(&point.normalise(midpoint(&b, parallel))).decision();
            if point.feasible(&mid) {
                return (Verdict::Reachable(mid), leaves);
            }
        }
        let w = b.scaled_widths(parallel);
        let (k, widest) = w
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("three widths");
        if widest <= options.min_width || boxes + stack.len() >= options.max_boxes {
            undecided += 1;
            volume += b.volume(parallel);
            continue;
        }
        let (lo, hi) = b.bisect(k);
        stack.push(hi);
        stack.push(lo);
    }
    let verdict = if undecided == 0 {
        Verdict::Unreachable { boxes }
    } else {
        Verdict::Undecided {
            boxes,
            leaves: undecided,
            volume,
        }
    };
    (verdict, leaves)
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
pub fn certify_pose(
    robot: &crate::robot::Robot,
    structure: &crate::structure::Structure,
    pose: &crate::kinematics::Pose,
    branch: crate::kinematics::Branch,
    options: &CertifyOptions,
    keep: bool,
) -> (Verdict, Certificate) {
    let rotation = pose.rotation.matrix();
    let position = pose.translation.vector;
    let setup = crate::workspace::kernel::BranchSetup::new(robot, rotation, branch, structure);
    let point = setup.node(&position);
    let node = IntervalNode::new(robot, structure, rotation, &position, branch);
    certify(&node, Some(&point), options, keep)
}
