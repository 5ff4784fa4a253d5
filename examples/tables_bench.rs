//! Benchmark of the node table (`docs/tables.md`): for Example 1 at
//! 200×200 (fast method), the engine's time against writing nodes.parquet
//! and nodes.csv (in memory, medians of 5), and the whole-process time of
//! `hyrecro workspace` with the fast method against Monte Carlo — the
//! user's ratio, not only the engine's.
//!
//! `cargo run --release --example tables_bench`

use std::process::Command;
use std::time::Instant;

use hyrecro::workspace::{write_nodes_csv, write_nodes_parquet};
use hyrecro::{Robot, Scene, compute};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn timed<T>(f: impl Fn() -> T) -> (T, f64) {
    let start = Instant::now();
    let out = f();
    (out, start.elapsed().as_secs_f64())
}

fn main() {
    let robot = Robot::default();
    let scene = Scene::example(1).expect("embedded scene");
    let mut engine = Vec::new();
    let mut parquet = Vec::new();
    let mut csv = Vec::new();
    let (mut parquet_bytes, mut csv_bytes) = (0, 0);
    for _ in 0..5 {
        let (ws, t) = timed(|| compute(&robot, &scene.slice, &scene.options()).expect("computes"));
        engine.push(t);
        let (bytes, t) = timed(|| {
            let mut out = Vec::new();
            write_nodes_parquet(&mut out, &ws, &robot).expect("in memory");
            out.len()
        });
        parquet.push(t);
        parquet_bytes = bytes;
        let (bytes, t) = timed(|| {
            let mut out = Vec::new();
            write_nodes_csv(&mut out, &ws, &robot).expect("in memory");
            out.len()
        });
        csv.push(t);
        csv_bytes = bytes;
    }
    println!("Example 1, 200×200, fast method, with its beam; medians of 5\n");
    println!("| step | time (s) | size |");
    println!("|---|---|---|");
    println!("| engine (`compute`) | {:.4} | |", median(engine));
    println!(
        "| nodes.parquet | {:.4} | {:.2} MB |",
        median(parquet),
        parquet_bytes as f64 / 1e6
    );
    println!(
        "| nodes.csv | {:.4} | {:.2} MB |",
        median(csv),
        csv_bytes as f64 / 1e6
    );
    let bin = std::env::current_exe()
        .expect("own path")
        .parent()
        .and_then(|p| p.parent())
        .map(|p| p.join("hyrecro"))
        .expect("target/release");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let process = |method: &str, extra: &[&str]| {
        median(
            (0..3)
                .map(|_| {
                    let start = Instant::now();
                    let status = Command::new(&bin)
                        .args(["workspace", "--example", "1", "--quiet", "--method", method])
                        .args(extra)
                        .arg("--out")
                        .arg(dir.path())
                        .status()
                        .expect("hyrecro runs (cargo build --release first)");
                    assert!(status.success());
                    start.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    println!("\nwhole process, `hyrecro workspace --example 1` (medians of 3)\n");
    println!("| method, table | time (s) |");
    println!("|---|---|");
    let fast = process("fast", &[]);
    let fast_csv = process("fast", &["--csv"]);
    let mc = process("monte-carlo", &[]);
    println!("| fast, nodes.parquet | {fast:.3} |");
    println!("| fast, nodes.parquet + nodes.csv | {fast_csv:.3} |");
    println!("| monte-carlo, nodes.parquet | {mc:.3} |");
    println!(
        "\nthe user's ratio (Monte Carlo / fast, whole processes): {:.0}×",
        mc / fast
    );
}
