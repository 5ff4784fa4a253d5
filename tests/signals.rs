//! A command stopped by a signal (Ctrl-C, SIGTERM as Slurm's scancel
//! sends, SIGHUP) exits with status 130 and leaves neither an output nor
//! a temporary file beside one: outputs appear only once complete.
#![cfg(unix)]

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The temporary files (`.hyrecro-*`) in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|name| name.starts_with(".hyrecro-"))
        .collect()
}

#[test]
fn a_climb_stopped_by_a_signal_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    // The shipped robot four times as strong: its start stance on the long
    // beam holds under the file's gravity, and the search then runs for
    // minutes (docs/benchmarks.md, "Climbs under gravity").
    let robot = common::robot_times(dir.path(), 4.0);
    let structure = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/structures/long_beam.toml"
    );
    let (json, rrd) = (dir.path().join("climb.json"), dir.path().join("climb.rrd"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(["climb", "--quiet", "--structure", structure, "--robot"])
        .arg(&robot)
        .arg("--out")
        .arg(&json)
        .arg("--save")
        .arg(&rrd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The recording's temporary file is made before the search starts.
    let deadline = Instant::now() + Duration::from_secs(60);
    while temporaries(dir.path()).is_empty() {
        assert!(child.try_wait().unwrap().is_none(), "the climb ended first");
        assert!(Instant::now() < deadline, "no temporary file within 60 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("still running 30 s after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert_eq!(temporaries(dir.path()), Vec::<String>::new());
    assert!(
        !json.exists() && !rrd.exists(),
        "no output of a stopped climb"
    );
}
