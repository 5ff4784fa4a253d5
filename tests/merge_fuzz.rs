//! `hyrecro merge` fuzzed (`docs/sweeps.md`, "Shards and merge"): random
//! bytes and mutated shard files — fields changed, indices out of range,
//! rows dropped, duplicated or moved, files dropped or given twice — give
//! a merged sweep or an error, never a panic, and nothing is written
//! outside OUT (the library's `sweep::merge`, then the tables and the
//! recording as the binary writes them; and the binary itself: exit code 1,
//! never 101).

use std::process::Command;

use hyrecro::sweep::{self, Design, Metrics, Shard, ShardFile, ShardScene, SweepRow};
use proptest::prelude::*;
use serde_json::{Value, json};

const DESIGNS: usize = 5;
const OF: usize = 3;

fn metrics(k: usize, b: usize) -> Metrics {
    let x = (k * 7 + b) as f64 * 0.25;
    Metrics {
        reachable: k * 10 + b,
        area_cm2: x * 3.0,
        components: 1 + b % 2,
        largest_area_cm2: x,
        boundary: k + b,
        boundary_length_cm: x / 3.0,
        barrier: b,
        barrier_length_cm: x / 7.0,
        union_area_cm2: x * 4.0,
        blocked: b.is_multiple_of(2).then_some(k.is_multiple_of(2)),
        blocked_at: k.is_multiple_of(2).then_some([x, -x, 0.0]),
    }
}

/// The rows of design `k`: scene A (case 2, two branches), scene B (case
/// 1, four); design 1 is invalid (one error row per scene).
fn rows(k: usize) -> Vec<SweepRow> {
    let design = Design {
        index: k,
        values: vec![12.0 + k as f64 / 3.0, 60.0 + 5.0 * k as f64],
    };
    let row = |scene: &str, sigma, b| SweepRow {
        design: design.clone(),
        scene: scene.into(),
        sigma,
        error: None,
        metrics: Some(metrics(k, b)),
    };
    if k == 1 {
        return ["A", "B"]
            .map(|s| SweepRow {
                design: design.clone(),
                scene: s.into(),
                sigma: None,
                error: Some("invalid `actuators.stroke`: -1, a \"stroke\", must be > 0".into()),
                metrics: None,
            })
            .to_vec();
    }
    let mut out = vec![row("A", Some([0, 1]), 0), row("A", Some([0, -1]), 1)];
    for (b, s) in [[1, 1], [1, -1], [-1, 1], [-1, -1]].into_iter().enumerate() {
        out.push(row("B", Some(s), b));
    }
    out
}

/// A sound sweep's shard files as (name, JSON).
fn sound_shards() -> Vec<(String, Value)> {
    (0..OF)
        .map(|index| {
            let shard = Shard { index, of: OF };
            let file = ShardFile {
                sweep: "0123456789abcdef0123456789abcdef".into(),
                shard,
                designs: DESIGNS,
                keys: vec!["geometry.t".into(), "limits.phi_max_deg".into()],
                scenes: vec![
                    ShardScene {
                        name: "A".into(),
                        branches: 2,
                    },
                    ShardScene {
                        name: "B".into(),
                        branches: 4,
                    },
                ],
                command: vec![
                    "--example".into(),
                    "1".into(),
                    "--vary".into(),
                    "geometry.t=1,2".into(),
                ],
                rows: (0..DESIGNS)
                    .filter(|k| shard.holds(*k))
                    .flat_map(rows)
                    .collect(),
            };
            (
                format!("shards/{}", shard.file_name()),
                serde_json::to_value(&file).unwrap(),
            )
        })
        .collect()
}

/// One change to a shard set.
#[derive(Debug, Clone)]
enum Mutation {
    /// Set a field of file `f` (`shard.index`, `shard.of`, `designs`, `sweep`, …) to a value.
    Field(usize, &'static str, Value),
    /// Remove a top-level field of file `f`.
    Remove(usize, &'static str),
    /// Drop row `r` of file `f`.
    DropRow(usize, usize),
    /// Duplicate row `r` of file `f`.
    DuplicateRow(usize, usize),
    /// Set a field of row `r` of file `f`.
    RowField(usize, usize, &'static str, Value),
    /// Give every row of design `k` in file `f` these values.
    DesignValues(usize, usize, Vec<f64>),
    /// Move row `r` of file `f` into file `g`.
    MoveRow(usize, usize, usize),
    /// Drop file `f`.
    DropFile(usize),
    /// Give file `f` twice.
    DuplicateFile(usize),
}

fn value() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        (0u64..8).prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        (-1e6f64..1e6).prop_map(Value::from),
        "[a-zA-Z0-9 ._/-]{0,12}".prop_map(Value::from),
        Just(json!([])),
        Just(json!({})),
        Just(json!([1, -1])),
        Just(json!({"index": 7, "of": 2})),
        Just(json!({"index": 0, "of": 0})),
        Just(json!([12.0])),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let f = 0..OF + 1;
    let r = 0usize..20;
    prop_oneof![
        (
            f.clone(),
            prop::sample::select(vec![
                "shard", "sweep", "designs", "keys", "scenes", "command", "rows"
            ]),
            value()
        )
            .prop_map(|(f, k, v)| Mutation::Field(f, k, v)),
        (f.clone(), 0u64..10, 0u64..10).prop_map(|(f, i, n)| Mutation::Field(
            f,
            "shard",
            json!({"index": i, "of": n})
        )),
        (f.clone(), 0u64..12).prop_map(|(f, n)| Mutation::Field(f, "designs", json!(n))),
        (
            f.clone(),
            prop::sample::select(vec![
                "shard", "sweep", "designs", "keys", "scenes", "command", "rows"
            ])
        )
            .prop_map(|(f, k)| Mutation::Remove(f, k)),
        (f.clone(), r.clone()).prop_map(|(f, r)| Mutation::DropRow(f, r)),
        (f.clone(), r.clone()).prop_map(|(f, r)| Mutation::DuplicateRow(f, r)),
        (
            f.clone(),
            r.clone(),
            prop::sample::select(vec!["design", "scene", "sigma", "error", "metrics"]),
            value()
        )
            .prop_map(|(f, r, k, v)| Mutation::RowField(f, r, k, v)),
        (f.clone(), r.clone(), 0u64..8).prop_map(|(f, r, d)| Mutation::RowField(
            f,
            r,
            "design",
            json!({"index": d, "values": [12.0, 60.0]})
        )),
        (
            f.clone(),
            0..DESIGNS,
            prop::collection::vec(-100.0f64..100.0, 0..4)
        )
            .prop_map(|(f, k, v)| Mutation::DesignValues(f, k, v)),
        (f.clone(), r, f.clone()).prop_map(|(f, r, g)| Mutation::MoveRow(f, r, g)),
        f.clone().prop_map(Mutation::DropFile),
        f.prop_map(Mutation::DuplicateFile),
    ]
}

fn apply(files: &mut Vec<(String, Value)>, m: &Mutation) {
    let n = files.len();
    if n == 0 {
        return;
    }
    let rows = |v: &mut Value| {
        v.get_mut("rows")
            .and_then(Value::as_array_mut)
            .map(std::mem::take)
    };
    match m {
        Mutation::Field(f, k, v) => files[f % n].1[*k] = v.clone(),
        Mutation::Remove(f, k) => {
            if let Some(o) = files[f % n].1.as_object_mut() {
                o.remove(*k);
            }
        }
        Mutation::DropRow(f, r) | Mutation::DuplicateRow(f, r) | Mutation::RowField(f, r, ..) => {
            let file = &mut files[f % n].1;
            let Some(mut list) = rows(file) else { return };
            if !list.is_empty() {
                let r = r % list.len();
                match m {
                    Mutation::DropRow(..) => {
                        list.remove(r);
                    }
                    Mutation::DuplicateRow(..) => list.insert(r, list[r].clone()),
                    Mutation::RowField(_, _, k, v) => {
                        // A row that is no object any more (an earlier
                        // mutation) has no field to set.
                        if let Some(o) = list[r].as_object_mut() {
                            o.insert(k.to_string(), v.clone());
                        }
                    }
                    _ => unreachable!(),
                }
            }
            file["rows"] = Value::Array(list);
        }
        Mutation::MoveRow(f, r, g) => {
            let Some(mut from) = rows(&mut files[f % n].1) else {
                return;
            };
            if from.is_empty() {
                files[f % n].1["rows"] = Value::Array(from);
                return;
            }
            let row = from.remove(r % from.len());
            files[f % n].1["rows"] = Value::Array(from);
            if let Some(to) = files[g % n].1.get_mut("rows").and_then(Value::as_array_mut) {
                to.push(row);
            }
        }
        Mutation::DesignValues(f, k, values) => {
            if let Some(list) = files[f % n].1.get_mut("rows").and_then(Value::as_array_mut) {
                for row in list.iter_mut().filter(|r| r["design"]["index"] == json!(k)) {
                    if let Some(d) = row.get_mut("design").and_then(Value::as_object_mut) {
                        d.insert("values".into(), json!(values));
                    }
                }
            }
        }
        Mutation::DropFile(f) => {
            files.remove(f % n);
        }
        Mutation::DuplicateFile(f) => {
            let copy = files[f % n].clone();
            files.push(copy);
        }
    }
}

fn as_bytes(files: &[(String, Value)]) -> Vec<(String, Vec<u8>)> {
    files
        .iter()
        .map(|(n, v)| (n.clone(), serde_json::to_vec(v).unwrap()))
        .collect()
}

/// Merges `files` with the library and, when that succeeds, writes the
/// tables and the recording into ROOT/out as the binary does; checks that
/// a merge has every design once and that nothing lands outside ROOT/out.
fn merge_and_write(files: &[(String, Vec<u8>)]) -> Result<(), String> {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let result = sweep::merge(files);
    if let Ok(m) = &result {
        let designs: Vec<usize> = {
            let mut d: Vec<usize> = m.rows.iter().map(|r| r.design.index).collect();
            d.dedup();
            d
        };
        let first: ShardFile = serde_json::from_slice(&files[0].1).unwrap();
        assert_eq!(
            designs,
            (0..first.designs).collect::<Vec<_>>(),
            "every design once"
        );
        std::fs::create_dir(&out).unwrap();
        let columns = sweep::keys_as_columns(&m.keys);
        sweep::write_tables(&out, &columns, &m.rows).expect("a merged sweep writes");
        let (rec, _storage) = rerun::RecordingStreamBuilder::new("merge_fuzz")
            .memory()
            .unwrap();
        hyrecro::logging::sweep::log_sweep(&rec, &columns, &m.rows).expect("and logs");
    }
    let left: Vec<String> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n != "out")
        .collect();
    assert!(left.is_empty(), "written outside OUT: {left:?}");
    result.map(|_| ()).map_err(|e| e.to_string())
}

#[test]
fn the_sound_shards_merge_in_any_order() {
    let mut files = sound_shards();
    files.reverse();
    merge_and_write(&as_bytes(&files)).unwrap();
    let m = sweep::merge(&as_bytes(&files)).unwrap();
    let expected: Vec<SweepRow> = (0..DESIGNS).flat_map(rows).collect();
    assert_eq!(
        m.rows, expected,
        "design order, scenes and branches as a single run"
    );
}

#[test]
fn every_defect_named_in_the_issue_is_refused() {
    let err = |m: Mutation| {
        let mut files = sound_shards();
        apply(&mut files, &m);
        merge_and_write(&as_bytes(&files)).unwrap_err()
    };
    assert!(err(Mutation::Field(0, "shard", json!({"index": 7, "of": 2}))).contains("`7/2`"));
    assert!(err(Mutation::Field(0, "shard", json!({"index": 0, "of": 0}))).contains("`0/0`"));
    assert!(err(Mutation::DropRow(1, 0)).contains("design"));
    assert!(err(Mutation::DuplicateRow(2, 3)).contains("design"));
    assert!(err(Mutation::MoveRow(0, 0, 1)).contains("design 0"));
    assert!(err(Mutation::Field(2, "designs", json!(6))).contains("design"));
    assert!(err(Mutation::Field(1, "sweep", json!("other"))).contains("another sweep"));
    assert!(err(Mutation::DuplicateFile(1)).contains("given twice"));
    let missing = err(Mutation::DropFile(1));
    assert!(missing.contains("missing shard(s) 1/3"), "{missing}");
    assert!(
        missing.contains(
            "sbatch --array=1 --export=ALL,HYRECRO_SHARDS=3 examples/slurm/sweep.sbatch . --example 1 --vary geometry.t=1,2"
        ),
        "{missing}"
    );
    assert!(
        missing
            .contains("hyrecro sweep --example 1 --vary geometry.t=1,2 --shard 1/3 --out shards")
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Mutated shard sets: merged (every design once) or refused, never a
    /// panic, nothing outside OUT; a set whose rows were only dropped,
    /// duplicated or moved, whose files were dropped or given twice, or
    /// whose fields were removed is refused or merges to the sound set's
    /// rows (in any order within a design).
    #[test]
    fn mutated_shards_merge_or_are_refused(mutations in prop::collection::vec(mutation(), 1..4)) {
        let mut files = sound_shards();
        for m in &mutations {
            apply(&mut files, m);
        }
        let bytes = as_bytes(&files);
        let written = merge_and_write(&bytes);
        prop_assert_eq!(written.is_ok(), sweep::merge(&bytes).is_ok());
        let rows_kept = mutations.iter().all(|m| {
            matches!(
                m,
                Mutation::Remove(..)
                    | Mutation::DropRow(..)
                    | Mutation::DuplicateRow(..)
                    | Mutation::MoveRow(..)
                    | Mutation::DropFile(..)
                    | Mutation::DuplicateFile(..)
            )
        });
        if let (true, Ok(m)) = (rows_kept, sweep::merge(&bytes)) {
            // The same rows (a row moved within its shard keeps its place
            // in that shard's order).
            let sorted = |mut rows: Vec<sweep::SweepRow>| {
                rows.sort_by_key(|r| format!("{:?}", (r.design.index, &r.scene, r.sigma)));
                rows
            };
            let sound = sweep::merge(&as_bytes(&sound_shards())).unwrap();
            prop_assert_eq!(sorted(m.rows), sorted(sound.rows), "{:?}", mutations);
        }
    }

    /// Random bytes, and sound files cut short or with a byte changed.
    #[test]
    fn random_bytes_are_refused(
        garbage in prop::collection::vec(any::<u8>(), 0..300),
        cut in any::<prop::sample::Index>(),
        flip in any::<prop::sample::Index>(),
        byte in any::<u8>(),
    ) {
        prop_assert!(merge_and_write(&[("g.json".into(), garbage)]).is_err());
        let mut files = as_bytes(&sound_shards());
        let text = &mut files[1].1;
        let at = flip.index(text.len());
        let changed = text[at] != byte;
        text[at] = byte;
        // A changed byte is refused or changes what it says; the same byte
        // merges as the sound set.
        let merged = merge_and_write(&files);
        if !changed {
            prop_assert!(merged.is_ok());
        }
        let mut files = as_bytes(&sound_shards());
        let len = files[0].1.len();
        files[0].1.truncate(cut.index(len));
        prop_assert!(merge_and_write(&files).is_err());
    }
}

/// The binary on mutated shards: exit code 0 or 1 (an error, never 101,
/// a panic), and nothing written on an error.
#[test]
fn the_binary_exits_with_1_never_101() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 12,
        ..ProptestConfig::default()
    });
    let strategy = prop::collection::vec(mutation(), 1..3);
    runner
        .run(&strategy, |mutations| {
            let dir = tempfile::tempdir().unwrap();
            let d = dir.path();
            let mut files = sound_shards();
            for m in &mutations {
                apply(&mut files, m);
            }
            let mut args = vec!["merge".to_string(), "out".to_string()];
            std::fs::create_dir(d.join("shards")).unwrap();
            for (k, (_, v)) in files.iter().enumerate() {
                let name = format!("in-{k}.json");
                std::fs::write(d.join("shards").join(&name), v.to_string()).unwrap();
                args.push(format!("shards/{name}"));
            }
            let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
                .args(&args)
                .current_dir(d)
                .output()
                .unwrap();
            let code = out.status.code();
            prop_assert!(
                code == Some(0) || code == Some(1),
                "{code:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            if code == Some(1) {
                prop_assert!(!d.join("out").exists(), "nothing written on an error");
            }
            let names: Vec<String> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
                .collect();
            prop_assert!(
                names.iter().all(|n| n == "out" || n == "shards"),
                "{names:?}"
            );
            Ok(())
        })
        .unwrap();
}
