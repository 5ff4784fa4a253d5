//! # hyrecro
//!
//! The HyReCRo climbing robot's workspace, boundaries and barriers in the
//! [Rerun](https://rerun.io) viewer: the core crate [`hyrecro_core`] (the
//! model, the workspace engine, motion and planning; re-exported here, so
//! `hyrecro::compute` is `hyrecro_core::compute`) and the logging layer
//! [`logging`] on it. The `hyrecro` binary (feature `cli`) is the command
//! line on both.
//!
//! ```no_run
//! use hyrecro::logging::{self, Recorder, Run, Sink};
//! use hyrecro::{Robot, Scene, compute};
//!
//! let robot = Robot::default();
//! let scene = Scene::example(1)?;
//! let ws = compute(&robot, &scene.slice, &scene.options())?;
//! let recorder = Recorder::new(&Sink::Save("example1.rrd".into()))?;
//! logging::log_run(&recorder.rec, &Run::new(&scene, &robot, &ws))?;
//! recorder.finish()?;
//! # Ok::<(), hyrecro::logging::Error>(())
//! ```

#![warn(missing_docs)]

pub use hyrecro_core::*;

pub mod logging;

pub use logging::{Recorder, Sink};

/// The README's Rust code, compiled and run as a doctest (so it cannot
/// drift from the API).
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
