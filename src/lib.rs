//! # hyrecro
//!
//! Workspace, boundaries and internal barriers of the HyReCRo 10-DOF biped
//! climbing robot (Peidró et al., ICINCO 2016), computed by checking every
//! node of a Cartesian grid with the inverse kinematics, branch by branch,
//! and shown in the Rerun viewer.
//!
//! The modules mirror the model of `MODEL.md`:
//! - [`robot`]: design parameters and our reconstruction choices;
//! - [`mechanism`]: one 2RPR-PR parallel mechanism, the exact interval I(φ);
//! - [`leg`]: two mechanisms in series, the Minkowski-sum feasibility rule;
//! - [`kinematics`]: forward and inverse kinematics, branches;
//! - [`collision`]: the cuboids of the legs and their interference;
//! - [`check`]: limits + joints + interference of one posture;
//! - [`workspace`]: grids, scenes, the emptiness tests, classification, outputs;
//! - [`trajectory`]: motions at constant orientation and where they block;
//! - [`inspect`]: closest-to-collision postures at barrier nodes;
//! - [`logging`]: everything above, to the Rerun viewer or an `.rrd` file;
//! - [`cli`]: the `hyrecro` command line.
//!
//! Conventions: frame {A} of foot A (y up, along the foot normal), lengths
//! in cm, angles in radians in the API and degrees in files and at the CLI.

pub mod app;
pub mod check;
pub mod cli;
pub mod collision;
pub mod error;
pub mod inspect;
pub mod kinematics;
pub mod leg;
pub mod logging;
pub mod mechanism;
pub mod recording;
pub mod robot;
pub mod trajectory;
pub mod workspace;

pub use error::{Error, Result};
pub use robot::Robot;
