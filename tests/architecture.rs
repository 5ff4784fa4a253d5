//! The layers of `docs/architecture.md`, checked on the sources (their
//! `use` trees and paths, parsed: grouped imports, `super::`, re-exports;
//! comments and strings aside): no module of the core crate refers to a
//! module above it, no files inside a module refer to each other in a
//! circle, docs/architecture.md's import table is the code's, the core
//! crate names neither Rerun nor clap, and no source file is over 500
//! lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The core crate's top-level modules, bottom layer first: a module may use
/// only those before it (and itself).
const LAYERS: [&str; 28] = [
    "error",
    "files",
    "progress",
    "interval",
    "random",
    "cache",
    "robot",
    "mechanism",
    "leg",
    "kinematics",
    "collision",
    "statics",
    "timing",
    "structure",
    "formats",
    "feasibility",
    "motion",
    "certify",
    "workspace",
    "trajectory",
    "decision",
    "inspect",
    "forward",
    "planning",
    "scene",
    "climbing",
    "script",
    "sweep",
];

#[path = "architecture/graph.rs"]
mod graph;
#[path = "architecture/imports.rs"]
mod imports;

use graph::{Sources, cycles};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The code of a file without its comments.
fn code(text: &str) -> String {
    imports::code_only(text)
}

/// What each top-level module of the core uses (other top-level modules,
/// by `use` trees and paths in code, resolved through re-exports), in
/// layer order.
fn core_imports() -> BTreeMap<String, Vec<String>> {
    let core = Sources::read(&root().join("crates/core/src"));
    let rank: BTreeMap<&str, usize> = LAYERS.iter().enumerate().map(|(k, m)| (*m, k)).collect();
    let mut out: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
    for file in &core.files {
        let Some(own) = file.module.first() else {
            continue; // lib.rs
        };
        assert!(
            rank.contains_key(own.as_str()),
            "{}: module `{own}` is not in LAYERS",
            file.path.display()
        );
        let used = out.entry(own.clone()).or_default();
        for u in &file.uses {
            if let Some(&r) = u.first().and_then(|m| rank.get(m.as_str()))
                && u[0] != *own
            {
                used.insert(r);
            }
        }
    }
    assert!(core.files.len() > 50, "only {} sources", core.files.len());
    out.into_iter()
        .map(|(m, used)| (m, used.into_iter().map(|r| LAYERS[r].to_string()).collect()))
        .collect()
}

#[test]
fn no_module_of_the_core_uses_one_above_it() {
    let rank: BTreeMap<&str, usize> = LAYERS.iter().enumerate().map(|(k, m)| (*m, k)).collect();
    let mut violations = Vec::new();
    for (module, used) in core_imports() {
        for u in used {
            if rank[u.as_str()] > rank[module.as_str()] {
                violations.push(format!("{module} uses {u}"));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "upward imports:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_parser_reads_grouped_relative_and_re_exported_paths() {
    // A deliberate upward import in each form is seen.
    let own = vec!["robot".to_string()];
    for text in [
        "use crate::{error::Error, workspace::{self, Slice}};",
        "use super::workspace::compute;",
        "fn f() { crate::workspace::compute(); }",
        "pub(crate) use crate::workspace::{Options as O};",
    ] {
        let (uses, _) = imports::references(&imports::code_only(text), &own);
        assert!(
            uses.iter()
                .any(|u| u.first().is_some_and(|m| m == "workspace")),
            "{text}: {uses:?}"
        );
    }
    // Strings and comments are not code.
    let text = "// use crate::workspace::x;\nlet s = \"crate::workspace::y\";";
    assert!(
        imports::references(&imports::code_only(text), &own)
            .0
            .is_empty()
    );
    // A cycle of three and a pair.
    let edges: BTreeMap<String, BTreeSet<String>> =
        [("a", "b"), ("b", "c"), ("c", "a"), ("d", "a")]
            .iter()
            .fold(BTreeMap::new(), |mut m, (x, y)| {
                m.entry(x.to_string()).or_default().insert(y.to_string());
                m
            });
    assert_eq!(
        cycles(&edges),
        vec![vec!["a".to_string(), "b".into(), "c".into()]]
    );
}

/// The files (or directories) directly inside each module that refer to
/// each other in a circle, in the sources under `src`.
fn file_circles(src: &str) -> Vec<String> {
    let sources = Sources::read(&root().join(src));
    let mut out = Vec::new();
    for module in &sources.modules {
        let units = sources.children(module);
        if units.len() < 2 {
            continue;
        }
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for file in &sources.files {
            if file.module.len() <= module.len() || !file.module.starts_with(module) {
                continue;
            }
            let from = &file.module[module.len()];
            for u in &file.uses {
                if u.len() > module.len() && u.starts_with(module) {
                    let to = &u[module.len()];
                    if to != from && units.contains(to) {
                        edges.entry(from.clone()).or_default().insert(to.clone());
                    }
                }
            }
        }
        for c in cycles(&edges) {
            out.push(format!("{src}/{}: {}", module.join("/"), c.join(" ↔ ")));
        }
    }
    out
}

#[test]
fn no_circle_of_files_inside_a_module() {
    let circles: Vec<String> = ["crates/core/src", "src", "crates/python/src"]
        .iter()
        .flat_map(|src| file_circles(src))
        .collect();
    assert!(
        circles.is_empty(),
        "files that use each other in a circle:\n{}",
        circles.join("\n")
    );
}

/// docs/architecture.md's table "What each module imports", as the code
/// gives it.
fn import_table() -> String {
    let imports = core_imports();
    let mut table = String::from("| module | uses |\n|---|---|\n");
    for module in LAYERS {
        let used = imports.get(module).cloned().unwrap_or_default();
        let used = if used.is_empty() {
            "—".to_string()
        } else {
            used.iter()
                .map(|u| format!("`{u}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        table += &format!("| `{module}` | {used} |\n");
    }
    table
}

#[test]
fn docs_architecture_gives_the_imports_of_the_code() {
    let path = root().join("docs/architecture.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let start = doc.find("| module | uses |").expect("the import table");
    let end = doc[start..]
        .find("\n\n")
        .map_or(doc.len(), |k| start + k + 1);
    let table = import_table();
    if std::env::var_os("HYRECRO_WRITE_DOCS").is_some() {
        let text = format!("{}{table}{}", &doc[..start], &doc[end..]);
        std::fs::write(&path, text).unwrap();
        return;
    }
    assert_eq!(
        &doc[start..end],
        table,
        "docs/architecture.md's import table differs from the code; \
         `HYRECRO_WRITE_DOCS=1 cargo test --release --test architecture` writes it"
    );
}

#[test]
fn the_core_crate_names_neither_rerun_nor_clap() {
    let manifest = std::fs::read_to_string(root().join("crates/core/Cargo.toml")).unwrap();
    for name in ["rerun", "clap", "anyhow", "indicatif"] {
        assert!(
            !manifest.lines().any(|l| l.trim_start().starts_with(name)),
            "crates/core/Cargo.toml depends on {name}"
        );
    }
    let mut files = Vec::new();
    sources(&root().join("crates/core/src"), &mut files);
    for file in files {
        let text = code(&std::fs::read_to_string(&file).unwrap());
        assert!(!text.contains("rerun::"), "{} uses rerun", file.display());
        assert!(!text.contains("clap::"), "{} uses clap", file.display());
    }
}

#[test]
fn no_source_file_is_over_500_lines() {
    let mut files = Vec::new();
    for dir in ["src", "crates/core/src", "examples", "crates/core/examples"] {
        let dir = root().join(dir);
        if dir.exists() {
            sources(&dir, &mut files);
        }
    }
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > 500).then(|| format!("{} ({n} lines)", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over 500 lines:\n{}",
        long.join("\n")
    );
}

/// The functions of `text` longer than `limit` lines (from `fn` to its
/// closing brace at the same indentation), before any in-file test
/// module, as (first line, name, lines).
fn long_functions(text: &str, limit: usize) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let end = (0..lines.len())
        .find(|&k| {
            lines[k].starts_with("#[cfg(test)]")
                && lines.get(k + 1).is_some_and(|l| l.starts_with("mod tests"))
        })
        .unwrap_or(lines.len());
    let mut out = Vec::new();
    let mut i = 0;
    while i < end {
        let line = lines[i];
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let rest = ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe "]
            .iter()
            .fold(trimmed, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(name) = rest.strip_prefix("fn ") else {
            i += 1;
            continue;
        };
        let name: String = name
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // Its body: the first line with `{`, unless a `;` ends a signature first.
        let mut j = i;
        while j < end && !lines[j].contains('{') && !lines[j].trim_end().ends_with(';') {
            j += 1;
        }
        if j >= end || !lines[j].contains('{') {
            i = j + 1;
            continue;
        }
        let close = format!("{}}}", " ".repeat(indent));
        let mut k = j + 1;
        while k < end
            && !(lines[k].starts_with(&close)
                && lines[k].len() - lines[k].trim_start().len() == indent)
        {
            k += 1;
        }
        if k - i + 1 > limit {
            out.push((i + 1, name, k - i + 1));
        }
        i = k + 1;
    }
    out
}

#[test]
fn no_production_function_is_over_80_lines() {
    // A deliberate long function is found.
    let long = format!("fn f() {{\n{}}}\n", "    let x = 1;\n".repeat(80));
    assert_eq!(long_functions(&long, 80).len(), 1);
    assert!(long_functions("fn f() {\n    g();\n}\n", 80).is_empty());
    let mut found = Vec::new();
    for dir in ["src", "crates/core/src", "crates/python/src"] {
        let mut files = Vec::new();
        sources(&root().join(dir), &mut files);
        for file in files {
            if graph::is_test_file(file.strip_prefix(root().join(dir)).unwrap()) {
                continue;
            }
            let text = std::fs::read_to_string(&file).unwrap();
            for (line, name, n) in long_functions(&text, 80) {
                found.push(format!("{}:{line} {name} ({n} lines)", file.display()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "functions over 80 lines:\n{}",
        found.join("\n")
    );
}
