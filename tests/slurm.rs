//! The sweep's Slurm job array, for real: a one-node cluster started on
//! this machine (`examples/slurm/local-cluster.sh`), `sbatch --array=0-3`
//! of `examples/slurm/sweep.sbatch`, the merge job with
//! `--dependency=afterok`, and the merged tables byte-identical to a
//! single-process sweep; the daemons are stopped by their pid files.
//!
//! Needs root and Debian's `slurm-wlm` and `munge` (`.ci/run` installs them
//! and sets `HYRECRO_REQUIRE_SLURM=1`, so that CI never skips it); without
//! them the test says so and passes.

use std::path::{Path, PathBuf};
use std::process::Command;

const SWEEP: [&str; 10] = [
    "--example",
    "1",
    "--example",
    "3",
    "--grid",
    "21x13",
    "--vary",
    "geometry.t=12:18:4",
    "--vary",
    "actuators.stroke=7.5,-1",
];

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Stops the cluster when the test ends, however it ends.
struct Cluster(PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(manifest().join("examples/slurm/local-cluster.sh"))
            .arg("stop")
            .arg(&self.0)
            .status();
    }
}

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

fn files_equal(a: &Path, b: &Path) {
    for f in ["sweep.parquet", "sweep.csv"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f}: the Slurm sweep differs from the single-process one"
        );
    }
}

#[test]
fn a_job_array_and_its_merge_equal_the_single_run() {
    let required = std::env::var_os("HYRECRO_REQUIRE_SLURM").is_some();
    let tools = ["slurmctld", "slurmd", "sbatch", "munged", "runuser"];
    if let Some(missing) = tools.iter().find(|t| !have(t)) {
        assert!(
            !required,
            "{missing} not found: install slurm-wlm and munge (as .ci/run does)"
        );
        eprintln!(
            "skipped: {missing} not found (apt-get install slurm-wlm munge, as .ci/run does)"
        );
        return;
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"));
    if !root {
        assert!(!required, "the local cluster's daemons need root");
        eprintln!("skipped: the local cluster's daemons need root");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = env!("CARGO_BIN_EXE_hyrecro");
    run(Command::new(bin)
        .arg("sweep")
        .args(SWEEP)
        .args(["--quiet", "--out"])
        .arg(d.join("single")));
    let state = d.join("cluster");
    let cluster = Cluster(state.clone());
    run(
        Command::new(manifest().join("examples/slurm/local-cluster.sh"))
            .arg("start")
            .arg(&state)
            .env("SLURMCTLD_PORT", "6917")
            .env("SLURMD_PORT", "6918"),
    );
    let conf = state.join("slurm.conf");
    let out = d.join("slurm");
    std::fs::create_dir_all(&out).unwrap();
    let sbatch = || {
        let mut c = Command::new("sbatch");
        c.env("SLURM_CONF", &conf)
            .env("HYRECRO", bin)
            .current_dir(&out);
        c
    };
    let array = run(sbatch()
        .args(["--parsable", "--array=0-3"])
        .arg(manifest().join("examples/slurm/sweep.sbatch"))
        .arg(&out)
        .args(SWEEP));
    let job = array.split(';').next().unwrap().to_string();
    run(sbatch()
        .args([
            "--parsable",
            "--wait",
            &format!("--dependency=afterok:{job}"),
        ])
        .arg(manifest().join("examples/slurm/merge.sbatch"))
        .arg(&out));
    let shards: Vec<String> = std::fs::read_dir(out.join("shards"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(shards.len(), 4, "{shards:?}");
    files_equal(&d.join("single"), &out.join("merged"));
    drop(cluster);
    for pid in ["slurmctld.pid", "slurmd.pid"] {
        let pid = std::fs::read_to_string(state.join(pid)).unwrap_or_default();
        let pid = pid.trim();
        if !pid.is_empty() {
            // Gone (or a zombie nobody reaps) within 10 s of the stop.
            let gone = (0..100).any(|_| {
                std::thread::sleep(std::time::Duration::from_millis(100));
                match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
                    Err(_) => true,
                    Ok(stat) => stat
                        .rsplit(')')
                        .next()
                        .is_some_and(|r| r.trim_start().starts_with('Z')),
                }
            });
            assert!(gone, "daemon {pid} still running");
        }
    }
}
