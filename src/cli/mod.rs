//! The command line's arguments and how they become the library's jobs.

mod jobs;
mod progress;
mod sweep;

pub use sweep::{MergeArgs, SweepArgs};

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use hyrecro::collision::Obb;
use hyrecro::logging::{DEFAULT_SPAWN_BIND, Sink};
use hyrecro::structure::Structure;
use hyrecro::{Method, Options, Robot, Scene};
use nalgebra::{Matrix3, Vector3};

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
}

/// Options of `plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// The slice or stack, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Start of foot B "x,y[,z][@γ]": cm, and γ in degrees on a stack
    /// [default: the scene's [plan]; without @γ the layer nearest γ = 0].
    #[arg(long, value_name = "X,Y[,Z][@γ]", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Goal of foot B "x,y[,z][@γ]" [default: the scene's [plan]; without
    /// @γ any orientation of the stack].
    #[arg(long, value_name = "X,Y[,Z][@γ]", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Start branch σ1 (case 1) [default: the scene's, else any branch the
    /// start is reachable on].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma1: Option<i64>,
    /// Start branch σ2 [default: the scene's, else any].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma2: Option<i64>,
    /// Largest step of foot B (cm); the continuity bound is 20°·step and
    /// 2·step cm [default: the scene's, else 0.5].
    #[arg(long, value_name = "CM")]
    pub step: Option<f64>,
    /// The plan as JSON (written to a temporary file, renamed at the end).
    #[arg(long, value_name = "FILE.json", default_value = "plan.json")]
    pub out: PathBuf,
    /// Cost of turning foot B by one degree of γ, in cm of travel.
    #[arg(long, value_name = "CM", default_value_t = hyrecro::planning::PlanOptions::default().gamma_cost_per_deg)]
    pub gamma_cost: f64,
    /// Clearance margin: nodes closer than this many steps to a boundary or
    /// barrier node cost more to enter (0: none).
    #[arg(long, value_name = "NODES", default_value_t = hyrecro::planning::PlanOptions::default().clearance_nodes)]
    pub clearance: usize,
    /// Replans allowed after the follower blocks on an edge.
    #[arg(long, value_name = "N", default_value_t = hyrecro::planning::PlanOptions::default().max_replans)]
    pub max_replans: usize,
}

/// Options shared by every command that uses the robot.
#[derive(Debug, Clone, Args)]
pub struct RobotArgs {
    /// Robot description (TOML); default: the paper's design, embedded.
    #[arg(long, value_name = "FILE", global = true)]
    pub robot: Option<PathBuf>,
}

impl RobotArgs {
    /// Loads the robot.
    pub fn load(&self) -> Result<Robot> {
        Ok(match &self.robot {
            Some(path) => Robot::from_file(path)?,
            None => Robot::default(),
        })
    }
}

/// Options of `fk` and `ik`.
#[derive(Debug, Clone, Args)]
pub struct ScriptArgs {
    /// The robot description.
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Test the robot's boxes against this scene's beams too (field
    /// `beams`: the boxes in a beam, as `part/beam`).
    #[arg(long, value_name = "FILE", conflicts_with = "example")]
    pub scene: Option<PathBuf>,
    /// Test against the beams of the paper's Example 1 or 2, or 3.
    #[arg(long, value_name = "N")]
    pub example: Option<u8>,
}

impl ScriptArgs {
    /// The robot and the structure of `--scene`/`--example` (none without).
    pub fn load(&self) -> Result<(Robot, Structure)> {
        let robot = self.robot.load()?;
        let scene = match (&self.scene, self.example) {
            (Some(path), _) => Some(Scene::from_file(path)?),
            (None, Some(n)) => Some(example(n)?),
            (None, None) => None,
        };
        let structure = match scene {
            Some(s) => Structure::new(
                &s.slice.beams,
                &Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity()),
            )?,
            None => Structure::none(),
        };
        Ok((robot, structure))
    }
}

/// The emptiness test, as named at the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Ours: continuation from neighbours' witnesses, local and stratified
    /// searches (docs/fast-method.md).
    Fast,
    /// The paper's: up to n_t uniform samples per (node, branch).
    MonteCarlo,
    /// Fast, then a proof (interval branch and prune) for every node it
    /// leaves unreachable: reachable, unreachable (proved) or undecided
    /// (docs/certified.md). Slow: use coarse grids.
    Certified,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Fast => Method::Fast,
            MethodArg::MonteCarlo => Method::MonteCarlo,
            MethodArg::Certified => Method::Certified,
        }
    }
}

/// Which slice: the scene, its grid, its structure, and the robot.
#[derive(Debug, Clone, Args)]
pub struct SceneArgs {
    /// The paper's Example 1 or 2, or 3 (our four-branch case-1 slice).
    #[arg(long, value_name = "N", conflicts_with = "scene")]
    pub example: Option<u8>,
    /// A scene file (TOML, see assets/scenes/).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// The robot alone, as in the paper's figures: the scene's beams are
    /// drawn but none is an obstacle.
    #[arg(long)]
    pub no_structure: bool,
    /// Sweep foot B's orientation: AXIS:FROM:TO:N (axis x, y or z; angles in
    /// degrees; N layers, R_k = Rot(axis, γ_k)·R_0; a 360° sweep wraps).
    /// Replaces the scene's `[orientation.sweep]`.
    #[arg(long, value_name = "AXIS:FROM:TO:N", allow_hyphen_values = true)]
    pub sweep: Option<String>,
    /// Override the grid resolution: NXxNY (2D) or NXxNYxNZ (3D), nodes per free axis.
    #[arg(long, value_name = "NXxNY")]
    pub grid: Option<String>,
    /// No progress bar and no report on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
    /// The robot description.
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// How the workspace is computed: the method and its budgets.
#[derive(Debug, Clone, Args)]
pub struct EngineArgs {
    /// Emptiness test of R_σ [default: the scene's, else fast].
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// n_t: Monte-Carlo samples per (node, branch) [default: the scene's, else 5000, the paper's].
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of every random draw [default: the scene's, else 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Refuse grids whose estimated memory exceeds this (MiB).
    #[arg(long, value_name = "MIB", default_value_t = Options::default().max_memory >> 20)]
    pub max_memory: u64,
    /// Fast method: spacing of the seed nodes, where a global search starts (cm).
    #[arg(long, value_name = "CM", default_value_t = Options::default().seed_spacing)]
    pub seed_spacing: f64,
    /// Fast method: candidate angle pairs of the local search around the
    /// neighbours' witnesses at a node where none of them is feasible
    /// (more finds more of the rarest nodes, and takes longer).
    #[arg(long, value_name = "N", default_value_t = Options::default().local_samples)]
    pub local_samples: usize,
    /// Fast method: the Monte Carlo budget that the stratified search at a
    /// seed node matches (0: n_t, as at every other node it searches).
    #[arg(long, value_name = "N", default_value_t = Options::default().seed_samples)]
    pub seed_samples: usize,
    /// Candidate decisions per node reachable on two branches that can meet
    /// (same σ1), in the search for branch changes: postures valid on both
    /// within the continuity bound (0: no search).
    #[arg(long, value_name = "N", default_value_t = Options::default().branch_change_samples)]
    pub branch_change_samples: usize,
    /// Certified method: decision boxes narrower than this in every
    /// dimension (degrees for φ1B, φ2B; cm for ψB) are not bisected further
    /// but left undecided (smaller: fewer undecided, more time).
    #[arg(long, value_name = "W", default_value_t = Options::default().certify.min_width)]
    pub certify_width: f64,
    /// Certified method: decision boxes examined at most per (node, branch)
    /// before it is left undecided.
    #[arg(long, value_name = "N", default_value_t = Options::default().certify.max_boxes)]
    pub certify_boxes: usize,
}

/// Which slice to compute and how.
#[derive(Debug, Clone, Args)]
pub struct SliceArgs {
    /// The scene, its grid, its structure, and the robot.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The method and its budgets.
    #[command(flatten)]
    pub engine: EngineArgs,
}

/// Options of `workspace`.
#[derive(Debug, Clone, Args)]
pub struct WorkspaceArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Output directory (created): summary.json and nodes.parquet, the
    /// node table (columns and types in docs/tables.md).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also write the node table as nodes.csv (the same columns; slower to
    /// write and read, and large for 3D slices).
    #[arg(long)]
    pub csv: bool,
    /// Also write nodes.bin, the compact binary form (flags and f32
    /// witnesses; format in hyrecro::workspace::output).
    #[arg(long)]
    pub bin: bool,
    /// Result cache: the same workspace (robot, scene, method, grid, seed,
    /// options, tables, crate version) computed before is read back
    /// instead of recomputed (entries are checksummed; a corrupt or partial
    /// one is recomputed).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
}

/// Where the Rerun recording goes.
#[derive(Debug, Clone, Args)]
pub struct SinkArgs {
    /// Save the recording to an .rrd file (written to a temporary file,
    /// renamed at the end) [default: named after the scene].
    #[arg(long, value_name = "FILE.rrd", conflicts_with_all = ["spawn", "connect"])]
    pub save: Option<PathBuf>,
    /// Start the `rerun` viewer (must be on PATH: pip install rerun-sdk==0.36.3)
    /// and stream to it. The viewer accepts further streams on --bind only.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// With --spawn: the address the viewer listens on for streams (the
    /// default keeps it to this machine; 0.0.0.0 opens it to the network).
    #[arg(long, value_name = "ADDR", default_value = DEFAULT_SPAWN_BIND, requires = "spawn")]
    pub bind: String,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy;
    /// fails after 10 s if no viewer takes the recording.
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
    /// A 3D slice: log its reachable nodes as points too (by default only
    /// its boundary and barrier surfaces, which the points would hide).
    #[arg(long)]
    pub points: bool,
}

impl SinkArgs {
    /// The library's sink: `--spawn`, `--connect`, else `--save` (default
    /// `default_save`).
    pub fn sink(&self, default_save: &str) -> Sink {
        if self.spawn {
            Sink::Spawn {
                bind: self.bind.clone(),
            }
        } else if let Some(url) = &self.connect {
            Sink::Connect(url.clone())
        } else {
            Sink::Save(self.save.clone().unwrap_or_else(|| default_save.into()))
        }
    }
}

/// Options of `trajectory`.
#[derive(Debug, Clone, Args)]
pub struct TrajectoryArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Start position of foot B "x,y[,z]" in cm (default: the scene's).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Goal position of foot B "x,y[,z]" in cm (default: the scene's).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Branch σ1 (case 1 only; required there unless the scene gives it).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma1: Option<i64>,
    /// Branch σ2 [default: the scene's, else 1].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma2: Option<i64>,
    /// Largest step along the path (cm) [default: the scene's, else 0.5].
    #[arg(long, value_name = "CM")]
    pub step: Option<f64>,
}

/// Options of `node`.
#[derive(Debug, Clone, Args)]
pub struct NodeArgs {
    /// The slice (its orientation, structure and the robot; the workspace
    /// is computed for the 2D views).
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Position of foot B "x,y[,z]" in cm (z: the slice's, when omitted).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub at: String,
    /// Step of φ1B (and αB in case 2) over [−180°, 180°) (degrees)
    /// [default: 1° in case 1, 4° in case 2].
    #[arg(long, value_name = "DEG")]
    pub angle_step: Option<f64>,
    /// Levels of ψB over the range of any leg length [default: 61 in case
    /// 1, 31 in case 2].
    #[arg(long, value_name = "N")]
    pub psi_levels: Option<usize>,
    /// Feasible postures shown per branch (timeline `solution`).
    #[arg(long, value_name = "N", default_value_t = 24)]
    pub solutions: usize,
}

/// Options of `forward`.
#[derive(Debug, Clone, Args)]
pub struct ForwardArgs {
    /// The scene whose IK workspace (fast method, the scene's budget) is
    /// shown beside the cloud, and whose structure the postures must miss.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Seed of the joint-space samples and of the IK workspace [default:
    /// the scene's, else 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Joint-space samples (the seed is --seed).
    #[arg(long, value_name = "N", default_value_t = 200_000)]
    pub samples: usize,
}

/// Options of the main job (`hyrecro` or `hyrecro run`).
#[derive(Debug, Clone, Args)]
pub struct MainArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Barrier nodes whose closest-to-collision posture is logged (0: none).
    #[arg(long, value_name = "N", default_value_t = 12)]
    pub inspect_barriers: usize,
    /// Skip the trajectory attempt.
    #[arg(long)]
    pub no_trajectory: bool,
    /// Skip the scene's [plan] (a route around the barriers, or why there
    /// is none).
    #[arg(long)]
    pub no_plan: bool,
    /// Per branch, postures of the robot alone that the structure forbids
    /// (timeline `structure`; those where the hip hits a beam first).
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub closed_postures: usize,
    /// Skip the decision spaces R_σ of the blocked step and of a barrier
    /// node (timeline `solution`).
    #[arg(long)]
    pub no_decision_spaces: bool,
}

/// Sets the node counts of the scene's free axes from `--grid`; the error
/// names the scene when the counts do not match its free axes.
pub fn apply_grid(scene: &mut Scene, text: &str) -> Result<()> {
    let counts = parse_grid(text)?;
    let free: Vec<usize> = (0..3)
        .filter(|&k| scene.slice.grid.axes[k].is_free())
        .collect();
    if counts.len() != free.len() {
        bail!(
            "invalid --grid `{text}`: scene `{}` has {} free axes, the option gives {}",
            scene.name,
            free.len(),
            counts.len()
        );
    }
    for (k, n) in free.into_iter().zip(counts) {
        scene.slice.grid.axes[k].n = n;
    }
    Ok(())
}

/// Parses `--grid NXxNY[xNZ]` into node counts.
pub fn parse_grid(text: &str) -> Result<Vec<usize>> {
    let parts: Vec<&str> = text.split(['x', 'X']).collect();
    if !(2..=3).contains(&parts.len()) {
        bail!("invalid --grid `{text}`: expected NXxNY or NXxNYxNZ, e.g. 200x200");
    }
    parts
        .iter()
        .map(|p| {
            let n: usize = p
                .trim()
                .parse()
                .with_context(|| format!("invalid --grid `{text}`: `{p}` is not a node count"))?;
            if n < 2 {
                bail!("invalid --grid `{text}`: every axis needs at least 2 nodes");
            }
            Ok(n)
        })
        .collect()
}

/// Parses "AXIS:FROM:TO:N".
pub fn parse_sweep(text: &str) -> Result<hyrecro::workspace::Sweep> {
    let bad =
        || anyhow::anyhow!("invalid --sweep `{text}`: expected AXIS:FROM:TO:N, e.g. z:-180:180:72");
    let parts: Vec<&str> = text.split(':').collect();
    let [axis, from, to, n] = parts.as_slice() else {
        return Err(bad());
    };
    let axis = hyrecro::workspace::Sweep::named_axis(axis.trim()).ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    Ok(hyrecro::workspace::Sweep::new(
        axis,
        num(from)?,
        num(to)?,
        n,
        "--sweep",
    )?)
}

/// Parses "x,y[,z][@γ]" (cm, degrees); a missing z is `default_z`.
pub fn parse_target(text: &str, field: &str, default_z: f64) -> Result<hyrecro::planning::Target> {
    let (point, gamma) = match text.split_once('@') {
        Some((p, g)) => {
            let g: f64 = g.trim().parse().with_context(|| {
                format!("invalid {field} `{text}`: γ after @ must be a number of degrees")
            })?;
            (p, Some(g))
        }
        None => (text, None),
    };
    Ok(hyrecro::planning::Target {
        position: parse_point(point, field, default_z)?,
        gamma_deg: gamma,
    })
}

/// Parses "x,y" or "x,y,z" (cm); a missing z is `default_z`.
pub fn parse_point(text: &str, field: &str, default_z: f64) -> Result<nalgebra::Vector3<f64>> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("invalid {field} `{text}`: expected X,Y or X,Y,Z in cm"))?;
    match v.as_slice() {
        [x, y] => Ok(nalgebra::Vector3::new(*x, *y, default_z)),
        [x, y, z] => Ok(nalgebra::Vector3::new(*x, *y, *z)),
        _ => bail!("invalid {field} `{text}`: expected X,Y or X,Y,Z in cm"),
    }
}

impl SceneArgs {
    /// The scene, with the `--no-structure` and `--grid` overrides applied.
    pub fn load(&self) -> Result<Scene> {
        let mut scene = match (&self.scene, self.example) {
            (Some(path), _) => Scene::from_file(path)?,
            (None, Some(n)) => example(n)?,
            (None, None) => example(1)?,
        };
        if self.no_structure {
            scene.slice = scene.slice.without_structure();
        }
        if let Some(text) = &self.sweep {
            scene.slice = scene.slice.with_sweep(Some(parse_sweep(text)?));
            scene.slice.case()?;
        }
        if let Some(text) = &self.grid {
            apply_grid(&mut scene, text)?;
        }
        Ok(scene)
    }
}

impl EngineArgs {
    /// Engine options: the flags over the scene's defaults.
    pub fn options(&self, scene: &Scene) -> Result<Options> {
        let defaults = scene.options();
        let options = Options {
            method: self.method.map_or(defaults.method, Method::from),
            samples: self.samples.unwrap_or(defaults.samples),
            seed: self.seed.unwrap_or(defaults.seed),
            max_memory: self.max_memory.saturating_mul(1 << 20),
            seed_spacing: self.seed_spacing,
            local_samples: self.local_samples,
            seed_samples: self.seed_samples,
            branch_change_samples: self.branch_change_samples,
            certify: hyrecro::certify::CertifyOptions {
                min_width: self.certify_width,
                max_boxes: self.certify_boxes,
                ..Default::default()
            },
        };
        options.validate().map_err(as_flag)?;
        Ok(options)
    }
}

/// A library error about an option's field (`seed_spacing`), renamed after
/// the flag that sets it (`--seed-spacing`).
fn as_flag(e: hyrecro::Error) -> hyrecro::Error {
    match e {
        hyrecro::Error::Invalid { field, reason } => hyrecro::Error::Invalid {
            field: format!("--{}", field.replace('_', "-")),
            reason,
        },
        other => other,
    }
}

/// A library error about a field (`gamma_cost_per_deg`) renamed after the
/// flag that sets it (`--gamma-cost`), for the fields of `names`.
pub fn rename_fields(e: hyrecro::Error, names: &[(&str, &str)]) -> hyrecro::Error {
    match e {
        hyrecro::Error::Invalid { field, reason } => hyrecro::Error::Invalid {
            field: names
                .iter()
                .find(|(f, _)| *f == field)
                .map_or(field, |(_, flag)| flag.to_string()),
            reason,
        },
        other => other,
    }
}

/// The scene of `--example N`.
pub fn example(n: u8) -> hyrecro::Result<Scene> {
    Scene::example(n).map_err(|e| rename_fields(e, &[("example", "--example")]))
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
        Some(Command::Plan(args)) => jobs::run_plan(&args),
        Some(Command::Sweep(args)) => sweep::run_sweep(&args),
        Some(Command::Merge(args)) => sweep::run_merge(&args),
        None => jobs::run_main(&cli.main),
    }
}
