//! Seeded random streams: every random draw of the crate comes from a
//! generator seeded by (the user's seed, a node, a stream), so results do
//! not depend on the thread count or the visiting order.

use rand::SeedableRng;
use rand::rngs::SmallRng;

/// Who draws: each consumer has its own stream ids, so that no two draw
/// the same numbers for the same node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// Monte Carlo, and the fast method's first search at a node, on the
    /// branch of this index.
    Search {
        /// Index of the branch in the slice's branch order.
        branch: usize,
        /// How many full searches the node had before (0 for the first).
        attempt: u8,
    },
    /// The trajectory follower's local search.
    Trajectory,
    /// Barrier inspection on the branch of this index.
    Inspection {
        /// Index of the branch in the slice's branch order.
        branch: usize,
    },
    /// Forward-kinematics sampling (the "node" is the chunk of samples).
    Forward,
    /// The branch-change search for the pair whose σ2 = −1 branch has this
    /// index.
    BranchChange {
        /// Index of the pair's second branch.
        pair: usize,
    },
    /// The planner's executions (the "node" is the attempt).
    Plan,
    /// The planner's joint-space connections (the "node" is the
    /// connection's number).
    JointPlan,
    /// A sweep's random designs.
    Sweep,
}

/// Stream ids per search attempt: attempt k of branch b uses id b + 8k.
const ATTEMPT_STRIDE: usize = 8;
/// The trajectory follower's stream id (node 0).
const TRAJECTORY_ID: usize = 99;
/// Barrier inspection uses ids from here on (plus the branch index).
const INSPECTION_BASE: usize = 1000;
/// Forward-kinematics sampling's stream id.
const FORWARD_ID: usize = 2000;
/// Branch-change searches use ids from here on (plus the branch index).
const BRANCH_CHANGE_BASE: usize = 3000;
/// The planner's stream id.
const PLAN_ID: usize = 4000;
/// The stream id of the planner's joint-space connections.
const JOINT_PLAN_ID: usize = 4001;
/// The stream id of a sweep's random designs.
const SWEEP_ID: usize = 5000;

impl Stream {
    fn id(self) -> usize {
        match self {
            Stream::Search { branch, attempt } => branch + ATTEMPT_STRIDE * attempt as usize,
            Stream::Trajectory => TRAJECTORY_ID,
            Stream::Inspection { branch } => INSPECTION_BASE + branch,
            Stream::Forward => FORWARD_ID,
            Stream::BranchChange { pair } => BRANCH_CHANGE_BASE + pair,
            Stream::Plan => PLAN_ID,
            Stream::JointPlan => JOINT_PLAN_ID,
            Stream::Sweep => SWEEP_ID,
        }
    }
}

/// The generator of `stream` at `node`, seeded by (seed, node, stream)
/// only (splitmix64 of the three).
pub(crate) fn rng(seed: u64, node: usize, stream: Stream) -> SmallRng {
    SmallRng::seed_from_u64(seed_for(seed, node, stream))
}

/// The seed of `stream` at `node` under the user's `seed` (splitmix64 of
/// the three): what [`rng`] seeds its generator with.
pub(crate) fn seed_for(seed: u64, node: usize, stream: Stream) -> u64 {
    let mut z = seed
        ^ (node as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (stream.id() as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    // splitmix64 finaliser
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
