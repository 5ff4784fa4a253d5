//! Is a posture possible? The bottom layer of every motion (`docs/model.md`,
//! "Interference" and "Workspace by inverse kinematics"; the layers in
//! `docs/architecture.md`).
//!
//! - [`assess`] / [`assess_in`]: the reference test of one posture — both
//!   legs within their limits, the joint coordinates, interference of the
//!   robot with itself and with the structure's beams — and why it fails;
//! - [`posture_is_feasible`]: the same verdict as [`assess_in`] without
//!   its reports, for the joint-space planner's many postures;
//! - `kernel`: the same test at one pose of foot B for many decision
//!   points, trig-free and cheapest rejections first (the engine's, the
//!   follower's and the certified method's point test), tested against
//!   [`assess_in`];
//! - `sampling`: draws of decision points in the ranges that the kernel's
//!   necessary conditions leave;
//! - [`Witness`] / [`Witnesses`]: the stored decision of a feasible
//!   posture per grid node.

mod assessment;
mod constraint;
mod fast;
mod holding;
pub(crate) mod kernel;
#[cfg(test)]
mod kernel_tests;
mod node;
mod obstacles;
pub(crate) mod sampling;
mod setup;
mod witness;

pub use assessment::{Assessment, JointCoordinates, assess, assess_in};
pub use constraint::Constraint;
pub(crate) use constraint::{first_failure, first_failure_of, statics_on_foot_b};
pub use fast::posture_is_feasible;
pub(crate) use obstacles::robot_reach;
pub(crate) use setup::BranchSetup;
pub use witness::{Witness, Witnesses};
