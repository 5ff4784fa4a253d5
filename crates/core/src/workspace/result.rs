//! What a workspace computation gives: per branch the witnesses, the
//! reachable, boundary and barrier nodes, the components, what the structure
//! closes and what the proofs did; and the slice's union and branch changes.

use std::num::NonZeroU32;
use std::time::Duration;

use super::bitset::NodeSet;
use super::{Method, Slice};
use crate::feasibility::Witnesses;
use crate::kinematics::{Branch, Case, Decision, InverseKinematics, Pose, Posture};
use crate::robot::Robot;
use crate::structure::Structure;

/// A node where the robot can change IK branch without a jump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchChange {
    /// The grid node (its layer included).
    pub node: usize,
    /// The two branches, as indices into [`Workspace::branches`] (σ2 = +1
    /// first).
    pub branches: [usize; 2],
    /// Decision variables feasible on both branches at the node's pose.
    pub decision: Decision,
    /// [`crate::motion::ContinuityBound::posture_distance`] between the two branches'
    /// postures at `decision` (≤ 1).
    pub jump: f64,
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
    /// Component label per node (8-connectivity, 26 in 3D): 1 = the
    /// largest; `None` where unreachable.
    pub components: Vec<Option<NonZeroU32>>,
    /// Component sizes (nodes), largest first.
    pub component_sizes: Vec<usize>,
    /// Nodes the robot alone reaches on this branch and the structure
    /// closes (empty without a structure).
    pub closed_by_structure: NodeSet,
    /// The robot alone's witness at each node of `closed_by_structure` (a
    /// posture that the structure forbids); `None` without a structure.
    pub closed: Option<Witnesses>,
    /// Nodes reachable on this branch without gravity (with the same
    /// structure) and not with it (empty without gravity).
    pub closed_by_gravity: NodeSet,
    /// Under gravity, the load factor k* of each node's witness (NaN where
    /// unreachable); `None` without gravity.
    pub load_factors: Option<Vec<f32>>,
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
    /// Time the threads spent on this branch's proofs, summed (s): the
    /// branches are certified together.
    pub time_s: f64,
}

impl BranchWorkspace {
    /// The witness decision variables at node `i`, if reachable.
    pub fn witness(&self, i: usize) -> Option<Decision> {
        self.witnesses.get(i).map(|w| w.decision())
    }

    /// The load factor k* of the witness at node `i`: `None` where
    /// unreachable or without gravity.
    pub fn load_factor(&self, i: usize) -> Option<f64> {
        let k = *self.load_factors.as_ref()?.get(i)?;
        (!k.is_nan()).then_some(f64::from(k))
    }

    /// The component label of node `i` (1 = the largest), if reachable.
    pub fn component(&self, i: usize) -> Option<u32> {
        self.components[i].map(NonZeroU32::get)
    }

    /// The robot alone's witness at a node the structure closes.
    pub(crate) fn closed_witness(&self, i: usize) -> Option<Decision> {
        self.closed.as_ref()?.get(i).map(|w| w.decision())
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
    /// The IK case of the slice (two branches in case 2, four in case 1).
    pub case: Case,
    /// One entry per branch, in the order of `docs/model.md`.
    pub branches: Vec<BranchWorkspace>,
    /// Nodes reached by at least one branch.
    pub union: NodeSet,
    /// Where two branches meet within the continuity bound, in grid order
    /// per pair of branches.
    pub branch_changes: Vec<BranchChange>,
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
            self.case.number(),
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
            if self.slice.gravity.is_some() {
                let least = (0..self.slice.grid.len())
                    .filter_map(|i| b.load_factor(i))
                    .fold(f64::INFINITY, f64::min);
                s += &format!(
                    "  {:<22} closed by gravity {:>6}  least load factor {}\n",
                    "",
                    b.closed_by_gravity.count(),
                    if least.is_finite() {
                        format!("{least:.2}")
                    } else {
                        "—".into()
                    }
                );
            }
            if let Some(p) = &b.proof {
                s += &format!(
                    "  {:<22} proved unreachable {:>6}  undecided {:>4}  found reachable {:>4}  uncertain barrier {:>4}  ({} boxes, {:.2} s of threads)\n",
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
    pub(crate) fn branch_change_report(&self) -> String {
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
