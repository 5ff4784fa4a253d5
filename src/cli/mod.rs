//! The `hyrecro` command line: a thin layer over the library.

pub mod script;

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};

use crate::robot::Robot;
use crate::workspace::scene::Scene;
use crate::workspace::{self, Method, Options};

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
    /// Compute a workspace slice and write summary.json and nodes.csv.
    Workspace(WorkspaceArgs),
    /// Move foot B along a segment or polyline at constant orientation and
    /// log every step (and where it is blocked) to Rerun.
    Trajectory(TrajectoryArgs),
    /// Compute a workspace and log it (with a trajectory and barrier
    /// inspection) to Rerun: the main job, for any scene.
    Run(MainArgs),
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
}

/// Which slice to compute and how.
#[derive(Debug, Clone, Args)]
pub struct SliceArgs {
    /// The paper's Example 1 or 2, or 3 (our four-branch case-1 slice).
    #[arg(long, value_name = "N", conflicts_with = "scene")]
    pub example: Option<u8>,
    /// A scene file (TOML, see assets/scenes/).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Override the grid resolution: NXxNY (2D) or NXxNYxNZ (3D), nodes per free axis.
    #[arg(long, value_name = "NXxNY")]
    pub grid: Option<String>,
    /// Emptiness test of R_σ: `fast` (ours) or `monte-carlo` (the paper's).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// n_t: Monte-Carlo samples per (node, branch) (the paper: 5000).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of every random draw.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Refuse grids whose estimated memory exceeds this (MiB).
    #[arg(long, value_name = "MIB", default_value_t = 4096)]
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
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// The robot description.
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// Options of `workspace`.
#[derive(Debug, Clone, Args)]
pub struct WorkspaceArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Output directory (created): summary.json, nodes.csv (nodes.bin for 3D).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Write nodes.csv also for a 3D slice (it can reach gigabytes).
    #[arg(long)]
    pub csv: bool,
}

/// Where the Rerun recording goes.
#[derive(Debug, Clone, Args)]
pub struct SinkArgs {
    /// Save the recording to an .rrd file (written to a temporary file, renamed at the end).
    #[arg(long, value_name = "FILE.rrd", conflicts_with_all = ["spawn", "connect"])]
    pub save: Option<PathBuf>,
    /// Start the `rerun` viewer (must be on PATH: pip install rerun-sdk==0.36.3) and stream to it.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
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
    #[arg(long, value_name = "X,Y[,Z]")]
    pub from: Option<String>,
    /// Goal position of foot B "x,y[,z]" in cm (default: the scene's).
    #[arg(long, value_name = "X,Y[,Z]")]
    pub to: Option<String>,
    /// Branch σ1 (case 1 only).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma1: Option<i8>,
    /// Branch σ2.
    #[arg(long, allow_negative_numbers = true)]
    pub sigma2: Option<i8>,
    /// Largest step along the path (cm).
    #[arg(long, value_name = "CM")]
    pub step: Option<f64>,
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
}

/// Parses "NXxNY" or "NXxNYxNZ".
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

impl SliceArgs {
    /// The scene, with the `--grid` override applied.
    pub fn scene(&self) -> Result<Scene> {
        let mut scene = match (&self.scene, self.example) {
            (Some(path), _) => Scene::from_file(path)?,
            (None, Some(n)) => Scene::example(n)?,
            (None, None) => Scene::example(1)?,
        };
        if let Some(text) = &self.grid {
            let counts = parse_grid(text)?;
            let free: Vec<usize> = (0..3)
                .filter(|&k| scene.slice.grid.axes[k].is_free())
                .collect();
            if counts.len() != free.len() {
                bail!(
                    "invalid --grid `{text}`: the scene has {} free axes, the option gives {}",
                    free.len(),
                    counts.len()
                );
            }
            for (k, n) in free.into_iter().zip(counts) {
                scene.slice.grid.axes[k].n = n;
            }
        }
        Ok(scene)
    }

    /// Engine options from the flags and the scene's defaults.
    pub fn options(&self, scene: &Scene) -> Result<Options> {
        let method = match (self.method, scene.search.method.as_deref()) {
            (Some(m), _) => m,
            (None, None | Some("fast")) => Method::Fast,
            (None, Some("monte-carlo")) => Method::MonteCarlo,
            (None, Some(other)) => {
                bail!("invalid `search.method` = `{other}`: expected `fast` or `monte-carlo`")
            }
        };
        let samples = self.samples.or(scene.search.samples).unwrap_or(5000);
        if samples == 0 {
            bail!("invalid --samples 0: at least one sample is needed");
        }
        if !(self.seed_spacing.is_finite() && self.seed_spacing > 0.0) {
            bail!(
                "invalid --seed-spacing {}: must be a positive length in cm",
                self.seed_spacing
            );
        }
        Ok(Options {
            method,
            samples,
            seed: self.seed.or(scene.search.seed).unwrap_or(1),
            max_memory: self.max_memory.saturating_mul(1 << 20),
            progress: !self.quiet && std::io::stderr().is_terminal(),
            seed_spacing: self.seed_spacing,
            local_samples: self.local_samples,
            seed_samples: self.seed_samples,
        })
    }
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Fk(args)) => {
            let robot = args.robot.load()?;
            let stdin = std::io::stdin().lock();
            script::run_lines(stdin, std::io::stdout().lock(), |l| {
                script::fk_line(&robot, l)
            })?;
            Ok(())
        }
        Some(Command::Ik(args)) => {
            let robot = args.robot.load()?;
            let stdin = std::io::stdin().lock();
            script::run_lines(stdin, std::io::stdout().lock(), |l| {
                script::ik_line(&robot, l)
            })?;
            Ok(())
        }
        Some(Command::Workspace(args)) => run_workspace(&args),
        Some(Command::Trajectory(args)) => crate::app::run_trajectory(&args),
        Some(Command::Run(args)) => crate::app::run_main(&args),
        None => crate::app::run_main(&cli.main),
    }
}

fn run_workspace(args: &WorkspaceArgs) -> Result<()> {
    let robot = args.slice.robot.load()?;
    let scene = args.slice.scene()?;
    let options = args.slice.options(&scene)?;
    workspace::output::create_dir(&args.out)?;
    let ws = workspace::compute(&robot, &scene.slice, &options)?;
    let csv = args.csv || ws.slice.grid.dimension() < 3;
    let files = workspace::output::write_all(&args.out, &ws, &robot, &scene.name, csv)?;
    if !args.slice.quiet {
        eprintln!("{}", crate::app::workspace_report(&ws, &scene.name));
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
