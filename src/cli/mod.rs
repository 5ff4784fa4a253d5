//! The command line: its arguments (`args`, `commands`), how their texts
//! are parsed (`parse`), the jobs behind the subcommands (`jobs`, `plan`,
//! `sweep`) and the progress bar.

mod args;
mod climb;
mod commands;
mod compare;
mod jobs;
mod parse;
mod plan;
mod plan_args;
mod pose_plan;
mod progress;
#[cfg(feature = "serve")]
mod serve;
mod statics;
mod sweep;

pub use args::{EngineArgs, RobotArgs, ScriptArgs, SliceArgs};
pub use commands::{ForwardArgs, MainArgs, NodeArgs, PlanArgs, TrajectoryArgs, WorkspaceArgs};
pub use parse::{
    Orientation, PoseArg, apply_grid, parse_point, parse_pose, parse_target, rename_fields,
};
pub use sweep::{MergeArgs, SweepArgs};

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Workspace, boundaries and internal barriers of the HyReCRo biped climbing
/// robot, by inverse kinematics on a grid, shown in the Rerun viewer.
///
/// With no subcommand, runs the main job: the paper's Example 1 (fast method,
/// 200×200 grid), the blocked trajectory of its Fig. 5 and an inspection of
/// barrier postures, saved to `example1.rrd`.
#[derive(Debug, Parser)]
#[command(name = "hyrecro", version, about, long_about)]
pub struct Cli {
    /// The job to run; none runs the main job.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Options of the main job (used when no subcommand is given).
    #[command(flatten)]
    pub main: MainArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Forward kinematics as JSON lines: postures (deg, cm) on stdin, poses,
    /// joints, limits and interference on stdout.
    Fk(ScriptArgs),
    /// Inverse kinematics as JSON lines: pose, branch and decision variables
    /// on stdin, posture, limits and interference on stdout.
    Ik(ScriptArgs),
    /// Compute a workspace slice and write summary.json and nodes.parquet.
    Workspace(WorkspaceArgs),
    /// Move foot B along a segment or polyline at constant orientation and
    /// log every step (and where it is blocked) to Rerun.
    Trajectory(TrajectoryArgs),
    /// Compute a workspace and log it (with a trajectory and barrier
    /// inspection) to Rerun: the main job, for any scene.
    Run(MainArgs),
    /// The IK solutions of one pose: for every branch, the decision space
    /// on a fine grid coloured by the first constraint that fails there
    /// (the feasible region R_σ in the branch's colour), and a spread of
    /// feasible postures on the timeline `solution`.
    Node(NodeArgs),
    /// Sample the joint space (paper Fig. 1a): foot B's positions of
    /// postures within the limits that do not interfere, beside the IK
    /// workspace of the scene, logged to Rerun. The cloud has no
    /// orientation filter: it fills the space and hides the barriers.
    Forward(ForwardArgs),
    /// Plan a motion of foot B from a start to a goal over a slice or an
    /// orientation stack: a shortest route over (node, layer, branch) by
    /// A* — with branch changes where two branches meet — executed by the
    /// trajectory follower (every step a valid posture within the
    /// continuity bound), replanned where the follower blocks. Writes
    /// plan.json and a recording with the robot moving on timeline `step`.
    Plan(PlanArgs),
    /// Sweep robot designs: vary numeric keys of the robot file (full
    /// factorial, or a seeded random set), compute every design's workspace
    /// on each scene, and write one row per (design, scene, branch) —
    /// reachable area, components, boundary and barrier lengths, the union,
    /// whether the scene's trajectory is blocked — to sweep.parquet and
    /// sweep.csv, and the metrics as plots over each key (and heat maps for
    /// two keys) to sweep.rrd. An invalid design gets its error in its rows.
    Sweep(SweepArgs),
    /// Assemble the shards of a sweep (`hyrecro sweep --shard K/N`) into
    /// OUT/sweep.parquet, OUT/sweep.csv (byte-identical to a single-process
    /// sweep) and OUT/sweep.rrd; refuses missing or duplicated shards,
    /// unsound shard files and shards of another sweep, writing nothing, and
    /// names missing shards with the command that re-runs just those.
    Merge(MergeArgs),
    /// Plan a climb of a structure (assets/structures/): footholds on the
    /// beams' faces, the stance graph searched for the fewest steps (each
    /// foothold pair by the engine's emptiness test), and every step's
    /// motion by the joint-space planner with retreat and approach along
    /// the faces' normals. Writes climb.json and a recording with the
    /// robot climbing on timeline `climb`.
    Climb(commands::ClimbArgs),
    /// Compare workspaces side by side: several scenes (e.g. Example 1
    /// with foot A on a floor, a wall and a ceiling: assets/scenes/
    /// example1_{floor,wall,ceiling}.toml) computed with one robot, method
    /// and grid, one column of 2D views per scene in one recording, and a
    /// table of what each reaches and what its beams and gravity close.
    Compare(compare::CompareArgs),
    /// Serve a recording in a browser: Rerun's web viewer (embedded in this
    /// binary, nothing downloaded) over HTTP and the recording over Rerun's
    /// gRPC server, both on --bind (127.0.0.1 by default). Prints the one
    /// URL that opens it; Ctrl-C stops.
    #[cfg(feature = "serve")]
    Serve(serve::ServeArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Fk(args)) => jobs::run_script(&args, hyrecro::script::fk_line),
        Some(Command::Ik(args)) => jobs::run_script(&args, hyrecro::script::ik_line),
        Some(Command::Workspace(args)) => jobs::run_workspace(&args),
        Some(Command::Trajectory(args)) => jobs::run_trajectory(&args),
        Some(Command::Run(args)) => jobs::run_main(&args),
        Some(Command::Forward(args)) => jobs::run_forward(&args),
        Some(Command::Node(args)) => jobs::run_node(&args),
        Some(Command::Plan(args)) => plan::run_plan(&args),
        Some(Command::Sweep(args)) => sweep::run_sweep(&args),
        Some(Command::Merge(args)) => sweep::run_merge(&args),
        Some(Command::Climb(args)) => climb::run_climb(&args),
        Some(Command::Compare(args)) => compare::run_compare(&args),
        #[cfg(feature = "serve")]
        Some(Command::Serve(args)) => serve::run_serve(&args),
        None => jobs::run_main(&cli.main),
    }
}
