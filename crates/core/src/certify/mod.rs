//! Certified workspaces (`docs/certified.md`): a proof for every (node,
//! branch) called unreachable, by interval branch and prune over its
//! decision variables.
//!
//! [`Iv`] is interval arithmetic with outward rounding (`interval.rs`,
//! its tests against exact references in `interval/`), and `real.rs` makes
//! it a number of the IK chain ([`crate::kinematics::Real`]);
//! [`IntervalNode`] encloses the closed-form IK
//! ([`crate::kinematics::chain`] in intervals) and every constraint over a
//! [`DecisionBox`] (`node.rs`; its centred forms in `node/centred.rs`, its
//! interference tests in `node/interference.rs`, its containment test
//! against the float chain in `node/tests.rs`); `boxes.rs` proves that two
//! of the robot's boxes (or a box and a beam) meet for every configuration
//! of a box — a common point, the overlap on every separating axis, an axis
//! through a beam — and `crossing.rs` that the two bodies cross when the
//! legs' planes are parallel; `certify_pose` (`search.rs`) bisects the
//! decision domain until every leaf violates a constraint (unreachable), a
//! midpoint or a lattice point of a leaf at the width limit passes the
//! point kernel (reachable), or some are left undecided. The workspace
//! engine certifies a branch by blocks of nodes (`workspace/certified.rs`).

mod boxes;
mod crossing;
mod interval;
pub(crate) mod node;
mod real;
pub(crate) mod search;

pub use search::CertifyOptions;
pub(crate) use search::{Verdict, certify_pose};
#[cfg(test)]
pub(crate) use {
    interval::Iv,
    node::{DecisionBox, IntervalNode, Violation},
};
