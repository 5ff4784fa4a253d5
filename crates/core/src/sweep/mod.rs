//! Design sweeps (`hyrecro sweep`, `docs/sweeps.md`): the workspace of many
//! robot designs — any numeric key of the robot file varied over a range or
//! a list, full factorial or a seeded random set — over one or more scenes,
//! summarised per (design, scene, branch) in a table.
//!
//! - `design.rs`: the varied keys ([`Vary`]), the designs, a design's robot;
//! - `row.rs`: the [`Metrics`] of a workspace, the rows of one design (cached);
//! - `table.rs`: the table's columns, CSV and Parquet;
//! - `shard.rs`: shards and their files ([`ShardFile`]), each checked on its own;
//! - `merge.rs`: shard files into the rows of the whole sweep ([`merge()`]);
//! - `run.rs`: the sweep as a library job, [`SweepSpec`] → [`run()`].

mod design;
mod merge;
mod row;
mod run;
mod shard;
mod table;

pub use design::{Design, Vary, factorial, random_designs, robot_for};
pub use merge::{Merged, merge, merge_paths};
pub use row::{Metrics, SceneOutcome, SweepRow, SweepScene, metrics};
pub use run::{DesignSet, Observer, SweepRun, SweepSpec, run};
pub use shard::{Shard, ShardFile, ShardScene};
#[cfg(feature = "parquet")]
pub use table::write_parquet;
pub use table::{FIXED, columns, keys_as_columns, write_csv, write_tables};
