//! # hyrecro-core
//!
//! Workspace, boundaries and internal barriers of the HyReCRo 10-DOF biped
//! climbing robot (Peidró et al., ICINCO 2016), computed by checking every
//! node of a Cartesian grid with the inverse kinematics, branch by branch,
//! and shown in the Rerun viewer.
//!
//! Foot A holds on to the structure; the workspace is the set of poses of
//! foot B in frame {A} of foot A (origin at foot A's pivot, **y up** along
//! the foot normal, x in leg A's plane of motion). Lengths are in cm;
//! angles in radians in the API, degrees in files. The model, in this
//! crate's words, is `docs/model.md`.
//!
//! ## Start here
//!
//! A [`Robot`] (the paper's design by default, or a TOML file), a
//! [`Scene`] (a [`Slice`] of the workspace: foot B's orientation and a grid
//! of positions), [`compute`] with [`Options`], and a [`Workspace`] with
//! one [`BranchWorkspace`] per IK [`Branch`]:
//!
//! ```
//! use hyrecro_core::{Robot, Scene, compute};
//!
//! let robot = Robot::default();
//! let mut scene = Scene::example(1)?; // the paper's Example 1: R = I, p_z = 0
//! scene.slice.grid.axes[0].n = 41; // a coarse grid for the example
//! scene.slice.grid.axes[1].n = 26;
//! let ws = compute(&robot, &scene.slice, &scene.options())?;
//! let up = &ws.branches[0]; // σ2 = +1
//! assert_eq!(up.branch.label(), "sigma2=+1");
//! println!(
//!     "{} of {} nodes reachable, {} on internal barriers, {} closed by the beam",
//!     up.reachable.count(),
//!     ws.slice.grid.len(),
//!     up.barrier.count(),
//!     up.closed_by_structure.count()
//! );
//! assert!(up.reachable.count() > 200 && up.barrier.count() > 0);
//! // Foot A stands on the scene's beam; foot B cannot go below its top face.
//! assert!(up.closed_by_structure.count() > 200);
//! # Ok::<(), hyrecro_core::Error>(())
//! ```
//!
//! Then follow a motion with [`trajectory::attempt`] (a
//! [`TrajectoryRequest`]), plan one around the barriers with
//! [`planning::plan`], solve single poses with [`InverseKinematics`] and
//! [`forward()`], and check a posture with [`assess`]. The `hyrecro` crate
//! logs all of it to the Rerun viewer.
//!
//! ## Modules
//!
//! They mirror the model, bottom layer first; a module imports only those
//! above it in this list (`docs/architecture.md`). The four without a link
//! are internal: their public types are re-exported where users meet them
//! ([`Interval`] here; [`kinematics::Leg`], [`kinematics::Actuator`] and
//! the leg's limits in [`kinematics`]; [`workspace::CertifyOptions`]).
//! - [`error`], [`files`], [`progress`], `interval`, [`cache`]: errors
//!   that name the field, files written atomically, progress observers, the
//!   real intervals the model is written with, a checksummed result cache;
//! - [`robot`]: design parameters and our reconstruction choices;
//! - `mechanism`: one 2RPR-PR parallel mechanism, the exact interval I(φ);
//! - `leg`: two mechanisms in series, the Minkowski-sum feasibility rule;
//! - [`kinematics`]: postures, branches and cases, forward kinematics, the
//!   inverse kinematics written once over a number type;
//! - [`collision`]: the boxes of the robot and their interference;
//! - [`structure`]: the climbed structure's beams as obstacles;
//! - [`formats`]: postures, poses and branches as files write them;
//! - [`feasibility`]: is a posture possible — the reference test, the
//!   engine's kernel, witnesses;
//! - [`motion`]: the continuity bound, the nearest feasible posture, the
//!   one follower, joint-space planning (RRT-Connect) in a stance's posture
//!   space and on a slice's IK manifold;
//! - `certify`: interval proofs that a pose has no posture on a branch;
//! - [`workspace`]: slices, grids and stacks, the emptiness tests of every
//!   (node, branch), boundaries, barriers, components, branch changes, the
//!   node table;
//! - [`trajectory`]: motions at constant orientation and where they block;
//! - [`decision`]: the decision space of one pose, R_σ per branch;
//! - [`inspect`]: closest-to-collision postures at barrier nodes;
//! - [`forward`](mod@forward): what sampling the joint space shows (paper Fig. 1a);
//! - [`planning`]: routes around barriers over slices and orientation
//!   stacks, with branch changes, executed by the follower and the
//!   joint-space planner; plans between two poses with approach and
//!   retreat;
//! - [`scene`]: scene files (a slice, its beams, a trajectory, a plan);
//! - [`climbing`]: beam faces and footholds, the role swap, stances;
//! - [`script`]: the model as JSON lines (`hyrecro fk`, `hyrecro ik`);
//! - [`sweep`]: design sweeps, shards and their merge.

#![warn(missing_docs)]

pub mod cache;
mod certify;
pub mod climbing;
pub mod collision;
pub mod decision;
pub mod error;
pub mod feasibility;
pub mod files;
pub mod formats;
pub mod forward;
pub mod inspect;
mod interval;
pub mod kinematics;
mod leg;
mod mechanism;
pub mod motion;
pub mod planning;
pub mod progress;
mod random;
pub mod robot;
pub mod scene;
pub mod script;
pub mod statics;
pub mod structure;
pub mod sweep;
pub mod timing;
pub mod trajectory;
pub mod workspace;

pub use error::{Error, Key, Result};
pub use feasibility::{Assessment, assess};
pub use interval::Interval;
pub use kinematics::{Branch, Decision, InverseKinematics, Pose, Posture, forward};
pub use motion::FollowerOptions;
pub use robot::Robot;
pub use scene::Scene;
pub use trajectory::{Trajectory, TrajectoryRequest};
pub use workspace::Slice;
pub use workspace::{BranchWorkspace, Method, Options, Workspace, compute};

#[cfg(test)]
mod tests;
