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
        // The library names the value (`vary`), the command line the flag.
        let e = Vary::parse(bad).unwrap_err().to_string();
        assert!(e.contains("`vary`") && e.contains(bad), "{bad}: {e}");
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
    let e = e.unwrap_err().to_string();
    assert!(
        e.contains("`wheels.count`") && e.contains("no section"),
        "{e}"
    );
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
    // The shards' directory, as a job-array user passes it.
    ok(hyrecro(&["merge", "from-dir", "shards", "--quiet"], d));
    for file in ["sweep.csv", "sweep.parquet"] {
        let a = std::fs::read(d.join("single").join(file)).unwrap();
        let b = std::fs::read(d.join("from-dir").join(file)).unwrap();
        assert!(a == b, "{file} differs after the merge of the directory");
    }
    let refused = |args: &[&str], what: &[&str]| {
        let out = hyrecro(args, d);
        assert_eq!(out.status.code(), Some(1), "an error, not a panic");
        let err = String::from_utf8_lossy(&out.stderr);
        for w in what {
            assert!(err.contains(w), "{w:?} not in: {err}");
        }
        assert!(!d.join("bad").exists(), "nothing written");
        err.to_string()
    };
    let err = refused(
        &["merge", "bad", &shard(0), &shard(2)],
        &[
            "missing shard(s) 1/3",
            "sbatch --array=1 --export=ALL,HYRECRO_SHARDS=3 examples/slurm/sweep.sbatch . ",
        ],
    );
    // The line carries the sweep's own arguments, not --shard/--out/--quiet.
    let line = err.lines().find(|l| l.contains("sbatch --array")).unwrap();
    assert!(
        line.ends_with("--vary limits.phi_max_deg=60:90:4"),
        "{line}"
    );
    assert!(
        !line.contains("--quiet") && !line.contains("--out"),
        "{line}"
    );
    refused(
        &["merge", "bad", &shard(0), &shard(1), &shard(1), &shard(2)],
        &["given twice"],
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
        &["another sweep"],
    );
    refused(
        &["merge", "bad", &shard(0), "nothing.json"],
        &["nothing.json"],
    );
    // Bad shard files: an index ≥ of, of = 0, garbage, a row dropped.
    let text = std::fs::read_to_string(d.join(shard(0))).unwrap();
    let write = |name: &str, text: &str| std::fs::write(d.join(name), text).unwrap();
    let with_shard = |index: u64, of: u64| {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["shard"] = serde_json::json!({"index": index, "of": of});
        v.to_string()
    };
    write("seven.json", &with_shard(7, 2));
    refused(
        &["merge", "bad", "seven.json"],
        &["seven.json", "`7/2`", "0 ≤ K < N"],
    );
    write("zero.json", &with_shard(0, 0));
    refused(&["merge", "bad", "zero.json"], &["zero.json", "`0/0`"]);
    write("garbage.json", "{\"sweep\": [1, 2");
    refused(
        &["merge", "bad", "garbage.json"],
        &["garbage.json", "not a shard file"],
    );
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["rows"].as_array_mut().unwrap().remove(1);
    write("dropped.json", &v.to_string());
    refused(
        &["merge", "bad", "dropped.json", &shard(1), &shard(2)],
        &["dropped.json", "expected one per branch"],
    );
    std::fs::create_dir_all(d.join("empty")).unwrap();
    refused(&["merge", "bad", "empty"], &["holds no shard files"]);
}

/// The definition hash covers every scene's options: shards of two sweeps
/// that differ only in a later scene's `[search]` seed do not merge.
#[test]
fn shards_of_sweeps_differing_in_a_later_scene_do_not_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/example2.toml"),
    )
    .unwrap();
    assert!(scene.contains("seed = 1"));
    std::fs::write(d.join("a.toml"), &scene).unwrap();
    std::fs::write(d.join("b.toml"), scene.replace("seed = 1", "seed = 2")).unwrap();
    let shard = |file: &str, k: usize| {
        let shard = format!("{k}/2");
        let out = hyrecro(
            &[
                "sweep",
                "--example",
                "1",
                "--scene",
                file,
                "--grid",
                "21x13",
                "--quiet",
                "--vary",
                "geometry.t=12:18:2",
                "--shard",
                &shard,
                "--out",
                "shards",
            ],
            d,
        );
        common::assert_success(&out);
    };
    shard("a.toml", 0);
    shard("b.toml", 1);
    let out = hyrecro(&["merge", "bad", "shards"], d);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("another sweep"), "{err}");
    assert!(!d.join("bad").exists());
    shard("a.toml", 1);
    common::assert_success(&hyrecro(&["merge", "good", "shards", "--quiet"], d));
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
    let rec = common::read_recording(&d.join("out/sweep.rrd"));
    let store = &rec.store;
    // Example 1 is case 2: two branches; 4 × 2 designs, all valid.
    let branches = ["sigma1_0_sigma2_1", "sigma1_0_sigma2_neg1"];
    for metric in [
        "area_cm2",
        "components",
        "largest_area_cm2",
        "boundary_length_cm",
        "barrier_length_cm",
        "union_area_cm2",
        "trajectory_blocked",
    ] {
        for branch in branches {
            let path = format!("sweep/{metric}/example_1/{branch}");
            let e = store
                .entities
                .get(&path)
                .unwrap_or_else(|| panic!("{path} missing from the recording"));
            assert_eq!(e.temporal_rows, 8, "{path}: one scalar per design");
            assert_eq!(e.instances.get("Scalars:scalars"), Some(&1), "{path}");
            // Besides the SDK's own `log_time`.
            let timelines: Vec<&str> = e
                .timelines
                .iter()
                .map(String::as_str)
                .filter(|t| !t.starts_with("log_"))
                .collect();
            assert_eq!(
                timelines,
                ["design", "geometry.t", "limits.phi_max_deg"],
                "{path}"
            );
        }
    }
    // One timeline per key, counting thousandths of the key's unit.
    let times = |name: &str| store.timelines[name].iter().copied().collect::<Vec<i64>>();
    assert_eq!(times("geometry.t"), [12_000, 14_000, 16_000, 18_000]);
    assert_eq!(times("limits.phi_max_deg"), [60_000, 90_000]);
    assert_eq!(times("design"), (0..8).collect::<Vec<i64>>());
    // The heat map: an image of 4 × 2 pixels and its legend.
    let map = &store.entities["sweep/heatmap/example_1"];
    assert_eq!(map.static_rows, 1);
    assert!(map.instances.contains_key("Image:buffer"), "{map:?}");
    let legend = &store.entities["sweep/heatmap/example_1/legend"].texts;
    assert_eq!(legend.len(), 1);
    assert!(
        legend[0].contains("x: geometry.t from 12 to 18 (4 values); y: limits.phi_max_deg from 60"),
        "{}",
        legend[0]
    );
    assert!(rec.blueprint_messages > 0, "the layout is sent");
}
