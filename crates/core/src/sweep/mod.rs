//! Design sweeps (`hyrecro sweep`, `docs/sweeps.md`): the workspace of many
//! robot designs — any numeric key of the robot file varied over a range or
//! a list, full factorial or a seeded random set — over one or more scenes,
//! summarised per (design, scene, branch) in a table.
//!
//! - [`design`]: the varied keys, the designs, a design's robot;
//! - [`row`]: the metrics of a workspace, the rows of one design (cached);
//! - [`table`]: the table's columns, CSV and Parquet;
//! - [`shard`]: shards and their files, each checked on its own;
//! - [`merge`](mod@merge): shard files into the rows of the whole sweep;
//! - [`run`](mod@run): the sweep as a library job, [`SweepSpec`] → [`run()`].

pub mod design;
pub mod merge;
pub mod row;
pub mod run;
pub mod shard;
pub mod table;

pub use design::{Design, Vary, factorial, random_designs, robot_for};
pub use merge::{Merged, merge, merge_paths, read_shards};
pub use row::{Metrics, SceneOutcome, SweepRow, metrics, run_design, scene_outcome};
pub use run::{DesignSet, Observer, SweepRun, SweepScene, SweepSpec, run};
pub use shard::{Shard, ShardFile, ShardScene};
pub use table::{FIXED, columns, keys_as_columns, write_csv, write_tables};
#[cfg(feature = "parquet")]
pub use table::{record_batch, write_parquet};
