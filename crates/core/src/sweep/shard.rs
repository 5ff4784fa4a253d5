//! Shards of a sweep: which designs a process computes ([`Shard`]), and the
//! file it writes ([`ShardFile`], `shard-K-of-N.json`), checked on its own
//! before any merge ([`ShardFile::check`]).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::files::write_atomically;

use super::design::is_key;
use super::row::SweepRow;

/// Which part of a sweep a process computes: designs k with k mod `of` =
/// `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard (0-based).
    pub index: usize,
    /// The number of shards.
    pub of: usize,
}

impl Shard {
    /// Parses `K/N` with 0 ≤ K < N; the error (field `shard`) quotes the
    /// text.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::invalid(
                "shard",
                format!("`{text}`: expected K/N with 0 ≤ K < N, e.g. 0/4"),
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, of) = (
            k.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        Shard { index, of }.check()
    }

    /// The shard itself when 0 ≤ index < of, else an error naming it.
    pub(crate) fn check(self) -> Result<Shard> {
        if self.of == 0 || self.index >= self.of {
            return Err(Error::invalid(
                "shard",
                format!(
                    "`{}/{}`: expected K/N with 0 ≤ K < N, e.g. 0/4",
                    self.index, self.of
                ),
            ));
        }
        Ok(self)
    }

    /// Whether design `design` belongs to this shard (never for an invalid
    /// shard).
    pub fn holds(&self, design: usize) -> bool {
        self.of != 0 && design % self.of == self.index
    }

    /// How many of `designs` designs (indices 0…designs−1) it holds (none
    /// for an invalid shard).
    pub(crate) fn count(&self, designs: usize) -> usize {
        if self.of == 0 || self.index >= self.of || self.index >= designs {
            0
        } else {
            (designs - 1 - self.index) / self.of + 1
        }
    }

    /// The shard file's name in an output directory.
    pub fn file_name(&self) -> String {
        format!("shard-{}-of-{}.json", self.index, self.of)
    }

    /// The shard of a file name `shard-K-of-N.json` (any K, N), if it has
    /// that form.
    pub(crate) fn from_file_name(name: &str) -> Option<Shard> {
        let rest = name.strip_prefix("shard-")?.strip_suffix(".json")?;
        let (k, n) = rest.split_once("-of-")?;
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !(digits(k) && digits(n)) {
            return None;
        }
        Some(Shard {
            index: k.parse().ok()?,
            of: n.parse().ok()?,
        })
    }
}

/// A scene of a sweep as its shards record it: its name and how many
/// branches (rows) a valid design has on it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ShardScene {
    /// The scene's name.
    pub name: String,
    /// The slice's IK branches (4 in case 1, 2 in case 2; 0 when the
    /// slice itself is invalid: every design then has an error row).
    pub branches: usize,
}

/// A shard file: its sweep's definition hash, keys and scenes, its place,
/// its rows.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardFile {
    /// The definition hash of the sweep (`super::SweepSpec::definition_hash`).
    pub sweep: String,
    /// Which shard.
    pub shard: Shard,
    /// The number of designs of the whole sweep.
    pub designs: usize,
    /// The varied keys, in order.
    pub keys: Vec<String>,
    /// The scenes, in order.
    pub scenes: Vec<ShardScene>,
    /// The arguments of the `hyrecro sweep` that wrote it, without
    /// `--shard`, `--out` and `--quiet` (empty when unknown): what
    /// [`super::merge()`] prints to re-run a missing shard. Not part of the
    /// definition (one sweep can be spelled in several ways).
    #[serde(default)]
    pub command: Vec<String>,
    /// The rows of this shard's designs, in design order.
    pub rows: Vec<SweepRow>,
}

impl ShardFile {
    /// Parses and [`check`](Self::check)s a shard file's bytes; the error
    /// says why they are not a sound shard (not naming the file).
    pub(crate) fn from_json(bytes: &[u8]) -> std::result::Result<ShardFile, String> {
        let file: ShardFile =
            serde_json::from_slice(bytes).map_err(|e| format!("not a shard file: {e}"))?;
        file.check()?;
        Ok(file)
    }

    /// Checks the file on its own: a valid shard (index < of, of > 0),
    /// `section.field` keys, at least one scene, and exactly the rows its
    /// designs give — each design of this shard (k < designs, k mod of =
    /// index) once, in order, with a value per key, and per scene, in
    /// order, either one error row or one row per branch.
    pub(crate) fn check(&self) -> std::result::Result<(), String> {
        let Shard { index, of } = self.shard;
        self.shard.check().map_err(|e| e.to_string())?;
        if let Some(k) = self.keys.iter().find(|k| !is_key(k)) {
            return Err(format!("key {k:?} is not a `section.field` key"));
        }
        if self.scenes.is_empty() {
            return Err("no scenes".into());
        }
        let mut rows = self.rows.as_slice();
        let mut seen = 0usize;
        let mut last: Option<usize> = None;
        while let Some(first) = rows.first() {
            let d = &first.design;
            if d.index >= self.designs {
                return Err(format!(
                    "design {} is not one of the sweep's {} designs",
                    d.index, self.designs
                ));
            }
            if !self.shard.holds(d.index) {
                return Err(format!(
                    "design {} belongs to shard {}/{of}, not to this one ({index}/{of})",
                    d.index,
                    d.index % of
                ));
            }
            if last.is_some_and(|l| d.index <= l) {
                return Err(format!(
                    "design {}'s rows are out of order or given twice",
                    d.index
                ));
            }
            if d.values.len() != self.keys.len() {
                return Err(format!(
                    "design {} has {} values for {} keys",
                    d.index,
                    d.values.len(),
                    self.keys.len()
                ));
            }
            let expected = index.saturating_add(seen.saturating_mul(of));
            if d.index != expected {
                return Err(format!("design {expected} is missing"));
            }
            let group = rows
                .iter()
                .take_while(|r| r.design.index == d.index)
                .count();
            let (mine, rest) = rows.split_at(group);
            self.check_design(mine)?;
            rows = rest;
            last = Some(d.index);
            seen += 1;
        }
        let expected = self.shard.count(self.designs);
        if seen != expected {
            return Err(format!(
                "{seen} designs, {expected} expected (design {} is missing)",
                index.saturating_add(seen.saturating_mul(of))
            ));
        }
        Ok(())
    }

    /// The rows of one design: the same values throughout, and per scene
    /// one error row or one metrics row per distinct branch.
    fn check_design(&self, rows: &[SweepRow]) -> std::result::Result<(), String> {
        let design = &rows[0].design;
        let k = design.index;
        if rows.iter().any(|r| r.design != *design) {
            return Err(format!("design {k}'s rows disagree on its values"));
        }
        let mut rows = rows;
        for scene in &self.scenes {
            let here = rows.iter().take_while(|r| r.scene == scene.name).count();
            let (mine, rest) = rows.split_at(here);
            let error_row =
                |r: &SweepRow| r.sigma.is_none() && r.error.is_some() && r.metrics.is_none();
            let branch_row =
                |r: &SweepRow| r.sigma.is_some() && r.error.is_none() && r.metrics.is_some();
            let sigmas: BTreeSet<[i8; 2]> = mine.iter().filter_map(|r| r.sigma).collect();
            let sound = (mine.len() == 1 && error_row(&mine[0]))
                || (scene.branches > 0
                    && mine.len() == scene.branches
                    && mine.iter().all(branch_row)
                    && sigmas.len() == mine.len());
            if !sound {
                return Err(format!(
                    "design {k} has {} rows for scene `{}`: expected one per branch ({}, distinct) or one error row",
                    mine.len(),
                    scene.name,
                    scene.branches
                ));
            }
            rows = rest;
        }
        if let Some(r) = rows.first() {
            return Err(format!(
                "design {k} has a row for scene `{}`, not one of the sweep's scenes in order",
                r.scene
            ));
        }
        Ok(())
    }

    /// Writes the file as `DIR/shard-K-of-N.json` (atomically); returns
    /// its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let path = dir.join(self.shard.file_name());
        let text = serde_json::to_string(self)
            .map_err(|e| Error::invalid("shard", format!("{}: {e}", path.display())))?;
        write_atomically(&path, |out| out.write_all(text.as_bytes()))?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// `count` is the number of designs `holds`, without a walk; a bad
        /// shard holds none and never divides by zero.
        #[test]
        fn count_is_what_holds_holds(index in 0usize..12, of in 0usize..12, designs in 0usize..60) {
            let shard = Shard { index, of };
            let held = (0..designs).filter(|&k| shard.holds(k)).count();
            prop_assert_eq!(shard.count(designs), held);
            prop_assert_eq!(shard.check().is_ok(), of > 0 && index < of);
        }

        /// File names round-trip; other names are not shards.
        #[test]
        fn file_names_round_trip(index in any::<usize>(), of in any::<usize>(), junk in "[a-z0-9-]{0,12}") {
            let shard = Shard { index, of };
            prop_assert_eq!(Shard::from_file_name(&shard.file_name()), Some(shard));
            prop_assert_eq!(Shard::from_file_name(&format!("x{junk}.json")), None);
            prop_assert_eq!(Shard::from_file_name(&format!("shard-{junk}.json")).is_some(), {
                let mut parts = junk.split("-of-");
                let digits = |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) && s.parse::<usize>().is_ok());
                digits(parts.next()) && digits(parts.next()) && parts.next().is_none()
            });
        }
    }

    #[test]
    fn parse_names_the_value() {
        for bad in ["7/2", "0/0", "1", "a/b", "-1/2"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with("invalid `shard`: `"), "{e}");
        }
        assert_eq!(Shard::parse(" 1 / 4 ").unwrap(), Shard { index: 1, of: 4 });
    }
}
