//! `hyrecro fk` / `hyrecro ik` as JSON lines, and the CLI's error handling.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

fn run(args: &[&str], input: &str) -> (Vec<Value>, String, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let lines = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (
        lines,
        String::from_utf8(out.stderr).unwrap(),
        out.status.success(),
    )
}

#[test]
fn fk_then_ik_round_trips_and_malformed_lines_get_errors() {
    let input = concat!(
        r#"{"phi1_a":10,"phi2_a":-5,"psi_a":60,"theta_a":0,"phi1_b":3,"phi2_b":2,"psi_b":58,"theta_b":0}"#,
        "\n",
        "not json\n",
        r#"{"phi1_a":10}"#,
        "\n",
        r#"{"phi1_a":20,"phi2_a":-5,"psi_a":60,"theta_a":30,"phi1_b":3,"phi2_b":2,"psi_b":58,"theta_b":-40}"#,
        "\n",
    );
    let (out, _, ok) = run(&["fk"], input);
    assert!(ok);
    assert_eq!(out.len(), 4);
    for k in [1, 2] {
        assert!(
            out[k]["error"].as_str().unwrap().contains("malformed"),
            "{}",
            out[k]
        );
    }
    let first = &out[0];
    for key in [
        "rotation",
        "position",
        "joints",
        "limits_ok",
        "interference",
        "pairs",
        "min_separation",
        "sigma1",
        "sigma2",
    ] {
        assert!(first.get(key).is_some(), "missing {key} in {first}");
    }
    assert_eq!(first["sigma1"], 0, "R has r33 = 1: case 2");
    assert_eq!(first["limits_ok"], true);
    let joints = &first["joints"];
    for key in [
        "u1_a", "v1_a", "u2_a", "v2_a", "u1_b", "v1_b", "u2_b", "v2_b", "theta_a", "theta_b",
    ] {
        let v = joints[key].as_f64().unwrap();
        if key.starts_with('u') || key.starts_with('v') {
            assert!((19.0..=26.5).contains(&v), "{key} = {v}");
        }
    }
    // Feed the poses back to ik on the reported branch with the same decision variables.
    let mut ik_input = String::new();
    for (k, phi1_b, psi_b, alpha_b) in [(0usize, 3.0, 58.0, 5.0), (3, 3.0, 58.0, 5.0)] {
        let o = &out[k];
        ik_input += &serde_json::json!({
            "rotation": o["rotation"], "position": o["position"],
            "sigma1": o["sigma1"], "sigma2": o["sigma2"],
            "phi1_b": phi1_b, "psi_b": psi_b, "alpha_b": alpha_b,
        })
        .to_string();
        ik_input.push('\n');
    }
    ik_input += r#"{"rotation":[[1,0.2,0],[0,1,0],[0,0,1]],"position":[0,0,0],"sigma2":1,"phi1_b":0,"psi_b":60,"alpha_b":0}"#;
    ik_input += "\n";
    ik_input += r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"position":[0,0,40],"sigma2":1,"phi1_b":0,"psi_b":60,"alpha_b":0}"#;
    ik_input += "\n";
    ik_input += r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"position":[0,0,0],"sigma2":1,"phi1_b":0,"psi_b":60}"#;
    ik_input += "\n";
    let (back, _, ok) = run(&["ik"], &ik_input);
    assert!(ok);
    let expected = [
        (10.0, -5.0, 60.0, 0.0, 3.0, 2.0, 58.0, 0.0),
        (20.0, -5.0, 60.0, 30.0, 3.0, 2.0, 58.0, -40.0),
    ];
    for (k, e) in expected.iter().enumerate() {
        let b = &back[k];
        let got = [
            b["phi1_a"].as_f64().unwrap(),
            b["phi2_a"].as_f64().unwrap(),
            b["psi_a"].as_f64().unwrap(),
            b["theta_a"].as_f64().unwrap(),
            b["phi1_b"].as_f64().unwrap(),
            b["phi2_b"].as_f64().unwrap(),
            b["psi_b"].as_f64().unwrap(),
            b["theta_b"].as_f64().unwrap(),
        ];
        let want = [e.0, e.1, e.2, e.3, e.4, e.5, e.6, e.7];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "line {k}: {got:?} vs {want:?}");
        }
        assert!(b.get("limits_ok").is_some() && b.get("interference").is_some());
    }
    assert!(
        back[2]["error"].as_str().unwrap().contains("orthonormal"),
        "{}",
        back[2]
    );
    assert!(
        back[3]["error"].as_str().unwrap().contains("sin theta_a"),
        "{}",
        back[3]
    );
    assert!(
        back[4]["error"].as_str().unwrap().contains("alpha_b"),
        "{}",
        back[4]
    );
}

#[test]
fn ik_reports_the_leg_out_of_limits() {
    let input = r#"{"rotation":[[1,0,0],[0,1,0],[0,0,1]],"position":[150,0,0],"sigma2":1,"phi1_b":0,"psi_b":60,"alpha_b":0}"#;
    let (out, _, ok) = run(&["ik"], &format!("{input}\n"));
    assert!(ok);
    assert_eq!(out[0]["limits_ok"], false);
    assert!(
        out[0]["reason"].as_str().unwrap().contains("leg A"),
        "{}",
        out[0]
    );
}

#[test]
fn bad_robot_file_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.toml");
    std::fs::write(
        &path,
        hyrecro::robot::DEFAULT_ROBOT_TOML.replace("h = 16.0", "h = -1.0"),
    )
    .unwrap();
    let (_, err, ok) = run(&["fk", "--robot", path.to_str().unwrap()], "");
    assert!(!ok);
    assert!(
        err.contains("geometry.h") && err.contains("must be > 0"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// The names in a directory.
fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

#[test]
fn unwritable_output_is_a_clear_error_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    let out = blocker.join("sub");
    let (_, err, ok) = run(
        &[
            "workspace",
            "--example",
            "1",
            "--grid",
            "5x4",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert!(!ok);
    // Names the path and the operating system's reason, once.
    assert!(
        err.starts_with("error: ") && err.contains(out.to_str().unwrap()),
        "{err}"
    );
    assert_eq!(err.matches("Not a directory").count(), 1, "{err}");
    let rrd = blocker.join("x.rrd");
    let (_, err, ok) = run(
        &["--grid", "5x4", "--quiet", "--save", rrd.to_str().unwrap()],
        "",
    );
    assert!(!ok, "{err}");
    assert!(err.contains(blocker.to_str().unwrap()), "{err}");
    assert_eq!(err.matches("Not a directory").count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // Nothing was written anywhere: the directory holds the blocker only,
    // and the blocker is unchanged.
    assert_eq!(listing(dir.path()), vec!["file".to_string()]);
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "x");
}

#[test]
fn a_failed_save_leaves_no_temporary_file() {
    // The recording's directory is writable, the computation fails (bad
    // option after the sink opened): no `.hyrecro-*.tmp` stays behind.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("x.rrd");
    let (_, err, ok) = run(
        &[
            "--grid",
            "5x4",
            "--quiet",
            "--samples",
            "0",
            "--save",
            rrd.to_str().unwrap(),
        ],
        "",
    );
    assert!(!ok);
    assert!(err.contains("--samples"), "{err}");
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
}

#[test]
fn sigma1_zero_on_a_case_1_slice_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("t.rrd");
    let (_, err, ok) = run(
        &[
            "trajectory",
            "--example",
            "3",
            "--grid",
            "9x9",
            "--quiet",
            "--from",
            "0,40",
            "--to",
            "10,40",
            "--sigma1",
            "0",
            "--sigma2",
            "1",
            "--save",
            rrd.to_str().unwrap(),
        ],
        "",
    );
    assert!(!ok);
    assert!(
        err.contains("`--sigma1`") && err.contains("1 or -1"),
        "{err}"
    );
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn too_large_grid_is_refused_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let (_, err, ok) = run(
        &[
            "workspace",
            "--example",
            "1",
            "--grid",
            "100000x100000",
            "--quiet",
            "--out",
            dir.path().to_str().unwrap(),
        ],
        "",
    );
    assert!(!ok);
    assert!(err.contains("--max-memory") && err.contains("MiB"), "{err}");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "no file written"
    );
}

/// Runs the binary with `args` and an optional PATH, killing it after
/// `limit` seconds: `None` when it had to be killed (it hung).
fn run_bounded(
    args: &[&str],
    path: Option<&std::ffi::OsStr>,
    limit: u64,
) -> Option<std::process::Output> {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_hyrecro"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    if let Some(p) = path {
        cmd.env("PATH", p);
    }
    let mut child = cmd.spawn().unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(limit);
    while std::time::Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    child.kill().ok();
    child.wait().ok();
    None
}

const SMALL_RUN: [&str; 7] = [
    "run",
    "--grid",
    "9x9",
    "--quiet",
    "--no-trajectory",
    "--inspect-barriers",
    "0",
];

#[test]
fn connecting_to_no_viewer_fails_instead_of_hanging() {
    let mut args = SMALL_RUN.to_vec();
    args.extend(["--connect", "rerun+http://127.0.0.1:9/proxy"]);
    // The sink waits at most 10 s (DELIVERY_TIMEOUT); 60 s means it hung.
    let out = run_bounded(&args, None, 60).expect("hyrecro exits when no viewer listens");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("could not deliver the recording to rerun+http://127.0.0.1:9/proxy"),
        "{err}"
    );
}

#[test]
fn a_spawned_viewer_listens_on_this_machine_only_unless_told() {
    // A stand-in `rerun` that records its arguments and exits: no viewer
    // takes the stream, so the run fails, after spawning it.
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("args.txt");
    let fake = dir.path().join("rerun");
    std::fs::write(
        &fake,
        format!("#!/bin/sh\necho \"$@\" >> {}\n", log.display()),
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = std::env::join_paths(
        std::iter::once(dir.path().to_path_buf())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    for (extra, want) in [
        (vec![], "--bind=127.0.0.1"),
        (vec!["--bind", "0.0.0.0"], "--bind=0.0.0.0"),
    ] {
        std::fs::write(&log, "").unwrap();
        let mut args = SMALL_RUN.to_vec();
        args.push("--spawn");
        args.extend(extra);
        let out = run_bounded(&args, Some(&path), 60).expect("exits");
        assert!(!out.status.success());
        let seen = std::fs::read_to_string(&log).unwrap();
        let viewer = seen
            .lines()
            .find(|l| l.contains("--port"))
            .unwrap_or_else(|| panic!("the viewer was started: {seen:?}"));
        assert!(viewer.contains(want), "{viewer}");
    }
}

#[test]
fn fk_with_a_scene_names_the_boxes_in_its_beams() {
    // Leg A upright, the hip to +x, leg B straight down: foot B at (15.6, 0, 0)
    // stands beside foot A on Example 1's beam; then the same with leg B
    // 5 cm longer: foot B sinks into the beam.
    let line = |psi_b: f64| {
        format!(
            r#"{{"phi1_a":0,"phi2_a":0,"psi_a":60,"theta_a":0,"phi1_b":0,"phi2_b":0,"psi_b":{psi_b},"theta_b":0}}"#
        )
    };
    let input = format!("{}\n{}\n", line(60.0), line(65.0));
    let (out, err, ok) = run(&["fk", "--example", "1"], &input);
    assert!(ok, "{err}");
    assert_eq!(out[0]["beams"], serde_json::json!([]), "{}", out[0]);
    let beams: Vec<&str> = out[1]["beams"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(beams.contains(&"foot_b/beam"), "{}", out[1]);
    // Without a scene there is no structure.
    let (out, _, ok) = run(&["fk"], &input);
    assert!(ok);
    assert_eq!(out[1]["beams"], serde_json::json!([]));
}
