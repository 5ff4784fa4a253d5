//! The sweep's Slurm job array, for real: a one-node cluster started on
//! this machine (`examples/slurm/local-cluster.sh`), `sbatch --array=0-3`
//! of `examples/slurm/sweep.sbatch`, the merge job with
//! `--dependency=afterok`, and the merged tables byte-identical to a
//! single-process sweep. Then the recovery: one task of a second array
//! cancelled (`scancel JOB_2`), the merge job fails naming the missing
//! shard and printing the `sbatch --array=2 …` line, the test runs that
//! line as printed, and the merge after it is byte-identical too. The
//! daemons are stopped by their pid files.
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
    recover_a_cancelled_task(d, &conf, bin);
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

/// A second array, held until one of its tasks is cancelled; the merge job
/// (after the array, whatever became of it) fails, naming shard 2/4 and
/// printing the line that re-runs it; that line, run as printed from where
/// the array was submitted, and a merge job after it give the single run.
fn recover_a_cancelled_task(d: &Path, conf: &Path, bin: &str) {
    let out = d.join("recovery");
    std::fs::create_dir_all(&out).unwrap();
    // The printed line names examples/slurm/sweep.sbatch as the user
    // submitted it, from a checkout: here, one beside the outputs.
    std::os::unix::fs::symlink(manifest().join("examples"), out.join("examples")).unwrap();
    let env = |c: &mut Command| {
        c.env("SLURM_CONF", conf)
            .env("HYRECRO", bin)
            .current_dir(&out);
    };
    let cmd = |program: &str| {
        let mut c = Command::new(program);
        env(&mut c);
        c
    };
    let array = run(cmd("sbatch")
        .args(["--parsable", "--hold", "--array=0-3"])
        .arg("examples/slurm/sweep.sbatch")
        .arg(&out)
        .args(SWEEP));
    let job = array.split(';').next().unwrap().to_string();
    run(cmd("scancel").arg(format!("{job}_2")));
    run(cmd("scontrol").args(["release", &job]));
    let merge = cmd("sbatch")
        .args([
            "--parsable",
            "--wait",
            &format!("--dependency=afterany:{job}"),
        ])
        .arg("examples/slurm/merge.sbatch")
        .arg(&out)
        .output()
        .unwrap();
    let merge_job = String::from_utf8_lossy(&merge.stdout).trim().to_string();
    assert!(
        !merge.status.success(),
        "the merge must fail with a shard missing"
    );
    let log = std::fs::read_to_string(out.join(format!("hyrecro-merge-{merge_job}.out")))
        .unwrap_or_else(|e| panic!("the merge job's log: {e}"));
    eprintln!("the merge job's log:\n{log}");
    assert!(log.contains("missing shard(s) 2/4"), "{log}");
    assert!(!out.join("merged").exists(), "nothing merged");
    let line = log
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("sbatch --array="))
        .unwrap_or_else(|| panic!("no sbatch line in: {log}"));
    assert!(
        line.starts_with(
            "sbatch --array=2 --export=ALL,HYRECRO_SHARDS=4 examples/slurm/sweep.sbatch "
        ),
        "{line}"
    );
    let submitted = run(cmd("sh").args(["-c", line]));
    let rerun = submitted
        .rsplit(' ')
        .next()
        .filter(|id| id.bytes().all(|b| b.is_ascii_digit()))
        .unwrap_or_else(|| panic!("not a job id: {submitted}"))
        .to_string();
    run(cmd("sbatch")
        .args([
            "--parsable",
            "--wait",
            &format!("--dependency=afterok:{rerun}"),
        ])
        .arg("examples/slurm/merge.sbatch")
        .arg(&out));
    files_equal(&d.join("single"), &out.join("merged"));
}
