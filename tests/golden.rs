//! The outputs of `hyrecro workspace` stay what they were when this file
//! was written (before the library/binary split): nodes.csv, projected on
//! its original 15 columns, hashes to the same SHA-256, and summary.json
//! holds every recorded field with the same value (its timing aside).
//! Later columns and fields may be added; none of these may change. The
//! robot alone (`--no-structure`) is what the outputs were then: the beams
//! of the scenes were drawn only.
//!
//! A deliberate change of results updates the hashes and the files in
//! `tests/golden/` in the same commit, saying why.

use std::process::Command;

use sha2::{Digest, Sha256};

/// The columns nodes.csv had: the projection that is hashed.
const COLUMNS: [&str; 15] = [
    "ix",
    "iy",
    "iz",
    "px",
    "py",
    "pz",
    "sigma1",
    "sigma2",
    "reachable",
    "boundary",
    "barrier",
    "component",
    "phi1_b",
    "psi_b",
    "alpha_b",
];

/// (name, arguments, SHA-256 of nodes.csv's original columns).
const CASES: [(&str, &[&str], &str); 5] = [
    (
        "ex1",
        &["--example", "1", "--no-structure"],
        "2f05730769103d32400a58e02c2b5bee0e94bfe71fe1c8064617db8d28dac224",
    ),
    (
        "ex2",
        &["--example", "2", "--no-structure"],
        "c404282242b30aa5e222299b2d922177139b5da38c5e01d231e07cc0702e651e",
    ),
    (
        "ex3",
        &["--example", "3"],
        "604879a5eaa5fd9393aa592447296c8f9eedc848eeeedd9297a46c78c692191a",
    ),
    (
        "mc1",
        &[
            "--example",
            "1",
            "--no-structure",
            "--method",
            "monte-carlo",
            "--grid",
            "41x26",
        ],
        "7c07644b29ac76cee285e8df8d01d365f62e187d5b7a9163252f356be407549a",
    ),
    (
        "mc2",
        &[
            "--example",
            "2",
            "--no-structure",
            "--method",
            "monte-carlo",
            "--grid",
            "41x26",
        ],
        "e282f3e55778d198e72f8ab9b2f802351671f48a802b8f5c3d0ad713c8fa8a1f",
    ),
];

/// nodes.csv with only [`COLUMNS`], in that order, as the file had them.
fn projected(csv: &str) -> String {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let index: Vec<usize> = COLUMNS
        .iter()
        .map(|c| header.iter().position(|h| h == c).expect("column present"))
        .collect();
    let mut out = COLUMNS.join(",") + "\n";
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let row: Vec<&str> = index.iter().map(|&k| cells[k]).collect();
        out += &row.join(",");
        out.push('\n');
    }
    out
}

/// Every field of `golden` is in `actual` with the same value.
fn contains(actual: &serde_json::Value, golden: &serde_json::Value, path: &str) {
    match golden {
        serde_json::Value::Object(fields) => {
            for (k, v) in fields {
                let a = actual
                    .get(k)
                    .unwrap_or_else(|| panic!("{path}.{k} missing in {actual}"));
                contains(a, v, &format!("{path}.{k}"));
            }
        }
        serde_json::Value::Array(items) => {
            let a = actual
                .as_array()
                .unwrap_or_else(|| panic!("{path}: not an array"));
            assert_eq!(a.len(), items.len(), "{path}: length");
            for (k, (x, g)) in a.iter().zip(items).enumerate() {
                contains(x, g, &format!("{path}[{k}]"));
            }
        }
        _ => assert_eq!(actual, golden, "{path}"),
    }
}

#[test]
fn workspace_outputs_are_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    for (name, args, hash) in CASES {
        let out = dir.path().join(name);
        let status = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
            .arg("workspace")
            .args(args)
            .args(["--quiet", "--csv", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success(), "{name}");
        let csv = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
        let digest = format!("{:x}", Sha256::digest(projected(&csv).as_bytes()));
        assert_eq!(digest, hash, "{name}: nodes.csv changed");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let golden: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("tests/golden/{name}-summary.json")).unwrap(),
        )
        .unwrap();
        contains(&summary, &golden, name);
    }
}
