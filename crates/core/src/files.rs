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

#[cfg(feature = "parquet")]
/// Writes record batches as a Parquet file (Snappy), streamed: each batch
/// is encoded as it comes and dropped; a row group ends when
/// the batch's flag says so (or at 2²⁰ rows). The one Parquet writer of
/// the crate's tables.
pub(crate) fn write_parquet(
    out: &mut (dyn Write + Send),
    schema: arrow_schema::SchemaRef,
    batches: impl IntoIterator<Item = (arrow_array::RecordBatch, bool)>,
) -> std::io::Result<()> {
    use parquet::arrow::ArrowWriter;
    use parquet::basic::Compression;
    use parquet::file::properties::WriterProperties;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(1 << 20));
    let props = props.build();
    let mut writer =
        ArrowWriter::try_new(out, schema, Some(props)).map_err(std::io::Error::other)?;
    for (batch, row_group_end) in batches {
        writer.write(&batch).map_err(std::io::Error::other)?;
        if row_group_end {
            writer.flush().map_err(std::io::Error::other)?;
        }
    }
    writer.close().map_err(std::io::Error::other)?;
    Ok(())
}
