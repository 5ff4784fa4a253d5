//! Writing files so that no half-written output remains: every file goes
//! to a temporary file beside its destination and is renamed into place
//! (`docs/architecture.md`). The one home of these helpers: the workspace's
//! tables, the cache, the sweep and the recordings use them.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::error::{Error, Result};

/// Writes `path` atomically: `write` fills a temporary file beside it, which
/// is then renamed to `path`. On any error the temporary file is removed.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut (dyn Write + Send)) -> std::io::Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".hyrecro-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|e| Error::io(&dir, e))?;
    let _listed = Unfinished::new(tmp.path());
    {
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut out).map_err(|e| Error::io(path, e))?;
        out.flush().map_err(|e| Error::io(path, e))?;
    }
    make_readable(tmp.path()).map_err(|e| Error::io(path, e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// The temporary output files being written now: what
/// [`remove_unfinished`] removes.
static UNFINISHED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn unfinished() -> MutexGuard<'static, Vec<PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A temporary output file being written (beside its destination, before
/// it is renamed into place), listed for [`remove_unfinished`] until this
/// is dropped. [`write_atomically`] lists its own.
#[derive(Debug)]
pub struct Unfinished(PathBuf);

impl Unfinished {
    /// Lists the temporary file at `path`.
    pub fn new(path: &Path) -> Unfinished {
        unfinished().push(path.to_path_buf());
        Unfinished(path.to_path_buf())
    }
}

impl Drop for Unfinished {
    fn drop(&mut self) {
        let mut list = unfinished();
        if let Some(i) = list.iter().position(|p| *p == self.0) {
            list.swap_remove(i);
        }
    }
}

/// Removes every temporary output file still being written, for a process
/// stopped by a signal (the command line's Ctrl-C handler): no output is
/// half-written, and then none of its temporary files stays beside it.
pub fn remove_unfinished() {
    for path in unfinished().drain(..) {
        let _ = std::fs::remove_file(path);
    }
}

/// Gives a finished output file the usual permissions (rw-r--r--): temporary
/// files are created private (rw-------).
pub fn make_readable(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644))?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// Creates the output directory (and parents) or explains why it cannot.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let probe = tempfile::tempfile_in(dir).map_err(|e| Error::io(dir, e))?;
    drop(probe);
    Ok(())
}

/// The Parquet writer's settings of the crate's tables: Snappy
/// compression, the Parquet crate's defaults otherwise (a table sets its
/// columns' encodings on top).
#[cfg(feature = "parquet")]
pub(crate) fn parquet_properties() -> parquet::file::properties::WriterPropertiesBuilder {
    parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
}

#[cfg(feature = "parquet")]
pub(crate) use columns::{ChunkKey, Column, Values, write_parquet};
#[cfg(feature = "parquet")]
pub(crate) use dictionary::{Dictionary, DoubleColumn, Keyed};

#[cfg(feature = "parquet")]
mod dictionary;

/// The Parquet writer of the crate's tables: row groups whose columns are
/// encoded in parallel, from Arrow arrays or straight from plain values,
/// and column chunks that repeat (the same values in several row groups)
/// encoded once.
#[cfg(feature = "parquet")]
mod columns {
    use std::collections::HashMap;
    use std::io::Write;

    use arrow_array::ArrayRef;
    use bytes::Bytes;
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_writer::{ArrowColumnChunk, compute_leaves};
    use parquet::column::writer::{ColumnCloseResult, ColumnWriter, get_column_writer};
    use parquet::errors::{ParquetError, Result as ParquetResult};
    use parquet::file::properties::{WriterProperties, WriterPropertiesPtr};
    use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
    use parquet::schema::types::ColumnDescPtr;
    use rayon::prelude::*;

    /// Names a column chunk that several row groups hold unchanged: equal
    /// keys must mean equal values (the column, and what fixes its values,
    /// e.g. the node range or the constant).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub(crate) struct ChunkKey {
        /// The column's index in the schema.
        pub column: usize,
        /// What else fixes the values: for a coordinate, where the rows
        /// start within its axis' period (or its layer); for a constant
        /// column, the constant's bits.
        pub from: u64,
        /// Number of rows.
        pub rows: usize,
    }

    /// Values of a column in the column's physical type: plain, without
    /// nulls, or as dictionary keys.
    pub(crate) enum Values {
        /// BOOLEAN.
        Bool(Vec<bool>),
        /// INT32 (also `uint32` and `int8` columns, as Parquet stores them).
        Int32(Vec<i32>),
        /// DOUBLE.
        Double(Vec<f64>),
        /// Dictionary keys (nulls allowed where the column is nullable).
        Keyed(super::Keyed),
    }

    /// One column of a row group.
    pub(crate) enum Column {
        /// Arrow arrays (one after the other), encoded by the Arrow writer.
        Arrow(Vec<ArrayRef>),
        /// Plain values written to the column's typed writer; the chunk is
        /// kept under the key, when given, for later row groups.
        Values(Values, Option<ChunkKey>),
        /// The chunk kept under this key by an earlier row group.
        Reuse(ChunkKey),
    }

    /// An encoded column chunk: its bytes (offsets from 0) and what its
    /// writer returned when closed.
    #[derive(Clone)]
    struct Chunk {
        bytes: Bytes,
        close: ColumnCloseResult,
    }

    /// A column of a row group once encoded.
    enum Encoded {
        Arrow(ArrowColumnChunk),
        Plain(Chunk, Option<ChunkKey>),
        Reuse(ChunkKey),
    }

    /// Writes row groups as a Parquet file with `props` (from
    /// [`super::parquet_properties`]), streamed: each row group is encoded
    /// — its columns in parallel, while the iterator builds the next one —
    /// appended to `out`, and dropped (at most two are held at once). The
    /// schema must be flat (one Parquet column per field). The one Parquet
    /// writer of the crate's tables.
    pub fn write_parquet(
        out: &mut (dyn Write + Send),
        schema: arrow_schema::SchemaRef,
        props: WriterProperties,
        row_groups: impl IntoIterator<Item = Vec<Column>, IntoIter: Send>,
    ) -> std::io::Result<()> {
        let other = std::io::Error::other;
        // ArrowWriter puts the Arrow schema in the file's metadata; its parts
        // write the row groups.
        let writer = ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(other)?;
        let (mut file, factory) = writer.into_serialized_writer().map_err(other)?;
        let descriptors: Vec<ColumnDescPtr> = file.schema_descr().columns().to_vec();
        let props = file.properties().clone();
        let mut kept: HashMap<ChunkKey, Chunk> = HashMap::new();
        let mut groups = row_groups.into_iter();
        let mut next = groups.next();
        let mut k = 0;
        while let Some(columns) = next.take() {
            assert_eq!(columns.len(), descriptors.len(), "a flat schema");
            let writers = factory.create_column_writers(k).map_err(other)?;
            k += 1;
            let encode = || {
                writers
                    .into_par_iter()
                    .zip(columns)
                    .enumerate()
                    .map(|(c, (mut w, column))| {
                        Ok(match column {
                            Column::Arrow(arrays) => {
                                for array in &arrays {
                                    for leaf in compute_leaves(&schema.fields()[c], array)? {
                                        w.write(&leaf)?;
                                    }
                                }
                                Encoded::Arrow(w.close()?)
                            }
                            Column::Values(values, key) => {
                                Encoded::Plain(encode(&descriptors[c], &props, &values)?, key)
                            }
                            Column::Reuse(key) => Encoded::Reuse(key),
                        })
                    })
                    .collect::<ParquetResult<Vec<Encoded>>>()
            };
            let (encoded, following) = rayon::join(encode, || groups.next());
            next = following;
            let encoded = encoded.map_err(other)?;
            let mut group = file.next_row_group().map_err(other)?;
            for column in encoded {
                let chunk = match column {
                    Encoded::Arrow(chunk) => {
                        chunk.append_to_row_group(&mut group).map_err(other)?;
                        continue;
                    }
                    Encoded::Plain(chunk, key) => {
                        if let Some(key) = key {
                            kept.insert(key, chunk.clone());
                        }
                        chunk
                    }
                    Encoded::Reuse(key) => kept.get(&key).cloned().ok_or_else(|| {
                        std::io::Error::other(format!("no column chunk kept as {key:?}"))
                    })?,
                };
                group
                    .append_column(&chunk.bytes, chunk.close)
                    .map_err(other)?;
            }
            group.close().map_err(other)?;
        }
        file.close().map_err(other)?;
        Ok(())
    }

    /// Encodes `values` as one column chunk of column `descr`.
    fn encode(
        descr: &ColumnDescPtr,
        props: &WriterPropertiesPtr,
        values: &Values,
    ) -> ParquetResult<Chunk> {
        if let Values::Keyed(keyed) = values {
            let (bytes, close) = super::dictionary::encode_keyed(descr, props, keyed)?;
            return Ok(Chunk { bytes, close });
        }
        let mut sink = TrackedWrite::new(Vec::new());
        let close = {
            let pages = Box::new(SerializedPageWriter::new(&mut sink));
            match (
                get_column_writer(descr.clone(), props.clone(), pages),
                values,
            ) {
                (ColumnWriter::BoolColumnWriter(mut w), Values::Bool(v)) => {
                    w.write_batch(v, None, None)?;
                    w.close()?
                }
                (ColumnWriter::Int32ColumnWriter(mut w), Values::Int32(v)) => {
                    w.write_batch(v, None, None)?;
                    w.close()?
                }
                (ColumnWriter::DoubleColumnWriter(mut w), Values::Double(v)) => {
                    w.write_batch(v, None, None)?;
                    w.close()?
                }
                _ => {
                    return Err(ParquetError::General(format!(
                        "column {}: values of another physical type",
                        descr.name()
                    )));
                }
            }
        };
        Ok(Chunk {
            bytes: Bytes::from(sink.into_inner()?),
            close,
        })
    }
}
