//! Writing files so that no half-written output remains: every file goes
//! to a temporary file beside its destination and is renamed into place
//! (`docs/architecture.md`). The one home of these helpers: the workspace's
//! tables, the cache, the sweep and the recordings use them.

use std::io::Write;
use std::path::{Path, PathBuf};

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
    {
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut out).map_err(|e| Error::io(path, e))?;
        out.flush().map_err(|e| Error::io(path, e))?;
    }
    make_readable(tmp.path()).map_err(|e| Error::io(path, e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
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
/// Writes row groups of record batches as a Parquet file with `props`
/// (from [`parquet_properties`]), streamed: each row group is encoded as it
/// comes — its columns in parallel — appended to `out`, and dropped. The
/// schema must be flat (one Parquet column per field). The one Parquet
/// writer of the crate's tables.
pub(crate) fn write_parquet(
    out: &mut (dyn Write + Send),
    schema: arrow_schema::SchemaRef,
    props: parquet::file::properties::WriterProperties,
    row_groups: impl IntoIterator<Item = Vec<arrow_array::RecordBatch>>,
) -> std::io::Result<()> {
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_writer::{ArrowColumnChunk, compute_leaves};
    use rayon::prelude::*;
    let other = std::io::Error::other;
    // ArrowWriter puts the Arrow schema in the file's metadata; its parts
    // write the row groups.
    let writer = ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(other)?;
    let (mut file, factory) = writer.into_serialized_writer().map_err(other)?;
    for (k, batches) in row_groups.into_iter().enumerate() {
        let writers = factory.create_column_writers(k).map_err(other)?;
        assert_eq!(writers.len(), schema.fields().len(), "a flat schema");
        let chunks: Vec<ArrowColumnChunk> = writers
            .into_par_iter()
            .enumerate()
            .map(|(c, mut w)| {
                for batch in &batches {
                    for leaf in compute_leaves(&schema.fields()[c], batch.column(c))? {
                        w.write(&leaf)?;
                    }
                }
                w.close()
            })
            .collect::<parquet::errors::Result<_>>()
            .map_err(other)?;
        let mut group = file.next_row_group().map_err(other)?;
        for chunk in chunks {
            chunk.append_to_row_group(&mut group).map_err(other)?;
        }
        group.close().map_err(other)?;
    }
    file.close().map_err(other)?;
    Ok(())
}
