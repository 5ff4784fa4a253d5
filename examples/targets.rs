//! Issue 21's targets as whole-process ratios measured in one run: each
//! job is `hyrecro workspace` in its own process (what a user waits for:
//! start-up, the scene, the engine, summary.json and nodes.parquet), and
//! each ratio compares jobs of the same round. Rounds interleave every job
//! (the machine's speed drifts); the table gives medians, and the peak
//! resident memory of the last round when `/usr/bin/time` is there.
//!
//!     cargo run --release --example targets               # 3 rounds
//!     cargo run --release --example targets -- --rounds 1 --skip-certified
//!
//! The baseline is the paper's method, Monte Carlo (n_t = 5000), on the
//! 200² slice of Example 1, robot alone (with its beam for the structure's
//! ratios).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use clap::Parser;

#[derive(Parser, Debug)]
struct Args {
    /// Rounds of every job.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// Leave out the certified jobs (the slowest).
    #[arg(long)]
    skip_certified: bool,
}

/// A job: its name and `hyrecro workspace` arguments.
struct Job {
    name: &'static str,
    args: Vec<String>,
}

fn job(name: &'static str, args: &[&str]) -> Job {
    Job {
        name,
        args: args.iter().map(|s| s.to_string()).collect(),
    }
}

/// The `hyrecro` binary next to this example (target/release).
fn binary() -> PathBuf {
    std::env::current_exe()
        .expect("own path")
        .parent()
        .and_then(Path::parent)
        .map(|p| p.join("hyrecro"))
        .expect("target/release")
}

/// Runs `job` once: (seconds, peak RSS in MiB if measured).
fn run(job: &Job, out: &Path) -> (f64, Option<f64>) {
    let time = Path::new("/usr/bin/time");
    let mut cmd = if time.exists() {
        let mut c = Command::new(time);
        c.args(["-f", "%M"]).arg(binary());
        c
    } else {
        Command::new(binary())
    };
    cmd.arg("workspace")
        .args(&job.args)
        .args(["--quiet", "--out"])
        .arg(out);
    let start = Instant::now();
    let output = cmd.output().expect("hyrecro runs");
    let seconds = start.elapsed().as_secs_f64();
    assert!(
        output.status.success(),
        "{}: {}",
        job.name,
        String::from_utf8_lossy(&output.stderr)
    );
    let rss = String::from_utf8_lossy(&output.stderr)
        .lines()
        .last()
        .and_then(|l| l.trim().parse::<f64>().ok())
        .map(|kb| kb / 1024.0);
    (seconds, rss)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args = Args::parse();
    let volume = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/example1_volume.toml"
    );
    let stack = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/example1_sweep_z.toml"
    );
    let mut jobs = vec![
        job(
            "Monte Carlo, Example 1 200², robot alone",
            &[
                "--example",
                "1",
                "--no-structure",
                "--method",
                "monte-carlo",
            ],
        ),
        job(
            "Monte Carlo, Example 1 200², with the beam",
            &["--example", "1", "--method", "monte-carlo"],
        ),
        job("fast, Example 1 200², with the beam", &["--example", "1"]),
        job(
            "fast, volume 200³, robot alone",
            &["--scene", volume, "--no-structure"],
        ),
        job("fast, volume 200³, with the beam", &["--scene", volume]),
        job(
            "fast, stack 200×200×72, robot alone",
            &["--scene", stack, "--no-structure"],
        ),
    ];
    if !args.skip_certified {
        jobs.extend([
            job(
                "certified, Example 1 200², with the beam",
                &["--example", "1", "--method", "certified"],
            ),
            job(
                "Monte Carlo, Example 2 200², with the beam",
                &["--example", "2", "--method", "monte-carlo"],
            ),
            job(
                "certified, Example 2 200², with the beam",
                &["--example", "2", "--method", "certified"],
            ),
        ]);
    }
    let dir = tempfile::tempdir().expect("a temporary directory");
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); jobs.len()];
    let mut rss: Vec<Option<f64>> = vec![None; jobs.len()];
    for round in 0..args.rounds {
        for (k, j) in jobs.iter().enumerate() {
            let (t, m) = run(j, &dir.path().join(format!("{round}-{k}")));
            eprintln!("round {round}: {} {t:.2} s", j.name);
            times[k].push(t);
            rss[k] = m;
        }
    }
    let machine = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!(
        "machine: {machine} logical CPUs; medians of {} rounds\n",
        args.rounds
    );
    println!("| job | whole process (s) | peak RSS (MiB) |");
    println!("|---|---|---|");
    let medians: Vec<f64> = times.iter().map(|t| median(t.clone())).collect();
    for (k, j) in jobs.iter().enumerate() {
        let m = rss[k].map_or("–".to_string(), |m| format!("{m:.0}"));
        println!("| {} | {:.2} | {m} |", j.name, medians[k]);
    }
    // Ratios per round, then their median: each compares one moment.
    let ratio = |a: usize, b: usize| {
        median(
            (0..args.rounds)
                .map(|r| times[a][r] / times[b][r])
                .collect(),
        )
    };
    println!("\n| target | ratio (median over rounds) | target |");
    println!("|---|---|---|");
    let rows = [
        (
            "volume 200³, robot alone / Monte Carlo slice",
            3,
            0,
            "≤ 1.0",
        ),
        (
            "volume 200³, with the beam / Monte Carlo slice (robot alone)",
            4,
            0,
            "≤ 1.3",
        ),
        ("stack 200×200×72 / Monte Carlo slice", 5, 0, "≤ 0.65"),
        ("Monte Carlo / fast, Example 1 with the beam", 1, 2, "≥ 100"),
    ];
    for (name, a, b, target) in rows {
        println!("| {name} | {:.2} | {target} |", ratio(a, b));
    }
    if !args.skip_certified {
        println!(
            "| certified / Monte Carlo, Example 1 with the beam | {:.2} | < 1 |",
            ratio(6, 1)
        );
        println!(
            "| certified / Monte Carlo, Example 2 with the beam | {:.2} | < 1 |",
            ratio(8, 7)
        );
    }
}
