//! `hyrecro merge`: the shards of a sweep assembled into its rows, in the
//! order of a single run. Every shard file is checked on its own
//! ([`ShardFile::check`]) and against the others (one sweep, each shard
//! once, none missing) before anything is written; a missing shard is
//! named with the command that re-runs just it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

use super::row::SweepRow;
use super::shard::{Shard, ShardFile};

/// A merged sweep: its keys and rows (design order, as a single run).
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The varied keys, in order.
    pub keys: Vec<String>,
    /// Every row of every shard, in design order.
    pub rows: Vec<SweepRow>,
    /// The shard files merged.
    pub shards: usize,
}

/// The shard files named by `paths` as (name, bytes): a file as it is, a
/// directory as every `shard-K-of-N.json` in it (sorted by N, then K). An
/// error names a path that cannot be read or a directory without shards.
pub(crate) fn read_shards(paths: &[PathBuf]) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            for entry in std::fs::read_dir(path).map_err(|e| Error::io(path, e))? {
                let entry = entry.map_err(|e| Error::io(path, e))?;
                let name = entry.file_name().to_string_lossy().to_string();
                if let Some(shard) = Shard::from_file_name(&name) {
                    found.push(((shard.of, shard.index, name), entry.path()));
                }
            }
            if found.is_empty() {
                return Err(Error::invalid(
                    "merge",
                    format!(
                        "{} holds no shard files (shard-K-of-N.json)",
                        path.display()
                    ),
                ));
            }
            found.sort();
            for (_, file) in found {
                let bytes = std::fs::read(&file).map_err(|e| Error::io(&file, e))?;
                files.push((file.display().to_string(), bytes));
            }
        } else {
            let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
            files.push((path.display().to_string(), bytes));
        }
    }
    Ok(files)
}

/// `read_shards` then [`merge`].
pub fn merge_paths(paths: &[PathBuf]) -> Result<Merged> {
    merge(&read_shards(paths)?)
}

/// Assembles the rows of a sweep from all its shard files, given as (name,
/// bytes) — the names are paths, for messages and for the re-run command.
/// Refuses, naming the files: one that is not a sound shard (garbage, an
/// index ≥ of, of = 0, rows missing, duplicated or of another shard), a
/// shard of another sweep (definition hash, keys, scenes, design count or
/// shard count differ), a shard given twice, and missing shards (with the
/// `sbatch --array=…` line that re-runs just those). Never panics.
pub fn merge(files: &[(String, Vec<u8>)]) -> Result<Merged> {
    let bad = |reason: String| Error::invalid("merge", reason);
    if files.is_empty() {
        return Err(bad("no shard files given".into()));
    }
    let mut parsed = Vec::with_capacity(files.len());
    for (name, bytes) in files {
        let file = ShardFile::from_json(bytes).map_err(|why| bad(format!("{name}: {why}")))?;
        parsed.push((name.as_str(), file));
    }
    let (first_name, first) = &parsed[0];
    let of = first.shard.of;
    let mut seen: BTreeMap<usize, &str> = BTreeMap::new();
    for (name, f) in &parsed {
        if f.sweep != first.sweep
            || f.keys != first.keys
            || f.designs != first.designs
            || f.scenes != first.scenes
        {
            return Err(bad(format!(
                "{name} belongs to another sweep (definition {}, not {} of {first_name})",
                f.sweep, first.sweep
            )));
        }
        if f.shard.of != of {
            return Err(bad(format!(
                "{name} is shard {}/{} but {first_name} is one of {of}",
                f.shard.index, f.shard.of
            )));
        }
        if let Some(other) = seen.insert(f.shard.index, name) {
            return Err(bad(format!(
                "shard {}/{of} is given twice: {other} and {name}",
                f.shard.index
            )));
        }
    }
    if seen.len() < of {
        let dir = Path::new(first_name).parent().unwrap_or(Path::new(""));
        let command = parsed
            .iter()
            .map(|(_, f)| &f.command)
            .find(|c| !c.is_empty());
        let present: Vec<usize> = seen.keys().copied().collect();
        return Err(bad(missing_message(&present, of, dir, command)));
    }
    let keys = first.keys.clone();
    let mut rows: Vec<SweepRow> = parsed.into_iter().flat_map(|(_, f)| f.rows).collect();
    // Stable: within a design, the scene and branch order of its shard.
    rows.sort_by_key(|r| r.design.index);
    Ok(Merged {
        keys,
        rows,
        shards: files.len(),
    })
}

/// The ranges of shard indices in 0…of−1 not in `present` (sorted).
fn missing_ranges(present: &[usize], of: usize) -> Vec<(usize, usize)> {
    let mut ranges = Vec::new();
    let mut next = 0;
    for &p in present.iter().chain([&of]) {
        if p > next {
            ranges.push((next, p - 1));
        }
        next = p.saturating_add(1);
    }
    ranges
}

/// Quotes a word for a POSIX shell when it needs it.
fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"_-+=:,./@%^".contains(&b));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Names the missing shards and gives the commands that re-run just
/// those: the `sbatch --array=…` line of `examples/slurm/sweep.sbatch`
/// when the shards are in its layout (`OUT/shards/`), and the plain
/// `hyrecro sweep … --shard K/N` lines.
fn missing_message(
    present: &[usize],
    of: usize,
    dir: &Path,
    command: Option<&Vec<String>>,
) -> String {
    const LISTED: usize = 10;
    let ranges = missing_ranges(present, of);
    let count = of - present.len();
    let mut names: Vec<String> = Vec::new();
    'list: for &(a, b) in &ranges {
        for k in a..=b {
            if names.len() == LISTED {
                break 'list;
            }
            names.push(format!("{k}/{of}"));
        }
    }
    let mut text = format!("missing shard(s) {}", names.join(", "));
    if count > names.len() {
        text += &format!(" and {} more", count - names.len());
    }
    text += &format!(" ({count} of {of})");
    let args = match command {
        Some(c) => c
            .iter()
            .map(|w| shell_word(w))
            .collect::<Vec<_>>()
            .join(" "),
        None => "SWEEP-ARGS…".to_string(),
    };
    let array: Vec<String> = ranges
        .iter()
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    if dir.file_name().is_some_and(|n| n == "shards") {
        let out = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.display().to_string(),
            _ => ".".to_string(),
        };
        text += &format!(
            "; re-run just those (from where the array was submitted), then merge again:\n  sbatch --array={} --export=ALL,HYRECRO_SHARDS={of} examples/slurm/sweep.sbatch {} {args}",
            array.join(","),
            shell_word(&out)
        );
        text += "\nor without Slurm:";
    } else {
        text += "; re-run just those, then merge again:";
    }
    let out = if dir.as_os_str().is_empty() {
        ".".to_string()
    } else {
        dir.display().to_string()
    };
    for name in names.iter().take(3) {
        text += &format!(
            "\n  hyrecro sweep {args} --shard {name} --out {}",
            shell_word(&out)
        );
    }
    if count > 3 {
        text += "\n  …";
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_ranges_are_the_gaps() {
        assert_eq!(missing_ranges(&[0, 1, 3], 6), vec![(2, 2), (4, 5)]);
        assert_eq!(missing_ranges(&[], 3), vec![(0, 2)]);
        assert_eq!(missing_ranges(&[0, 1, 2], 3), vec![]);
        // No walk over a huge `of`.
        assert_eq!(
            missing_ranges(&[5], usize::MAX),
            vec![(0, 4), (6, usize::MAX - 1)]
        );
    }

    #[test]
    fn shell_words_are_quoted_when_needed() {
        assert_eq!(shell_word("geometry.t=12:18:4"), "geometry.t=12:18:4");
        assert_eq!(shell_word("a b"), "'a b'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
    }
}
