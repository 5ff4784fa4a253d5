//! A result cache on disk (`--cache DIR`): entries keyed by a hash of
//! everything that decides a result (robot, scene, method, grid, seed,
//! options, crate version), each with a checksum of its content, so that a
//! corrupt or partial entry is detected and recomputed, never trusted.
//!
//! An entry is the file `DIR/<key>.entry`: the line `hyrecro-cache 1`, the
//! content's length and FNV-1a 64 checksum (hex) on the next line, then the
//! content. Entries are written to a temporary file and renamed, so a
//! crashed writer leaves no entry at all.
//!
//! Keys (`key`) are a digest of the inputs' serde JSON (field names and
//! values, floats written exactly) with the kind of result and the crate's
//! version: stable across runs, machines and builds, unlike `Debug` text.
//! The digest, `digest`, is two FNV-1a 64 hashes (plain and salted, 32
//! hex digits): a guard against mixing results, not a security measure. A
//! cache directory is shared scratch space: its content is only as
//! trustworthy as whoever can write it, but nothing read from it decides
//! where a file is written ([`unbundle`] accepts plain file names only).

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

/// A 128-bit digest of `text` as 32 hex digits: FNV-1a 64 of the text and
/// of the text after a salt (stable across runs and machines).
pub(crate) fn digest(text: &str) -> String {
    let salted = format!("salt\u{1f}{text}");
    format!(
        "{:016x}{:016x}",
        fnv64(text.as_bytes()),
        fnv64(salted.as_bytes())
    )
}

/// The key of a result of kind `kind` (e.g. `"workspace"`) computed from
/// `inputs`: the [`digest`] of the serde JSON of the kind, the crate's
/// version and the inputs. Errors only if the inputs do not serialise
/// (they are plain values).
pub(crate) fn key<T: serde::Serialize + ?Sized>(kind: &str, inputs: &T) -> Result<String> {
    #[derive(serde::Serialize)]
    struct Keyed<'a, T: ?Sized> {
        kind: &'a str,
        version: &'a str,
        inputs: &'a T,
    }
    let text = serde_json::to_string(&Keyed {
        kind,
        version: env!("CARGO_PKG_VERSION"),
        inputs,
    })
    .map_err(|e| Error::invalid("cache", format!("the key's inputs: {e}")))?;
    Ok(digest(&text))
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

    /// The entry file of `key` (a key of [`key`]: hex digits only).
    pub(crate) fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.entry"))
    }

    /// The entry of `key`, checked.
    pub(crate) fn get(&self, key: &str) -> Lookup {
        if !is_file_name(key) {
            return Lookup::Corrupt(format!("`{key}` is not a cache key"));
        }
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
        if !is_file_name(key) {
            return Err(Error::invalid(
                "cache",
                format!("`{key}` is not a cache key"),
            ));
        }
        let path = self.path(key);
        write_atomically(&path, |out| {
            writeln!(out, "{MAGIC}")?;
            writeln!(out, "{} {:016x}", content.len(), fnv64(content))?;
            out.write_all(content)
        })
    }

    /// The result of `key`: decoded by `decode` from a sound entry, else
    /// computed by `compute` (the result and the content to store) and
    /// stored. An entry that fails its checks, or whose content `decode`
    /// refuses, is reported to `on_corrupt`, recomputed and overwritten:
    /// never trusted. Returns the result and whether it came from the cache.
    pub(crate) fn get_or_compute<T>(
        &self,
        key: &str,
        decode: impl FnOnce(&[u8]) -> std::result::Result<T, String>,
        compute: impl FnOnce() -> Result<(T, Vec<u8>)>,
        on_corrupt: impl FnOnce(&str),
    ) -> Result<(T, bool)> {
        match self.get(key) {
            Lookup::Hit(content) => match decode(&content) {
                Ok(value) => return Ok((value, true)),
                Err(why) => on_corrupt(&format!("{}: {why}", self.path(key).display())),
            },
            Lookup::Corrupt(why) => on_corrupt(&why),
            Lookup::Miss => {}
        }
        let (value, content) = compute()?;
        self.put(key, &content)?;
        Ok((value, false))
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

/// Whether `name` is a plain file name: not empty, not `.` or `..`, no
/// path separator (`/`, `\`), no control character (NUL, newline, …), at
/// most 255 bytes. Only such names are joined onto an output directory.
pub fn is_file_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && name.len() <= 255
        && !name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control())
        && Path::new(name).file_name() == Some(std::ffi::OsStr::new(name))
}

/// Packs named files into one cache content (name, length, bytes each).
/// The names must be plain file names ([`is_file_name`]).
pub fn bundle(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    for (name, bytes) in files {
        if !is_file_name(name) {
            return Err(Error::invalid(
                "cache",
                format!("{name:?} is not a plain file name"),
            ));
        }
        out.extend_from_slice(format!("{name}\n{}\n", bytes.len()).as_bytes());
        out.extend_from_slice(bytes);
    }
    Ok(out)
}

/// The files of a [`bundle`], or why the content is not one (then the
/// entry is treated as corrupt): it does not parse, or a name is not a
/// plain file name ([`is_file_name`]) or comes twice.
pub fn unbundle(mut bytes: &[u8]) -> std::result::Result<Vec<(String, Vec<u8>)>, String> {
    let line = |b: &[u8]| -> std::result::Result<(String, usize), String> {
        let end = b
            .iter()
            .position(|c| *c == b'\n')
            .ok_or("a bundle's line has no end")?;
        let text = std::str::from_utf8(&b[..end]).map_err(|_| "a bundle's line is not UTF-8")?;
        Ok((text.to_string(), end + 1))
    };
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    while !bytes.is_empty() {
        let (name, used) = line(bytes)?;
        bytes = &bytes[used..];
        if !is_file_name(&name) {
            return Err(format!("the bundle names {name:?}, not a plain file name"));
        }
        if files.iter().any(|(n, _)| *n == name) {
            return Err(format!("the bundle names {name:?} twice"));
        }
        let (len, used) = line(bytes)?;
        bytes = &bytes[used..];
        let len: usize = len
            .parse()
            .map_err(|_| format!("{name:?}: unreadable length"))?;
        if len > bytes.len() {
            return Err(format!(
                "{name:?}: {len} bytes announced, {} left",
                bytes.len()
            ));
        }
        files.push((name, bytes[..len].to_vec()));
        bytes = &bytes[len..];
    }
    Ok(files)
}
