//! The docs' cross-references hold: every `docs/NAME.md "Heading"` the
//! README and docs cite names a heading of that file, and every path they
//! quote in backticks (`src/…`, `crates/…`, `tests/…`, `examples/…`,
//! `assets/…`, `docs/…`, braces expanded) exists.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every docs/*.md, with their text.
fn documents() -> Vec<(PathBuf, String)> {
    let mut paths = vec![root().join("README.md")];
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "md") {
            paths.push(p);
        }
    }
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

/// The headings of a Markdown text (without the `#`s) and its paragraphs'
/// bold lead-ins.
fn headings(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            out.push(line.trim_start_matches('#').trim().to_string());
        } else if !in_code && let Some(bold) = line.strip_prefix("**") {
            // A paragraph's bold lead-in names it too.
            out.push(bold.split("**").next().unwrap_or("").to_string());
        }
    }
    out
}

/// Every (file, heading) cited as `docs/FILE.md "Heading"` (optionally
/// with a backtick, a comma or a parenthesis between).
fn cited_headings(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = text[from..].find("docs/") {
        let at = from + k + 5;
        from = at;
        let name: String = text[at..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
            .collect();
        let Some(file) = name.strip_suffix(".md").map(|n| format!("{n}.md")) else {
            continue;
        };
        let rest = &text[at + file.len()..];
        let rest = rest.trim_start_matches(['`', ',', ' ', '(']);
        if let Some(quoted) = rest.strip_prefix('"')
            && let Some(end) = quoted.find('"')
        {
            let words: Vec<&str> = quoted[..end].split_whitespace().collect();
            out.push((file, words.join(" ")));
        }
    }
    out
}

/// `a/{b,c}/d` → `a/b/d`, `a/c/d`.
fn expand_braces(path: &str) -> Vec<String> {
    let (Some(open), Some(close)) = (path.find('{'), path.find('}')) else {
        return vec![path.to_string()];
    };
    path[open + 1..close]
        .split(',')
        .flat_map(|alt| expand_braces(&format!("{}{alt}{}", &path[..open], &path[close + 1..])))
        .collect()
}

/// Every repository path quoted in backticks.
fn quoted_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for piece in text.split('`').skip(1).step_by(2) {
        let first = piece.split_whitespace().next().unwrap_or("");
        let is_path = ["src/", "crates/", "tests/", "examples/", "assets/", "docs/"]
            .iter()
            .any(|p| first.starts_with(p));
        if is_path && first == piece && !first.contains('*') && !first.contains("NAME") {
            out.extend(expand_braces(first.trim_end_matches([',', '.', ':', ')'])));
        }
    }
    out
}

#[test]
fn cited_headings_exist() {
    let docs = documents();
    let mut missing = Vec::new();
    for (path, text) in &docs {
        for (file, heading) in cited_headings(text) {
            let target = root().join("docs").join(&file);
            let Ok(target_text) = std::fs::read_to_string(&target) else {
                missing.push(format!("{}: docs/{file} does not exist", path.display()));
                continue;
            };
            if !headings(&target_text).iter().any(|h| h.contains(&heading)) {
                missing.push(format!(
                    "{}: docs/{file} has no heading \"{heading}\"",
                    path.display()
                ));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "broken cross-references:\n{}",
        missing.join("\n")
    );
}

#[test]
fn quoted_paths_exist() {
    let mut missing = Vec::new();
    for (path, text) in documents() {
        for p in quoted_paths(&text) {
            if !Path::new(&root().join(&p)).exists() {
                missing.push(format!("{}: `{p}`", path.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_checks_find_a_deliberate_break() {
    let text = "see docs/model.md, \"No such heading\" and `src/no_such_file.rs`";
    assert_eq!(
        cited_headings(text),
        vec![("model.md".to_string(), "No such heading".to_string())]
    );
    assert_eq!(quoted_paths(text), vec!["src/no_such_file.rs".to_string()]);
    assert_eq!(expand_braces("a/{b,c}.toml"), vec!["a/b.toml", "a/c.toml"]);
    assert!(
        headings("# One\n```\n# not\n```\n## Two\n**Three** x\n") == vec!["One", "Two", "Three"]
    );
    assert_eq!(
        cited_headings("docs/model.md (\"Two\nwords\")"),
        vec![("model.md".to_string(), "Two words".to_string())]
    );
}
