//! Benchmark of a 100-design sweep (`docs/sweeps.md`): one process against
//! four Slurm array tasks and the merge job on a one-node cluster started
//! here (`examples/slurm/local-cluster.sh`, needs root, slurm-wlm, munge),
//! in the same run; the merged table is checked byte-identical.
//!
//! `cargo build --release && cargo run --release --example sweep_bench [-- --grid 200x200]`

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let grid = args
        .iter()
        .position(|a| a == "--grid")
        .and_then(|k| args.get(k + 1).cloned())
        .unwrap_or_else(|| "200x200".into());
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let bin = root.join("target/release/hyrecro");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let d = dir.path();
    let sweep: Vec<String> = [
        "--example",
        "1",
        "--grid",
        &grid,
        "--vary",
        "geometry.t=12:20:10",
        "--vary",
        "limits.phi_max_deg=60:90:10",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let start = Instant::now();
    let ok = Command::new(&bin)
        .arg("sweep")
        .args(&sweep)
        .args(["--quiet", "--out"])
        .arg(d.join("single"))
        .status()
        .expect("hyrecro (cargo build --release first)");
    assert!(ok.success());
    let single = start.elapsed().as_secs_f64();
    let script = root.join("examples/slurm/local-cluster.sh");
    let state = d.join("cluster");
    let up = Command::new(&script)
        .arg("start")
        .arg(&state)
        .status()
        .expect("bash");
    assert!(
        up.success(),
        "the local cluster did not start (root, slurm-wlm, munge?)"
    );
    let conf = state.join("slurm.conf");
    let out = d.join("slurm");
    std::fs::create_dir_all(&out).unwrap();
    let sbatch = || {
        let mut c = Command::new("sbatch");
        c.env("SLURM_CONF", &conf)
            .env("HYRECRO", &bin)
            .current_dir(&out);
        c
    };
    let start = Instant::now();
    let array = sbatch()
        .args(["--parsable", "--array=0-3"])
        .arg(root.join("examples/slurm/sweep.sbatch"))
        .arg(&out)
        .args(&sweep)
        .output()
        .expect("sbatch");
    let job = String::from_utf8_lossy(&array.stdout).trim().to_string();
    let merged = sbatch()
        .args([
            "--parsable",
            "--wait",
            &format!("--dependency=afterok:{job}"),
        ])
        .arg(root.join("examples/slurm/merge.sbatch"))
        .arg(&out)
        .status()
        .expect("sbatch");
    let slurm = start.elapsed().as_secs_f64();
    let _ = Command::new(&script).arg("stop").arg(&state).status();
    assert!(merged.success());
    let same = std::fs::read(d.join("single/sweep.parquet")).unwrap()
        == std::fs::read(out.join("merged/sweep.parquet")).unwrap();
    println!(
        "100 designs × Example 1 at {grid}, {} CPUs\n",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!("| run | wall time (s) |");
    println!("|---|---|");
    println!("| one process | {single:.2} |");
    println!("| Slurm: 4 array tasks + merge job | {slurm:.2} |");
    println!("\nmerged table byte-identical to the single run: {same}");
}
