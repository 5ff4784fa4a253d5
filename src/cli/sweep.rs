//! `hyrecro sweep` and `hyrecro merge`: their arguments become a
//! [`SweepSpec`] (or shard paths), the library runs or merges the sweep,
//! and this reports on the terminal and writes the recording.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use hyrecro::files::create_dir;
use hyrecro::logging::{self, Recorder};
use hyrecro::sweep::{self, Design, DesignSet, SweepRow, SweepScene, SweepSpec, Vary};
use hyrecro::{Error, Key, Scene};

use super::{EngineArgs, RobotArgs, apply_grid};

/// Options of `merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// Output directory (created).
    #[arg(value_name = "OUT")]
    pub out: PathBuf,
    /// The shard files (shard-K-of-N.json), or directories of them (every
    /// shard-*-of-*.json inside, e.g. the array's output directory).
    #[arg(value_name = "SHARDS", required = true)]
    pub shards: Vec<PathBuf>,
    /// No report on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Options of `sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// A scene of the paper (1, 2) or ours (3); repeat for several.
    #[arg(long = "example", value_name = "N")]
    pub examples: Vec<u8>,
    /// A scene file (TOML); repeat for several.
    #[arg(long = "scene", value_name = "FILE")]
    pub scenes: Vec<PathBuf>,
    /// A varied key of the robot file: KEY=FROM:TO:COUNT (COUNT values,
    /// ends included) or KEY=A,B,C, e.g. geometry.t=12:20:9 or
    /// limits.phi_max_deg=60,75,90; repeat for several keys.
    #[arg(long = "vary", value_name = "KEY=RANGE", required = true)]
    pub vary: Vec<String>,
    /// Instead of the full factorial, N designs drawn uniformly within
    /// each key's range (seeded by --seed).
    #[arg(long, value_name = "N")]
    pub random_designs: Option<usize>,
    /// Compute only shard K of N (designs k with k mod N = K, the same
    /// designs and seeds as a single run) and write DIR/shard-K-of-N.json
    /// for `hyrecro merge` (e.g. one Slurm array task each).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Grid NXxNY of every scene [default: each scene's].
    #[arg(long, value_name = "NXxNY")]
    pub grid: Option<String>,
    /// The robot alone: the scenes' beams are not obstacles.
    #[arg(long)]
    pub no_structure: bool,
    /// Gravity, over every scene's.
    #[command(flatten)]
    pub gravity: super::args::GravityArgs,
    /// The method and its budgets.
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory (created): sweep.parquet, sweep.csv, sweep.rrd (or,
    /// with --shard, shard-K-of-N.json).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Result cache: a (design, scene) computed before with the same
    /// robot, scene, method, grid, seed, options and crate version is read
    /// back (entries are checksummed; a corrupt one is recomputed).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    /// No per-design lines and no report on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
    /// The base robot description.
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// A sweep library error about one of its values, renamed after the flag
/// that sets it (`vary` → `--vary`); the robot file's fields keep their
/// names.
fn as_sweep_flag(e: Error) -> Error {
    let flag = |field: &str| match field {
        "vary" => Some("--vary"),
        "shard" => Some("--shard"),
        "scenes" => Some("--example`/`--scene"),
        _ => None,
    };
    match e {
        Error::Invalid { key, reason } => Error::Invalid {
            key: match key.as_name().and_then(flag) {
                Some(flag) => Key::from(flag),
                None => key,
            },
            reason,
        },
        other => other,
    }
}

/// The sweep's per-design lines and cache reports on stderr.
struct Report<'a> {
    quiet: bool,
    varies: &'a [Vary],
}

impl sweep::Observer for Report<'_> {
    fn design(&self, position: usize, total: usize, design: &Design) {
        if !self.quiet {
            let values: Vec<String> = self
                .varies
                .iter()
                .zip(&design.values)
                .map(|(v, x)| format!("{} = {x}", v.key))
                .collect();
            eprintln!("design {}/{total}: {}", position + 1, values.join(", "));
        }
    }

    fn corrupt_entry(&self, why: &str) {
        if !self.quiet {
            eprintln!("cache: recomputing a bad entry ({why})");
        }
    }
}

/// The library's spec of the sweep the flags describe.
fn spec(args: &SweepArgs) -> Result<SweepSpec> {
    let mut scenes = Vec::new();
    for &n in &args.examples {
        scenes.push(Scene::example(n)?);
    }
    for path in &args.scenes {
        scenes.push(Scene::from_file(path)?);
    }
    let mut sweep_scenes = Vec::new();
    for mut scene in scenes {
        if args.no_structure {
            scene.slice = scene.slice.without_structure();
        }
        if let Some(text) = &args.grid {
            apply_grid(&mut scene, text)?;
        }
        scene.slice.gravity = args.gravity.apply(scene.slice.gravity)?;
        let options = args.engine.options(&scene)?;
        sweep_scenes.push(SweepScene { scene, options });
    }
    let varies = args
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<hyrecro::Result<Vec<_>>>()
        .map_err(as_sweep_flag)?;
    let (base_robot, base_origin) = match &args.robot.robot {
        Some(path) => (
            std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?,
            path.display().to_string(),
        ),
        None => (
            hyrecro::robot::DEFAULT_ROBOT_TOML.to_string(),
            "the default robot".to_string(),
        ),
    };
    let designs = match args.random_designs {
        Some(count) => DesignSet::Random {
            count,
            seed: args.engine.seed.unwrap_or(1),
        },
        None => DesignSet::Factorial,
    };
    let shard = args
        .shard
        .as_deref()
        .map(sweep::Shard::parse)
        .transpose()
        .map_err(as_sweep_flag)?;
    Ok(SweepSpec {
        scenes: sweep_scenes,
        varies,
        designs,
        base_robot,
        base_origin,
        shard,
        cache: args.cache.clone(),
    })
}

/// This process's `hyrecro sweep` arguments without `--shard`, `--out`
/// and `--quiet`: what a shard file records for re-running it.
fn rerun_args() -> Vec<String> {
    let mut args: Vec<String> = std::env::args_os()
        .skip(1)
        .map(|a| a.to_string_lossy().to_string())
        .collect();
    if let Some(k) = args.iter().position(|a| a == "sweep") {
        args.remove(k);
    }
    let mut kept = Vec::new();
    let mut words = args.into_iter();
    while let Some(word) = words.next() {
        match word.as_str() {
            "--shard" | "--out" => {
                words.next();
            }
            "--quiet" | "-q" => {}
            w if w.starts_with("--shard=") || w.starts_with("--out=") => {}
            _ => kept.push(word),
        }
    }
    kept
}

/// `hyrecro sweep`: every design over every scene, one table (or, with
/// `--shard`, one shard file).
pub fn run_sweep(args: &SweepArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let spec = spec(args)?;
    let report = Report {
        quiet: args.quiet,
        varies: &spec.varies,
    };
    let run = sweep::run(&spec, &report).map_err(as_sweep_flag)?;
    create_dir(&args.out)?;
    if let Some(mut file) = run.shard_file(&spec) {
        file.command = rerun_args();
        let path = file.write(&args.out)?;
        if !args.quiet {
            eprintln!(
                "wrote {} ({:.2} s)",
                path.display(),
                start.elapsed().as_secs_f64()
            );
        }
        return Ok(());
    }
    let written = write_sweep_outputs(&args.out, &spec.varies, &run.rows)?;
    if !args.quiet {
        eprintln!(
            "{} designs × {} scenes in {:.2} s ({} invalid{})",
            run.designs.len(),
            spec.scenes.len(),
            start.elapsed().as_secs_f64(),
            run.invalid(),
            if spec.cache.is_some() {
                format!(", {} from the cache", run.hits)
            } else {
                String::new()
            }
        );
        for f in written {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// Writes a sweep's DIR/sweep.parquet and DIR/sweep.csv (the library's
/// tables) and DIR/sweep.rrd (the metrics over each key, the heat maps);
/// returns their paths.
fn write_sweep_outputs(dir: &Path, varies: &[Vary], rows: &[SweepRow]) -> Result<Vec<PathBuf>> {
    let mut written = sweep::write_tables(dir, varies, rows)?;
    let rrd = dir.join("sweep.rrd");
    let recorder = Recorder::new(&hyrecro::logging::Sink::Save(rrd.clone()))?;
    logging::sweep::log_sweep(&recorder.rec, varies, rows)?;
    recorder.finish()?;
    written.push(rrd);
    Ok(written)
}

/// `hyrecro merge`: the shards of a sweep into its tables; nothing is
/// written unless every shard is there and sound.
pub fn run_merge(args: &MergeArgs) -> Result<()> {
    let merged = sweep::merge_paths(&args.shards)?;
    let columns = sweep::keys_as_columns(&merged.keys);
    create_dir(&args.out)?;
    let written = write_sweep_outputs(&args.out, &columns, &merged.rows)?;
    if !args.quiet {
        eprintln!(
            "merged {} shards, {} rows",
            merged.shards,
            merged.rows.len()
        );
        for f in written {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
