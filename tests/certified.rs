//! `hyrecro workspace --method certified` on the command line: the node
//! table's statuses and summary.json's counts agree (the method itself is
//! tested in the core, `crates/core/src/tests/certified.rs`).

mod common;

use std::process::Command;

/// `--method certified`: nodes.csv's `status` column and summary.json's
/// counts agree; a coarse width limit leaves nodes undecided, which the
/// CSV and the summary report; a zero width is refused naming the flag.
#[test]
fn the_command_line_reports_statuses() {
    let dir = std::env::temp_dir().join(format!("hyrecro-certified-{}", std::process::id()));
    let run = |width: &str| {
        Command::new(env!("CARGO_BIN_EXE_hyrecro"))
            .args([
                "workspace",
                "--example",
                "3",
                "--grid",
                "21x13",
                "--method",
                "certified",
                "--quiet",
                "--csv",
            ])
            .args(["--certify-width", width, "--out"])
            .arg(&dir)
            .output()
            .unwrap()
    };
    for width in ["0.05", "4"] {
        let out = run(width);
        common::assert_success(&out);
        let csv = std::fs::read_to_string(dir.join("nodes.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "status").unwrap();
        let mut counts = std::collections::HashMap::new();
        for line in csv.lines().skip(1) {
            *counts
                .entry(line.split(',').nth(col).unwrap().to_string())
                .or_insert(0usize) += 1;
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        let sum = |key: &str| -> usize {
            summary["branches"]
                .as_array()
                .unwrap()
                .iter()
                .map(|b| b["certified"][key].as_u64().unwrap() as usize)
                .sum()
        };
        assert_eq!(
            counts.get("unreachable").copied().unwrap_or(0),
            sum("unreachable")
        );
        assert_eq!(
            counts.get("undecided").copied().unwrap_or(0),
            sum("undecided")
        );
        assert!(!counts.contains_key("not_found"));
        if width == "4" {
            assert!(
                sum("undecided") > 0,
                "a 4° width limit should leave some undecided"
            );
        }
    }
    let out = run("0");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--certify-width"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
