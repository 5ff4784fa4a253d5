//! Issue 21's first target, writing against the engine: the 200³ volume of
//! Example 1 (`assets/scenes/example1_volume.toml`, robot alone, fast
//! method) computed once, then its node table written into memory several
//! times — nodes.parquet, and nodes.bin for comparison — each with its wall
//! and CPU time (all threads, from /proc/self/stat) against the engine's.
//!
//!     cargo run --release --example writer_bench
//!     cargo run --release --example writer_bench -- --runs 5 --structure

use std::time::Instant;

use clap::Parser;
use hyrecro::workspace::{write_nodes_bin, write_nodes_parquet};
use hyrecro::{Robot, Scene, Workspace, compute};

#[derive(Parser, Debug)]
struct Args {
    /// Writes of each table (the median is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Keep the scene's beam (the table's rows are the same; the engine
    /// then runs twice).
    #[arg(long)]
    structure: bool,
}

/// CPU time of this process so far (user + system, all threads; s), if
/// /proc is there.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name in parentheses; utime and stime are
    // the 14th and 15th fields of the line.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // Clock ticks of USER_HZ, 100 a second on Linux.
    Some(ticks / 100.0)
}

/// (wall s, CPU s, bytes) of `write`, each the median of `runs`.
fn measure(runs: usize, write: impl Fn(&mut Vec<u8>)) -> (f64, Option<f64>, usize) {
    let mut walls = Vec::new();
    let mut cpus = Vec::new();
    let mut bytes = 0;
    for _ in 0..runs.max(1) {
        let mut out = Vec::new();
        let cpu = cpu_seconds();
        let start = Instant::now();
        write(&mut out);
        walls.push(start.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu, cpu_seconds()) {
            cpus.push(b - a);
        }
        bytes = out.len();
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let cpu = (!cpus.is_empty()).then(|| median(cpus));
    (median(walls), cpu, bytes)
}

fn row(name: &str, (wall, cpu, bytes): (f64, Option<f64>, usize), engine: f64) {
    let cpu = cpu.map_or("–".to_string(), |c| format!("{c:.2}"));
    println!(
        "| {name} | {wall:.2} | {cpu} | {:.2} | {:.1} |",
        wall / engine,
        bytes as f64 / 1e6
    );
}

fn main() {
    let args = Args::parse();
    let robot = Robot::default();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/example1_volume.toml"
    );
    let scene = Scene::from_file(std::path::Path::new(path)).expect("the volume's scene");
    let slice = if args.structure {
        scene.slice.clone()
    } else {
        scene.slice.without_structure()
    };
    let ws: Workspace = compute(&robot, &slice, &scene.options()).expect("computes");
    let engine = ws.elapsed.as_secs_f64();
    let rows = ws.slice.grid.len() * ws.branches.len();
    let machine = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!(
        "{} ({}), {rows} rows; engine {engine:.2} s; {machine} logical CPUs; medians of {} writes\n",
        scene.name,
        if args.structure {
            "with its structure"
        } else {
            "robot alone"
        },
        args.runs
    );
    println!("| table | wall (s) | CPU (s) | wall / engine | MB |");
    println!("|---|---|---|---|---|");
    let parquet = measure(args.runs, |out| {
        write_nodes_parquet(out, &ws, &robot).expect("in memory")
    });
    row("nodes.parquet", parquet, engine);
    let bin = measure(args.runs, |out| {
        write_nodes_bin(out, &ws).expect("in memory")
    });
    row("nodes.bin", bin, engine);
}
