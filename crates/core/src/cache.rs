//! A result cache on disk (`--cache DIR`): entries keyed by a hash of
//! everything that decides a result (robot, scene, method, grid, seed,
//! options, crate version), each with a checksum of its content, so that a
//! corrupt or partial entry is detected and recomputed, never trusted.
//!
//! An entry is the file `DIR/<key>.entry`: the line `hyrecro-cache 1`, the
//! content's length and FNV-1a 64 checksum (hex) on the next line, then the
//! content. Entries are written to a temporary file and renamed, so a
//! crashed writer leaves no entry at all.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::files::{create_dir, write_atomically};

const MAGIC: &str = "hyrecro-cache 1";

/// FNV-1a 64 of `bytes`.
pub(crate) fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The key of a result: a hash of its description parts and the crate's
/// version (32 hex digits: two FNV-1a 64 hashes of the parts, forwards and
/// with a salt).
pub fn key(parts: &[&str]) -> String {
    let mut text = String::from(env!("CARGO_PKG_VERSION"));
    for p in parts {
        text.push('\u{1f}');
        text.push_str(p);
    }
    let salted = format!("salt\u{1f}{text}");
    format!(
        "{:016x}{:016x}",
        fnv64(text.as_bytes()),
        fnv64(salted.as_bytes())
    )
}

/// How a lookup ended.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Lookup {
    /// A sound entry: its content.
    Hit(Vec<u8>),
    /// No entry.
    Miss,
    /// An entry that fails its checks (truncated, corrupt, another
    /// format): to be recomputed and overwritten.
    Corrupt(String),
}

/// A cache directory.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    /// Opens (creates) the cache directory.
    pub fn open(dir: &Path) -> Result<Cache> {
        create_dir(dir)?;
        Ok(Cache {
            dir: dir.to_path_buf(),
        })
    }

    /// The entry file of `key`.
    pub fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.entry"))
    }

    /// The entry of `key`, checked.
    pub fn get(&self, key: &str) -> Lookup {
        let path = self.path(key);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Lookup::Miss,
            Err(e) => return Lookup::Corrupt(format!("{}: {e}", path.display())),
        };
        match parse(&bytes) {
            Ok(content) => Lookup::Hit(content.to_vec()),
            Err(why) => Lookup::Corrupt(format!("{}: {why}", path.display())),
        }
    }

    /// Stores `content` under `key` (atomically).
    pub fn put(&self, key: &str, content: &[u8]) -> Result<()> {
        let path = self.path(key);
        write_atomically(&path, |out| {
            writeln!(out, "{MAGIC}")?;
            writeln!(out, "{} {:016x}", content.len(), fnv64(content))?;
            out.write_all(content)
        })
    }

    /// The content of `key`, computed by `compute` (and stored) unless a
    /// sound entry exists; `on_corrupt` hears about an entry that failed its
    /// checks. Returns the content and whether it came from the cache.
    pub fn get_or_compute(
        &self,
        key: &str,
        compute: impl FnOnce() -> Result<Vec<u8>>,
        on_corrupt: impl FnOnce(&str),
    ) -> Result<(Vec<u8>, bool)> {
        match self.get(key) {
            Lookup::Hit(content) => return Ok((content, true)),
            Lookup::Corrupt(why) => on_corrupt(&why),
            Lookup::Miss => {}
        }
        let content = compute()?;
        self.put(key, &content)?;
        Ok((content, false))
    }
}

/// The content of an entry's bytes, or why they are not a sound entry.
fn parse(bytes: &[u8]) -> std::result::Result<&[u8], String> {
    let mut lines = bytes.splitn(3, |b| *b == b'\n');
    let magic = lines.next().unwrap_or_default();
    if magic != MAGIC.as_bytes() {
        return Err("not a cache entry of this format".into());
    }
    let header = std::str::from_utf8(lines.next().unwrap_or_default())
        .map_err(|_| "unreadable header".to_string())?;
    let content = lines.next().unwrap_or_default();
    let (len, sum) = header
        .split_once(' ')
        .ok_or_else(|| "unreadable header".to_string())?;
    let len: usize = len.parse().map_err(|_| "unreadable length".to_string())?;
    let sum = u64::from_str_radix(sum, 16).map_err(|_| "unreadable checksum".to_string())?;
    if content.len() != len {
        return Err(format!(
            "{} bytes of content, {len} expected (truncated?)",
            content.len()
        ));
    }
    if fnv64(content) != sum {
        return Err("checksum mismatch (corrupt)".into());
    }
    Ok(content)
}

/// Packs named files into one cache content (name, length, bytes each).
pub fn bundle(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    for (name, bytes) in files {
        out.extend_from_slice(format!("{name}\n{}\n", bytes.len()).as_bytes());
        out.extend_from_slice(bytes);
    }
    out
}

/// The files of a [`bundle`]; an error if it does not parse (then the entry
/// is treated as corrupt).
pub fn unbundle(mut bytes: &[u8]) -> Result<Vec<(String, Vec<u8>)>> {
    let bad = || Error::invalid("cache", "an entry's bundle does not parse");
    let mut files = Vec::new();
    while !bytes.is_empty() {
        let line = |b: &[u8]| -> Result<(String, usize)> {
            let end = b.iter().position(|c| *c == b'\n').ok_or_else(bad)?;
            Ok((
                String::from_utf8(b[..end].to_vec()).map_err(|_| bad())?,
                end + 1,
            ))
        };
        let (name, used) = line(bytes)?;
        bytes = &bytes[used..];
        let (len, used) = line(bytes)?;
        bytes = &bytes[used..];
        let len: usize = len.parse().map_err(|_| bad())?;
        if len > bytes.len() {
            return Err(bad());
        }
        files.push((name, bytes[..len].to_vec()));
        bytes = &bytes[len..];
    }
    Ok(files)
}
