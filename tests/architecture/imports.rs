//! What a Rust source file refers to inside its crate, read from the text:
//! `use` trees (grouped, nested, `self`, renames) and paths in code, each
//! `crate::`, `super::` or `self::` path made absolute from the crate root
//! (a list of names), comments and string literals aside.

/// The module path of a source file relative to its crate's `src`:
/// `climbing/graph.rs` → `[climbing, graph]`, `climbing/mod.rs` →
/// `[climbing]`, `lib.rs` and `main.rs` → `[]`.
pub fn module_path(relative: &std::path::Path) -> Vec<String> {
    let mut parts: Vec<String> = relative
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The text without comments and with every string and character
/// literal emptied (`"…"` → `""`), so that neither is read as code.
pub fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_before(&chars, i) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while chars.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if chars.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= chars.len() {
                    break;
                }
                if chars[j] == '"' && (0..hashes).all(|h| chars.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            out.push_str("\"\"");
            i += 1;
        } else if c == '\'' && is_char_literal(&chars, i) {
            i += 1;
            while i < chars.len() && chars[i] != '\'' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            out.push_str("' '");
            i += 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(chars: &[char], i: usize) -> bool {
    i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_')
}

/// Whether the `'` at `i` opens a character literal (not a lifetime).
fn is_char_literal(chars: &[char], i: usize) -> bool {
    matches!(
        (chars.get(i + 1), chars.get(i + 2)),
        (Some('\\'), _) | (Some(_), Some('\''))
    )
}

/// A name a `use` binds in a module and the absolute path it stands for.
pub type Binding = (String, Vec<String>);

/// Every path of the crate that `code` (from [`code_only`]) of the module
/// at `own` refers to, absolute from the crate root, and the names its
/// `use` statements bind (re-exports included).
pub fn references(code: &str, own: &[String]) -> (Vec<Vec<String>>, Vec<Binding>) {
    let (mut out, mut bound) = (Vec::new(), Vec::new());
    let mut rest = String::with_capacity(code.len());
    let mut i = 0;
    let bytes = code.as_bytes();
    while i < code.len() {
        if code[i..].starts_with("use ") && (i == 0 || !is_ident(bytes[i - 1])) {
            let end = statement_end(code, i);
            for (path, name) in expand(&code[i + 4..end]) {
                if let Some(p) = absolute(&path, own) {
                    out.push(p.clone());
                    if name != "*" {
                        bound.push((name, p));
                    }
                }
            }
            i = end + 1;
        } else {
            let c = code[i..].chars().next().unwrap();
            rest.push(c);
            i += c.len_utf8();
        }
    }
    // Paths in code: `crate::a::b`, `super::a`, `self::a`.
    let rb = rest.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(k) = rest[from..].find(start) {
            let at = from + k;
            from = at + start.len();
            if at > 0 && (is_ident(rb[at - 1]) || rb[at - 1] == b':') {
                continue;
            }
            let mut end = at;
            while end < rest.len() && (is_ident(rb[end]) || rest[end..].starts_with("::")) {
                end += if rb[end] == b':' { 2 } else { 1 };
            }
            if let Some(p) = absolute(&segments(&rest[at..end]), own) {
                out.push(p);
            }
        }
    }
    (out, bound)
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The index of the `;` that ends the statement starting at `i`.
fn statement_end(code: &str, i: usize) -> usize {
    let mut depth = 0i32;
    for (k, c) in code[i..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ';' if depth <= 0 => return i + k,
            _ => {}
        }
    }
    code.len() - 1
}

/// The paths of a use tree with the names they bind (`a::{b, c::{self,
/// D as E}}` → `a::b` as `b`, `a::c` as `c`, `a::c::D` as `E`; a glob
/// `a::*` → `a` as `*`).
pub fn expand(tree: &str) -> Vec<(Vec<String>, String)> {
    let words: Vec<&str> = tree.split_whitespace().collect();
    let tree = words.join(" ").replace(" as ", "@").replace(' ', "");
    let mut out = Vec::new();
    expand_into(&tree, &mut Vec::new(), &mut out);
    out
}

fn expand_into(tree: &str, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, String)>) {
    for item in split_top(tree) {
        let n = prefix.len();
        match item.find('{') {
            Some(open) => {
                let head = item[..open].trim_end_matches("::");
                prefix.extend(segments(head));
                let inner = &item[open + 1..item.len().saturating_sub(1)];
                expand_into(inner, prefix, out);
            }
            None => {
                let (item, alias) = match item.split_once('@') {
                    Some((item, alias)) => (item, Some(alias)),
                    None => (item, None),
                };
                let mut path = prefix.clone();
                for s in segments(item) {
                    if s != "self" || path.is_empty() {
                        path.push(s);
                    }
                }
                let Some(last) = path.last().cloned() else {
                    continue;
                };
                if last == "*" {
                    path.pop();
                }
                if !path.is_empty() {
                    out.push((path, alias.map_or(last, str::to_string)));
                }
            }
        }
        prefix.truncate(n);
    }
}

fn segments(path: &str) -> Vec<String> {
    path.split("::")
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// The items of a use tree's list at depth 0.
fn split_top(tree: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0, 0);
    for (k, c) in tree.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&tree[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    out.push(&tree[start..]);
    out.into_iter().filter(|s| !s.is_empty()).collect()
}

/// `path` from the crate root (`None` past the root).
fn absolute(path: &[String], own: &[String]) -> Option<Vec<String>> {
    let mut at: Vec<String> = own.to_vec();
    let mut rest = path;
    if rest.len() < 2 {
        return None;
    }
    match rest.first().map(String::as_str) {
        Some("crate") => {
            at.clear();
            rest = &rest[1..];
        }
        Some("super") | Some("self") => {
            while let Some(first) = rest.first() {
                match first.as_str() {
                    "super" => {
                        at.pop()?;
                    }
                    "self" => {}
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
        // Relative to the module (a child module, or another crate's
        // path, which then names nothing of this crate's).
        _ => {}
    }
    at.extend(rest.iter().cloned());
    Some(at)
}
