//! `hyrecro sweep`: designs, robots per design, metrics, and its tables.

mod common;

use std::fs::File;
use std::process::Command;

use arrow_array::Array;
use hyrecro::sweep::{self, Vary};
use hyrecro::{Options, Robot, Scene, compute};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

#[test]
fn ranges_lists_and_errors() {
    let v = Vary::parse("geometry.t=12:20:5").unwrap();
    assert_eq!(v.key, "geometry.t");
    assert_eq!(v.values, vec![12.0, 14.0, 16.0, 18.0, 20.0]);
    assert_eq!(
        Vary::parse("limits.phi_max_deg=60,75,90").unwrap().values,
        vec![60.0, 75.0, 90.0]
    );
    for bad in [
        "geometry.t",
        "t=1,2",
        "geometry.t=1:2:0",
        "geometry.t=a,b",
        "geometry.t=1:2:x",
    ] {
        let e = Vary::parse(bad).unwrap_err().to_string();
        assert!(e.contains("--vary") && e.contains(bad), "{bad}: {e}");
    }
}

#[test]
fn factorial_and_random_designs() {
    let a = Vary::parse("geometry.t=12:20:3").unwrap();
    let b = Vary::parse("limits.phi_max_deg=60,90").unwrap();
    let designs = sweep::factorial(&[a.clone(), b.clone()]);
    assert_eq!(designs.len(), 6);
    assert_eq!(
        designs[1].values,
        vec![12.0, 90.0],
        "the last key varies fastest"
    );
    assert!(designs.iter().enumerate().all(|(k, d)| d.index == k));
    let r1 = sweep::random_designs(&[a.clone(), b.clone()], 20, 7);
    let r2 = sweep::random_designs(&[a, b], 20, 7);
    assert_eq!(r1, r2, "seeded");
    assert!(
        r1.iter()
            .all(|d| (12.0..=20.0).contains(&d.values[0]) && (60.0..=90.0).contains(&d.values[1]))
    );
    assert!(r1.windows(2).any(|w| w[0].values != w[1].values));
}

#[test]
fn a_design_is_the_base_robot_with_its_keys_set() {
    let varies = [
        Vary::parse("geometry.t=13.5,14").unwrap(),
        Vary::parse("limits.phi_max_deg=75").unwrap(),
    ];
    let design = &sweep::factorial(&varies)[0];
    let robot = sweep::robot_for(hyrecro::robot::DEFAULT_ROBOT_TOML, &varies, design).unwrap();
    assert_eq!(robot.geometry.t, 13.5);
    assert!((robot.phi_max() - 75f64.to_radians()).abs() < 1e-12);
    assert_eq!(robot.geometry.h, Robot::default().geometry.h);
    let unknown = [Vary::parse("wheels.count=4").unwrap()];
    let e = sweep::robot_for(
        hyrecro::robot::DEFAULT_ROBOT_TOML,
        &unknown,
        &sweep::factorial(&unknown)[0],
    );
    assert!(e.unwrap_err().to_string().contains("wheels"));
}

/// The metrics follow from the workspace: areas are node counts × the
/// cell, the union covers every branch.
#[test]
fn metrics_follow_from_the_workspace() {
    let mut scene = Scene::example(1).unwrap();
    scene.slice.grid.axes[0].n = 41;
    scene.slice.grid.axes[1].n = 26;
    let robot = Robot::default();
    let ws = compute(&robot, &scene.slice, &Options::default()).unwrap();
    let cell = ws.slice.grid.axes[0].spacing() * ws.slice.grid.axes[1].spacing();
    let m = sweep::metrics(&robot, &scene, &ws);
    assert_eq!(m.len(), ws.branches.len());
    for ((sigma, m), b) in m.iter().zip(&ws.branches) {
        assert_eq!(sigma[1], b.branch.sigma2());
        assert_eq!(m.reachable, b.reachable.count());
        assert!((m.area_cm2 - m.reachable as f64 * cell).abs() < 1e-9);
        assert!(m.largest_area_cm2 <= m.area_cm2 && m.union_area_cm2 >= m.area_cm2);
        assert_eq!(
            m.blocked,
            Some(true),
            "Example 1's trajectory is blocked (Fig. 5)"
        );
        assert!(m.blocked_at.is_some());
    }
}

/// The command line: an invalid design is a row with its error, not a
/// failure; sweep.parquet holds what sweep.csv holds.
#[test]
fn the_command_line_writes_both_tables() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args([
            "sweep",
            "--example",
            "1",
            "--example",
            "3",
            "--grid",
            "21x13",
            "--quiet",
        ])
        .args([
            "--vary",
            "geometry.t=12:18:3",
            "--vary",
            "actuators.stroke=7.5,-1",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_success(&out);
    let csv = std::fs::read_to_string(dir.path().join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let error = header.iter().position(|h| *h == "error").unwrap();
    let invalid = lines[1..]
        .iter()
        .filter(|l| l.split(',').nth(error).is_some_and(|e| !e.is_empty()))
        .count();
    // 3 invalid designs (stroke −1) × 2 scenes; 3 valid × (2 + 4 branches).
    assert_eq!(invalid, 6);
    assert_eq!(lines.len() - 1, 6 + 3 * 6);
    assert!(csv.contains("actuators.stroke"), "the error names the key");
    let reader = ParquetRecordBatchReaderBuilder::try_new(
        File::open(dir.path().join("sweep.parquet")).unwrap(),
    )
    .unwrap()
    .build()
    .unwrap();
    let batches: Vec<_> = reader.map(Result::unwrap).collect();
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, lines.len() - 1);
    let schema = batches[0].schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, header);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let reachable = batches[0].column(col("reachable"));
    assert_eq!(reachable.null_count(), 6, "no metrics for invalid designs");
    let e = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args([
            "sweep",
            "--example",
            "1",
            "--vary",
            "geometry.t=1:2",
            "--out",
        ])
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("--vary"));
}

fn hyrecro(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// Shards 0/3, 1/3, 2/3 merged give tables byte-identical to a single
/// run; merge refuses a missing shard, a duplicate and a shard of another
/// sweep, naming them.
#[test]
fn shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sweep_args = [
        "sweep",
        "--example",
        "1",
        "--example",
        "3",
        "--grid",
        "21x13",
        "--quiet",
        "--vary",
        "geometry.t=12:18:4",
        "--vary",
        "actuators.stroke=7.5,-1",
        "--vary",
        "limits.phi_max_deg=60:90:4",
    ];
    let ok = |out: std::process::Output| common::assert_success(&out);
    ok(hyrecro(
        &[&sweep_args[..], &["--out", "single"]].concat(),
        d,
    ));
    for k in 0..3 {
        let shard = format!("{k}/3");
        ok(hyrecro(
            &[&sweep_args[..], &["--shard", &shard, "--out", "shards"]].concat(),
            d,
        ));
    }
    let shard = |k: usize| format!("shards/shard-{k}-of-3.json");
    ok(hyrecro(
        &[
            "merge",
            "merged",
            &shard(0),
            &shard(1),
            &shard(2),
            "--quiet",
        ],
        d,
    ));
    for file in ["sweep.csv", "sweep.parquet"] {
        let a = std::fs::read(d.join("single").join(file)).unwrap();
        let b = std::fs::read(d.join("merged").join(file)).unwrap();
        assert!(a == b, "{file} differs after the merge");
    }
    let refused = |args: &[&str], what: &str| {
        let out = hyrecro(args, d);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(what), "{err}");
        assert!(!d.join("bad").exists(), "nothing written");
    };
    refused(
        &["merge", "bad", &shard(0), &shard(2)],
        "missing shard(s) 1/3",
    );
    refused(
        &["merge", "bad", &shard(0), &shard(1), &shard(1), &shard(2)],
        "given twice",
    );
    let other = [
        "sweep",
        "--example",
        "1",
        "--grid",
        "21x13",
        "--quiet",
        "--vary",
        "geometry.t=12:18:4",
        "--shard",
        "1/3",
        "--out",
        "other",
    ];
    ok(hyrecro(&other, d));
    refused(
        &[
            "merge",
            "bad",
            &shard(0),
            "other/shard-1-of-3.json",
            &shard(2),
        ],
        "another sweep",
    );
    refused(&["merge", "bad", &shard(0), "nothing.json"], "nothing.json");
}

/// `--cache`: a repeated workspace and a repeated sweep are read back
/// (identical files, reported as cache hits); a truncated or corrupted
/// entry is detected, recomputed and rewritten.
#[test]
fn the_cache_returns_identical_results_and_recomputes_bad_entries() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ws = |out: &str| {
        let o = hyrecro(
            &[
                "workspace",
                "--example",
                "2",
                "--grid",
                "41x26",
                "--cache",
                "cache",
                "--out",
                out,
            ],
            d,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let first = ws("a");
    assert!(!first.contains("from the cache"));
    let second = ws("b");
    assert!(second.contains("from the cache"), "{second}");
    for f in ["summary.json", "nodes.parquet"] {
        assert_eq!(
            std::fs::read(d.join("a").join(f)).unwrap(),
            std::fs::read(d.join("b").join(f)).unwrap()
        );
    }
    let entries: Vec<_> = std::fs::read_dir(d.join("cache"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(entries.len(), 1);
    let entry = &entries[0];
    // Truncated: recomputed, not trusted, and the entry rewritten whole.
    let bytes = std::fs::read(entry).unwrap();
    std::fs::write(entry, &bytes[..bytes.len() / 2]).unwrap();
    let third = ws("c");
    assert!(
        third.contains("recomputing a bad entry") && !third.contains("from the cache"),
        "{third}"
    );
    assert_eq!(
        std::fs::read(d.join("a/nodes.parquet")).unwrap(),
        std::fs::read(d.join("c/nodes.parquet")).unwrap()
    );
    // Rewritten sound (its size may differ: summary.json holds the time).
    assert!(ws("d").contains("from the cache"));
    // One flipped byte in the content: the checksum catches it.
    let mut bytes = std::fs::read(entry).unwrap();
    let last = bytes.len() - 10;
    bytes[last] ^= 0x55;
    std::fs::write(entry, &bytes).unwrap();
    assert!(ws("e").contains("checksum mismatch"));
    // A sweep: the second run takes every (design, scene) from the cache.
    let sweep = |out: &str| {
        let o = hyrecro(
            &[
                "sweep",
                "--example",
                "1",
                "--grid",
                "21x13",
                "--vary",
                "geometry.t=12:18:4",
                "--cache",
                "scache",
                "--out",
                out,
            ],
            d,
        );
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    assert!(sweep("s1").contains("0 from the cache"));
    assert!(sweep("s2").contains("4 from the cache"));
    assert_eq!(
        std::fs::read(d.join("s1/sweep.parquet")).unwrap(),
        std::fs::read(d.join("s2/sweep.parquet")).unwrap()
    );
}

/// The sweep's recording: a plot per metric on a timeline per key, and a
/// heat map per scene for two keys (read back from the .rrd).
#[test]
fn the_recording_has_plots_over_each_key_and_heat_maps() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = hyrecro(
        &[
            "sweep",
            "--example",
            "1",
            "--grid",
            "21x13",
            "--quiet",
            "--vary",
            "geometry.t=12:18:4",
            "--vary",
            "limits.phi_max_deg=60,90",
            "--out",
            "out",
        ],
        d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rec = std::fs::read(d.join("out/sweep.rrd")).unwrap();
    let text = String::from_utf8_lossy(&rec);
    for needle in [
        "geometry.t",
        "limits.phi_max_deg",
        "sweep/area_cm2/example_1/sigma1_0_sigma2_1",
        "sweep/heatmap/example_1",
    ] {
        assert!(text.contains(needle), "{needle} missing from the recording");
    }
}
