//! Certified workspaces (`docs/certified.md`): a proof for every (node,
//! branch) called unreachable, by interval branch and prune over its
//! decision variables.
//!
//! [`interval`] is interval arithmetic with outward rounding, and `real.rs`
//! makes it a number of the IK chain (`kinematics::Real`); [`node`]
//! encloses the closed-form IK (`kinematics::chain` in intervals) and every
//! constraint over a box of decision variables (its centred forms in
//! `node/centred.rs`, its interference tests in `node/interference.rs`,
//! its containment test against the float chain in `node/tests.rs`); [`boxes`]
//! proves that two of the robot's boxes (or a box and a beam) meet for
//! every configuration of a box — a common point, the overlap on every
//! separating axis, an axis through a beam — and [`crossing`] that the two
//! bodies cross when the legs' planes are parallel; [`search`] bisects the
//! decision domain until every leaf violates a constraint (unreachable), a
//! midpoint or a lattice point of a leaf at the width limit passes the
//! point kernel (reachable), or some are left undecided. The workspace
//! engine certifies a branch by blocks of nodes (`workspace::certified`).

pub mod boxes;
pub mod crossing;
pub mod interval;
pub mod node;
mod real;
pub mod search;

pub use interval::Iv;
pub use node::{DecisionBox, IntervalNode, Violation};
pub use search::{Certificate, CertifyOptions, Verdict, certify_pose};
