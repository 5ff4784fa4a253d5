//! The result cache fuzzed (`docs/sweeps.md`, "The result cache"): bundles
//! of random bytes and entries with crafted file names (`../x`, `/abs`,
//! `a/b`, `..`, ``, NUL, newline) are refused — the entry is corrupt and
//! recomputed — never a panic, and `workspace --cache` never writes outside
//! its `--out` (the library's `write_all_cached` and the binary).

use std::path::Path;
use std::process::Command;

use hyrecro::cache::{self, Cache, is_file_name, unbundle};
use hyrecro::workspace::{self as output, Tables};
use hyrecro::{Options, Robot, Scene};
use proptest::prelude::*;

/// Names a crafted entry may give.
fn crafted_name() -> impl Strategy<Value = String> {
    prop_oneof![
        "\\.\\./[a-z]{1,6}",
        "\\.\\./\\.\\./[a-z]{1,6}",
        "/[a-z]{1,8}",
        "/tmp/[a-z]{1,8}",
        "[a-z]{1,4}/[a-z]{1,4}",
        "[a-z]{1,4}\\\\[a-z]{1,4}",
        Just("..".to_string()),
        Just(".".to_string()),
        Just(String::new()),
        "[a-z]{0,3}\u{0}[a-z]{0,3}",
        "[a-z]{0,3}\r[a-z]{0,3}",
        Just("summary.json".to_string()),
        Just("nodes.parquet".to_string()),
        "[a-z.]{1,10}",
        any::<String>(),
    ]
}

/// Crafted names for entries that are written out: the absolute ones point
/// into the test's own directory (`<ROOT>` is replaced by it), so that even
/// a broken build writes nothing elsewhere.
fn writable_name() -> impl Strategy<Value = String> {
    prop_oneof![
        crafted_name().prop_filter("relative", |n| !n.starts_with(['/', '\\'])),
        "[a-z]{1,6}".prop_map(|n| format!("<ROOT>/{n}")),
    ]
}

/// A bundle's bytes as an attacker writes them (no check on the names);
/// a name with a newline is split by the format itself.
fn raw_bundle(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    for (name, bytes) in files {
        out.extend_from_slice(format!("{name}\n{}\n", bytes.len()).as_bytes());
        out.extend_from_slice(bytes);
    }
    out
}

/// A tiny workspace job: Example 1 on an 11 × 7 grid.
fn tiny() -> (Robot, Scene, Options) {
    let mut scene = Scene::example(1).unwrap();
    scene.slice.grid.axes[0].n = 11;
    scene.slice.grid.axes[1].n = 7;
    let options = scene.options();
    (Robot::default(), scene, options)
}

/// The files in `dir` and below, relative to it.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
        }
    }
    out.sort();
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Random bytes: a list of plain, distinct names or an error, never a panic.
    #[test]
    fn unbundle_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        if let Ok(files) = unbundle(&bytes) {
            for (name, _) in &files {
                prop_assert!(is_file_name(name), "{name:?}");
            }
        }
    }

    /// A crafted name is refused by `unbundle` unless it is a plain file
    /// name, and `bundle` never writes one.
    #[test]
    fn crafted_names_are_refused(name in crafted_name(), content in prop::collection::vec(any::<u8>(), 0..40)) {
        let files = vec![(name.clone(), content.clone())];
        let plain = !name.is_empty()
            && name != "."
            && name != ".."
            && !name.contains(['/', '\\'])
            && !name.chars().any(char::is_control)
            && name.len() <= 255;
        prop_assert_eq!(is_file_name(&name), plain, "{:?}", name);
        match unbundle(&raw_bundle(&files)) {
            Ok(back) => {
                prop_assert!(plain, "{:?} accepted", name);
                prop_assert_eq!(&back, &files);
            }
            Err(_) => prop_assert!(!plain, "{:?} refused", name),
        }
        prop_assert_eq!(cache::bundle(&files).is_ok(), plain);
    }

    /// A bundle whose announced length runs past its end: an error, never
    /// a panic (and a sound one reads back).
    #[test]
    fn wrong_lengths_are_refused(
        name in "[a-z]{1,5}",
        len in 0usize..40,
        content in prop::collection::vec(any::<u8>(), 0..30),
    ) {
        let mut bytes = format!("{name}\n{len}\n").into_bytes();
        bytes.extend_from_slice(&content);
        let result = unbundle(&bytes);
        if len > content.len() {
            prop_assert!(result.is_err());
        } else if len == content.len() {
            prop_assert_eq!(result, Ok(vec![(name, content)]));
        }
    }
}

/// A cached workspace job whose entry names crafted files: recomputed
/// (reported as corrupt), the job's own files written, nothing outside OUT.
#[test]
fn crafted_workspace_entries_are_recomputed_and_write_nothing_outside_out() {
    let (robot, scene, options) = tiny();
    let tables = Tables::default();
    let key = output::job_key(&robot, &scene.name, &scene.slice, &options, tables).unwrap();
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 24,
        ..ProptestConfig::default()
    });
    let strategy = (
        prop::collection::vec(
            (writable_name(), prop::collection::vec(any::<u8>(), 0..16)),
            1..4,
        ),
        any::<bool>(),
    );
    runner
        .run(&strategy, |(files, raw)| {
            let root = tempfile::tempdir().unwrap();
            let here = root.path().display().to_string();
            let files: Vec<(String, Vec<u8>)> = files
                .into_iter()
                .map(|(n, c)| (n.replace("<ROOT>", &here), c))
                .collect();
            let out = root.path().join("a/b/out");
            let cache = Cache::open(&root.path().join("cache")).unwrap();
            let entry = if raw {
                raw_bundle(&files)
            } else {
                cache::bundle(&files).unwrap_or_default()
            };
            cache.put(&key, &entry).unwrap();
            let computed = std::cell::Cell::new(false);
            let corrupt = std::cell::RefCell::new(String::new());
            let written = output::write_all_cached(
                &out,
                &cache,
                &robot,
                &scene.name,
                &scene.slice,
                &options,
                tables,
                || {
                    computed.set(true);
                    hyrecro::compute(&robot, &scene.slice, &options)
                },
                |why| *corrupt.borrow_mut() = why.to_string(),
            )
            .unwrap();
            let is_job = files
                .iter()
                .map(|(n, _)| n.as_str())
                .eq(["summary.json", "nodes.parquet"]);
            // Only a bundle of exactly the job's files is a hit; nothing else.
            prop_assert_eq!(computed.get(), !is_job);
            prop_assert_eq!(written.workspace.is_some(), computed.get());
            if computed.get() {
                prop_assert!(!corrupt.borrow().is_empty(), "reported as corrupt");
            }
            let mut expected = vec![
                "a".to_string(),
                "a/b".into(),
                "a/b/out".into(),
                "cache".into(),
                format!("cache/{key}.entry"),
            ];
            expected.extend(
                written
                    .files
                    .iter()
                    .map(|f| f.strip_prefix(root.path()).unwrap().display().to_string()),
            );
            expected.sort();
            prop_assert_eq!(tree(root.path()), expected);
            Ok(())
        })
        .unwrap();
}

/// The binary: a shared cache directory whose entry someone replaced with
/// one naming `../escape.txt` (with a sound checksum) is recomputed, and
/// nothing lands beside `--out`.
#[test]
fn the_binary_ignores_an_entry_that_escapes_out() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ws = |out: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
            .args([
                "workspace",
                "--example",
                "2",
                "--grid",
                "21x13",
                "--cache",
                "cache",
                "--out",
                out,
            ])
            .current_dir(d)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    ws("first");
    let entries: Vec<_> = std::fs::read_dir(d.join("cache"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(entries.len(), 1);
    let key = entries[0]
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .to_string();
    let cache = Cache::open(&d.join("cache")).unwrap();
    let absolute = d.join("absolute-escape.txt").display().to_string();
    for name in ["../escape.txt", absolute.as_str(), "sub/x", ".."] {
        cache
            .put(&key, &raw_bundle(&[(name.to_string(), b"owned".to_vec())]))
            .unwrap();
        let err = ws("second/out");
        assert!(err.contains("recomputing a bad entry"), "{name}: {err}");
        assert!(!d.join("second/escape.txt").exists() && !d.join("escape.txt").exists());
        assert!(!Path::new(&absolute).exists());
        assert!(!d.join("second/out/sub").exists());
        let mut files: Vec<String> = std::fs::read_dir(d.join("second/out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        files.sort();
        assert_eq!(files, ["nodes.parquet", "summary.json"], "{name}");
        let second: Vec<String> = std::fs::read_dir(d.join("second"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        assert_eq!(second, ["out"]);
    }
    // The entry was rewritten sound: the next run reads it back.
    assert!(ws("third").contains("from the cache"));
}
