//! Errors of the library: every variant names what was wrong and why, and
//! keeps its cause ([`std::error::Error::source`]) instead of repeating it.

use std::path::PathBuf;

/// Everything that can go wrong when reading inputs, computing or writing
/// outputs.
///
/// Messages name the offending field (TOML key, JSON field or option) and
/// the reason, so that a user can fix the input without reading code. An
/// underlying error (operating system, TOML parser) is the
/// [`source`](std::error::Error::source), not part of the message: print
/// the chain (as the `hyrecro` binary does) to see both.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A field of a robot or scene description (or an option) has an
    /// invalid value.
    #[error("invalid `{key}`: {reason}")]
    Invalid {
        /// Where the value is: the file's key, e.g. `geometry.b` or
        /// `beam[3].size`, or the option, e.g. `--sigma1`.
        key: Key,
        /// Why the value is rejected.
        reason: String,
    },
    /// A TOML document could not be parsed (syntax, unknown or missing key,
    /// wrong type); the parser's message names the key and line.
    #[error("{origin}")]
    Toml {
        /// File the document came from (or `<embedded …>`).
        origin: String,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// A file or directory could not be read or written.
    #[error("{}", path.display())]
    Io {
        /// File or directory involved.
        path: PathBuf,
        /// Underlying operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A computation would need more memory than allowed: refused before
    /// any work starts.
    #[error(
        "the grid of {nodes} nodes × {branches} branches needs about {} MiB, more than the limit of {} MiB",
        needed >> 20,
        limit >> 20
    )]
    Memory {
        /// Nodes of the grid.
        nodes: usize,
        /// IK branches computed.
        branches: usize,
        /// Estimated peak memory (bytes).
        needed: u64,
        /// The limit (bytes), [`crate::workspace::Options::max_memory`].
        limit: u64,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub(crate) fn invalid(key: impl Into<Key>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Where an invalid value is: a key of an input file (or a field of an
/// options struct), segment by segment, or a command-line option.
///
/// Its text is the key as the user wrote it: `geometry.b`,
/// `beam[3].size`, `climb.goals[1].face`, `--spacing`. Built from that
/// text ([`Key::from`]), which it gives back unchanged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Key {
    /// A key of a file or a field of an options struct, outermost first.
    Path(Vec<Segment>),
    /// A command-line option as typed, with its dashes (`--spacing`).
    Flag(String),
}

/// One step of a [`Key::Path`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A table key or field name (`geometry`, `b`, a beam's name).
    Name(String),
    /// An index into an array of tables (`beam[3]`: 3, from 0).
    Index(usize),
}

impl Key {
    /// The option `--name` (dashes included in `name` or not).
    pub fn flag(name: &str) -> Key {
        Key::Flag(format!("--{}", name.trim_start_matches('-')))
    }

    /// The field name when the key is a single name (`seed_spacing`,
    /// `vary`), as options structs name their fields.
    pub fn as_name(&self) -> Option<&str> {
        match self {
            Key::Path(s) => match s.as_slice() {
                [Segment::Name(n)] => Some(n),
                _ => None,
            },
            Key::Flag(_) => None,
        }
    }
}

impl From<&str> for Key {
    /// Reads a key's text: `--x` is a flag; otherwise names split at `.`,
    /// each followed by any `[k]` indices. Text that is not of that shape
    /// stays one name, so the text always comes back unchanged.
    fn from(text: &str) -> Key {
        if text.starts_with("--") {
            return Key::Flag(text.to_string());
        }
        let mut segments = Vec::new();
        for piece in text.split('.') {
            let (name, indices) = split_indices(piece);
            segments.push(Segment::Name(name.to_string()));
            segments.extend(indices.into_iter().map(Segment::Index));
        }
        Key::Path(segments)
    }
}

/// `name[1][2]` as (`name`, [1, 2]); a piece whose brackets are not plain
/// indices is all name.
fn split_indices(piece: &str) -> (&str, Vec<usize>) {
    let mut rest = piece;
    let mut indices = Vec::new();
    while let Some(inner) = rest.strip_suffix(']') {
        let Some(open) = inner.rfind('[') else { break };
        let digits = &inner[open + 1..];
        let Ok(k) = digits.parse::<usize>() else {
            break;
        };
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            break;
        }
        indices.push(k);
        rest = &inner[..open];
    }
    indices.reverse();
    (rest, indices)
}

impl From<String> for Key {
    fn from(text: String) -> Key {
        Key::from(text.as_str())
    }
}

impl From<&String> for Key {
    fn from(text: &String) -> Key {
        Key::from(text.as_str())
    }
}

impl std::fmt::Display for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Key::Flag(flag) => f.write_str(flag),
            Key::Path(segments) => {
                for (k, s) in segments.iter().enumerate() {
                    match s {
                        Segment::Name(n) if k == 0 => f.write_str(n)?,
                        Segment::Name(n) => write!(f, ".{n}")?,
                        Segment::Index(i) => write!(f, "[{i}]")?,
                    }
                }
                Ok(())
            }
        }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::{Key, Segment};

    #[test]
    fn a_key_reads_its_text_and_gives_it_back() {
        assert_eq!(
            Key::from("beam[3].size"),
            Key::Path(vec![
                Segment::Name("beam".into()),
                Segment::Index(3),
                Segment::Name("size".into()),
            ])
        );
        assert_eq!(Key::from("--spacing"), Key::Flag("--spacing".into()));
        assert_eq!(
            Key::flag("seed-spacing"),
            Key::Flag("--seed-spacing".into())
        );
        assert_eq!(Key::from("vary").as_name(), Some("vary"));
        assert_eq!(Key::from("climb.goal").as_name(), None);
        for text in [
            "geometry.b",
            "beam[3].size",
            "climb.goals[1][2].face",
            "a[x]",
            "a[]",
            "[3]",
            "a..b",
            "",
            "member[top chord 6/web].at",
            "`--example`/`--scene`",
            "n[+1]",
            "--x.y",
        ] {
            assert_eq!(Key::from(text).to_string(), text, "{text}");
        }
        // A deliberate break: a name with an index is not the plain name.
        assert_ne!(Key::from("beam[3]"), Key::from("beam"));
    }
}
