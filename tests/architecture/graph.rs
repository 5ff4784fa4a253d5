//! A crate's modules and what each file refers to, resolved through `use`
//! re-exports (`crate::Robot` → `robot::Robot` when lib.rs re-exports it),
//! and the cycles of a directed graph.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::imports::{code_only, module_path, references};

/// One source file: its path, its module path and the crate paths it
/// refers to, resolved.
pub struct File {
    pub path: PathBuf,
    pub module: Vec<String>,
    pub uses: Vec<Vec<String>>,
}

/// The non-test sources of one crate directory (`src/`; lib.rs and main.rs
/// both at the root).
pub struct Sources {
    pub modules: BTreeSet<Vec<String>>,
    pub files: Vec<File>,
}

/// Whether a file holds only tests (`tests.rs`, `*_tests.rs`, or under a
/// `tests/` directory of the sources): test code may use the whole crate.
pub fn is_test_file(file: &Path) -> bool {
    let name = file.file_stem().unwrap().to_string_lossy();
    name == "tests"
        || name.ends_with("_tests")
        || file.components().any(|c| c.as_os_str() == "tests")
}

/// The code before a file's in-file test module (`#[cfg(test)] mod tests`).
fn without_tests(code: &str) -> &str {
    match code.find("#[cfg(test)]\nmod tests") {
        Some(k) => &code[..k],
        None => code,
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

impl Sources {
    /// Reads every non-test `.rs` file under `src`.
    pub fn read(src: &Path) -> Sources {
        let mut paths = Vec::new();
        rust_files(src, &mut paths);
        paths.sort();
        let mut modules = BTreeSet::new();
        let mut bindings: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        let mut raw = Vec::new();
        for path in paths {
            let relative = path.strip_prefix(src).unwrap().to_path_buf();
            if is_test_file(&relative) {
                continue;
            }
            let module = module_path(&relative);
            let code = code_only(&std::fs::read_to_string(&path).unwrap());
            let (uses, bound) = references(without_tests(&code), &module);
            bindings.entry(module.clone()).or_default().extend(bound);
            for k in 0..=module.len() {
                modules.insert(module[..k].to_vec());
            }
            raw.push((path, module, uses));
        }
        let resolver = Resolver {
            modules: &modules,
            bindings: &bindings,
        };
        let files = raw
            .into_iter()
            .map(|(path, module, uses)| File {
                uses: uses.iter().map(|u| resolver.resolve(u)).collect(),
                path,
                module,
            })
            .collect();
        Sources { modules, files }
    }

    /// The direct child modules of `module`.
    pub fn children(&self, module: &[String]) -> Vec<String> {
        self.modules
            .iter()
            .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
            .map(|m| m[module.len()].clone())
            .collect()
    }
}

struct Resolver<'a> {
    modules: &'a BTreeSet<Vec<String>>,
    bindings: &'a BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
}

impl Resolver<'_> {
    /// `path` with every name a module re-exports replaced by what it
    /// stands for, until it names a module or an item defined in one.
    fn resolve(&self, path: &[String]) -> Vec<String> {
        let mut p = path.to_vec();
        for _ in 0..16 {
            let mut k = 0;
            while k < p.len() && self.modules.contains(&p[..=k]) {
                k += 1;
            }
            if k == p.len() {
                return p;
            }
            let target = self.bindings.get(&p[..k]).and_then(|b| b.get(&p[k]));
            match target {
                Some(t) if t[..] != p[..=k] => {
                    let mut q = t.clone();
                    q.extend(p[k + 1..].iter().cloned());
                    p = q;
                }
                _ => return p,
            }
        }
        p
    }
}

/// The cycles of the graph `edges` (node → nodes), each as the nodes of
/// one strongly connected component of two or more nodes, sorted.
pub fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let nodes: BTreeSet<&String> = edges
        .iter()
        .flat_map(|(a, bs)| std::iter::once(a).chain(bs))
        .collect();
    let reaches = |from: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(n) = stack.pop() {
            for m in edges.get(&n).into_iter().flatten() {
                if seen.insert(m.clone()) {
                    stack.push(m.clone());
                }
            }
        }
        seen
    };
    let reach: BTreeMap<&String, BTreeSet<String>> =
        nodes.iter().map(|n| (*n, reaches(n))).collect();
    let mut out: BTreeSet<Vec<String>> = BTreeSet::new();
    for n in &nodes {
        let component: Vec<String> = nodes
            .iter()
            .filter(|m| *m == n || (reach[*n].contains(**m) && reach[*m].contains(*n)))
            .map(|m| (*m).clone())
            .collect();
        if component.len() > 1 {
            out.insert(component);
        }
    }
    out.into_iter().collect()
}
