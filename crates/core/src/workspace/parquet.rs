//! `nodes.parquet`: the node table of `workspace::table` as Arrow record
//! batches, one per branch, written as Parquet (feature `parquet`).

use std::collections::HashSet;
use std::io::Write;
use std::ops::Range;
use std::sync::Arc;

use arrow_array::RecordBatch;
use arrow_schema::{DataType, Field, Schema};
use parquet::basic::Encoding;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;

use super::grid::Grid;
use super::result::BranchWorkspace;
use super::table::COLUMNS;
use crate::files::{
    ChunkKey, Column, Dictionary, Keyed, Values, parquet_properties, write_parquet,
};
use crate::robot::Robot;
use crate::workspace::Workspace;
use columns::{Coordinates, branch_columns, component_column, status_keys, witness_keys};

mod columns;

/// The Arrow schema of the table (types as in the module's table).
pub fn schema() -> Schema {
    use DataType::*;
    let dictionary = Dictionary(Box::new(Int8), Box::new(Utf8));
    let types = [
        (UInt32, false),
        (UInt32, false),
        (UInt32, false),
        (Float64, false),
        (Float64, false),
        (Float64, false),
        (Int8, false),
        (Int8, false),
        (Boolean, false),
        (Boolean, false),
        (Boolean, false),
        (UInt32, true),
        (Float64, true),
        (Float64, true),
        (Float64, true),
        (Boolean, false),
        (UInt32, false),
        (Float64, false),
        (dictionary, false),
        (Boolean, false),
        (Float64, true),
        (Boolean, false),
    ];
    Schema::new(
        COLUMNS
            .iter()
            .zip(types)
            .map(|(name, (t, nullable))| Field::new(*name, t, nullable))
            .collect::<Vec<_>>(),
    )
}

/// Rows per record batch that [`record_batch_of`]'s callers ask for at a
/// time (about 16 MB of columns; the Python module's batches).
pub const BATCH_ROWS: usize = 1 << 18;

/// Most rows in a row group of nodes.parquet: what the writer holds of the
/// table at once ([`group_rows`] takes whole planes up to it).
pub const GROUP_ROWS: usize = 1 << 20;

/// `range` cut into consecutive pieces of at most `len` (≥ 1) indices.
pub fn pieces(range: Range<usize>, len: usize) -> Vec<Range<usize>> {
    let len = len.max(1);
    range
        .clone()
        .step_by(len)
        .map(|start| start..(start + len).min(range.end))
        .collect()
}

/// The rows `rows` (node indices) of branch `b` (index in
/// [`Workspace::branches`]) as one record batch.
pub fn record_batch_of(ws: &Workspace, robot: &Robot, b: usize, rows: Range<usize>) -> RecordBatch {
    batch(&Arc::new(schema()), ws, robot, &ws.branches[b], rows)
}

fn batch(
    schema: &Arc<Schema>,
    ws: &Workspace,
    robot: &Robot,
    b: &BranchWorkspace,
    rows: Range<usize>,
) -> RecordBatch {
    RecordBatch::try_new(schema.clone(), branch_columns(ws, robot, b, rows))
        .expect("columns built for the schema")
}

/// Writes `nodes.parquet` (Snappy-compressed), streamed: row groups of
/// [`group_rows`] rows (none across two branches), each built column by
/// column while the one before is encoded, its columns in parallel.
pub fn write_nodes_parquet(
    out: &mut (dyn Write + Send),
    ws: &Workspace,
    robot: &Robot,
) -> std::io::Result<()> {
    write_nodes_parquet_in_groups(out, ws, robot, group_rows(&ws.slice.grid))
}

/// Rows per row group of the node table of `grid`: as many whole planes
/// (the nodes of one p_z and layer) as [`GROUP_ROWS`] holds, or
/// [`GROUP_ROWS`] when a plane is larger. Groups of whole planes repeat
/// the same p_x and p_y columns, which are then encoded once.
pub fn group_rows(grid: &Grid) -> usize {
    let [nx, ny, _] = grid.dims();
    let plane = nx * ny;
    match GROUP_ROWS / plane.max(1) {
        0 => GROUP_ROWS,
        planes => planes * plane,
    }
}

/// [`write_nodes_parquet`] in row groups of at most `group_rows` (≥ 1)
/// rows: what a reader holds or skips at once. Only the writer's memory
/// and the file's layout change, not its rows.
pub fn write_nodes_parquet_in_groups(
    out: &mut (dyn Write + Send),
    ws: &Workspace,
    robot: &Robot,
    group_rows: usize,
) -> std::io::Result<()> {
    let n = ws.slice.grid.len();
    let group_rows = group_rows.max(1);
    let mut encoded = HashSet::new();
    let groups = (0..ws.branches.len())
        .flat_map(|b| pieces(0..n, group_rows).into_iter().map(move |g| (b, g)))
        .map(|(b, rows)| row_group(ws, robot, b, rows, &mut encoded));
    write_parquet(out, Arc::new(schema()), properties(), groups)
}

/// The index of column `name` in [`COLUMNS`].
fn column(name: &str) -> usize {
    COLUMNS
        .iter()
        .position(|c| *c == name)
        .expect("a column of the table")
}

/// The node index columns and the coordinate columns computed from them,
/// in the order of [`coordinates`].
const INDICES: [&str; 4] = ["ix", "iy", "iz", "iw"];
const POSITIONS: [&str; 4] = ["px", "py", "pz", "gamma_deg"];

/// What the values of coordinate `k` (0–2: x, y, z; 3: the layer) over
/// the nodes `rows` depend on, as a [`ChunkKey::from`]: where the rows
/// start within the period of the axis (x: a row of n_x nodes, y: a plane,
/// z: a layer), or for the layer the layer itself when the rows lie in one
/// (then the column is constant), else where they start.
fn coordinate_origin(grid: &Grid, k: usize, rows: &Range<usize>) -> u64 {
    let [nx, ny, nz] = grid.dims();
    let period = [nx, nx * ny, nx * ny * nz];
    if k < 3 {
        return (rows.start % period[k]) as u64;
    }
    let (first, last) = (grid.layer(rows.start), grid.layer(rows.end - 1));
    if first == last {
        first as u64
    } else {
        (grid.layers + rows.start) as u64
    }
}

/// The row group of branch `b` (index in [`Workspace::branches`]) over
/// nodes `rows`, in [`COLUMNS`] order. A chunk whose values an earlier row
/// group already had (its [`ChunkKey`] in `encoded`) is not encoded again:
/// the node indices and coordinates repeat across branches and planes
/// ([`coordinate_origin`]), σ1 and σ2 across a branch's row groups.
fn row_group(
    ws: &Workspace,
    robot: &Robot,
    b: usize,
    rows: Range<usize>,
    encoded: &mut HashSet<ChunkKey>,
) -> Vec<Column> {
    let grid = &ws.slice.grid;
    let branch = &ws.branches[b];
    let n = rows.len();
    let key = |name: &str, from: u64| ChunkKey {
        column: column(name),
        from,
        rows: n,
    };
    // Per coordinate, the index's and the position's keys.
    let keys: Vec<(ChunkKey, ChunkKey)> = (0..4)
        .map(|k| {
            let from = coordinate_origin(grid, k, &rows);
            (key(INDICES[k], from), key(POSITIONS[k], from))
        })
        .collect();
    let new: [bool; 4] = std::array::from_fn(|k| !encoded.contains(&keys[k].0));
    let ((coordinates, flags), (witnesses, (component, status))) =
        parts(ws, robot, branch, rows.clone(), new);
    let mut columns: Vec<Option<Column>> = (0..COLUMNS.len()).map(|_| None).collect();
    let mut put = |column: usize, c: Column| columns[column] = Some(c);
    for (key, chunk) in coordinate_chunks(&keys, coordinates, encoded) {
        put(key.column, chunk);
    }
    for (name, sigma) in [
        ("sigma1", branch.branch.sigma1_or_zero()),
        ("sigma2", branch.branch.sigma2()),
    ] {
        let key = key(name, sigma as i64 as u64);
        let chunk = match encoded.insert(key) {
            true => Column::Values(Values::Int32(vec![i32::from(sigma); n]), Some(key)),
            false => Column::Reuse(key),
        };
        put(key.column, chunk);
    }
    for (name, bits) in FLAGS.into_iter().zip(flags) {
        put(column(name), Column::Values(Values::Bool(bits), None));
    }
    for (name, keyed) in ["phi1_b", "psi_b", "alpha_b"].into_iter().zip(witnesses) {
        put(column(name), Column::Values(Values::Keyed(keyed), None));
    }
    put(column("component"), Column::Arrow(vec![component]));
    put(
        column("load_factor"),
        Column::Arrow(vec![columns::load_factor_column(branch, rows.clone())]),
    );
    let (values, keys) = status;
    let status = Keyed {
        values: Dictionary::Text(values),
        keys,
    };
    put(
        column("status"),
        Column::Values(Values::Keyed(status), None),
    );
    columns
        .into_iter()
        .map(|c| c.expect("every column built"))
        .collect()
}

/// [`parts`]: ((coordinates, flags), (witnesses, (component, status))).
type RowGroupParts = (
    (Option<Coordinates>, [Vec<bool>; 6]),
    (
        [Keyed; 3],
        (arrow_array::ArrayRef, (Vec<&'static str>, Vec<u32>)),
    ),
);

/// The row group's parts, computed in parallel: the coordinates not
/// encoded yet (`new`), the flags, the witnesses, the component and the
/// status.
fn parts(
    ws: &Workspace,
    robot: &Robot,
    branch: &BranchWorkspace,
    rows: Range<usize>,
    new: [bool; 4],
) -> RowGroupParts {
    rayon::join(
        || {
            rayon::join(
                || {
                    new.contains(&true)
                        .then(|| columns::coordinates(ws, rows.clone(), new))
                },
                || branch_flags(branch, rows.clone()),
            )
        },
        || {
            rayon::join(
                || witness_keys(ws, robot, branch, rows.clone()),
                || {
                    rayon::join(
                        || component_column(branch, rows.clone()),
                        || status_keys(ws, branch, rows.clone()),
                    )
                },
            )
        },
    )
}

/// The index and position chunks of the four coordinates under their
/// `keys` (from [`coordinate_origin`]): those not `encoded` yet from
/// `values` ([`coordinates`] of the rows: those of the new ones), the
/// others reused.
fn coordinate_chunks(
    keys: &[(ChunkKey, ChunkKey)],
    values: Option<Coordinates>,
    encoded: &mut HashSet<ChunkKey>,
) -> Vec<(ChunkKey, Column)> {
    let (index, value) = match values {
        Some((index, value)) => (index.map(Some), value.map(Some)),
        None => ([const { None }; 4], [const { None }; 4]),
    };
    let mut out = Vec::with_capacity(2 * keys.len());
    for ((&(index_key, value_key), index), value) in keys.iter().zip(index).zip(value) {
        match (index, value) {
            (Some(index), Some(value)) if !encoded.contains(&index_key) => {
                let index = index.into_iter().map(|x| x as i32).collect();
                out.push((
                    index_key,
                    Column::Values(Values::Int32(index), Some(index_key)),
                ));
                out.push((
                    value_key,
                    Column::Values(Values::Double(value), Some(value_key)),
                ));
                encoded.extend([index_key, value_key]);
            }
            _ => {
                out.push((index_key, Column::Reuse(index_key)));
                out.push((value_key, Column::Reuse(value_key)));
            }
        }
    }
    out
}

/// The boolean columns of a branch, in the order of [`branch_flags`].
const FLAGS: [&str; 6] = [
    "reachable",
    "boundary",
    "barrier",
    "closed_by_structure",
    "uncertain_barrier",
    "closed_by_gravity",
];

/// The [`FLAGS`] of `rows`.
fn branch_flags(b: &BranchWorkspace, rows: Range<usize>) -> [Vec<bool>; 6] {
    [
        &b.reachable,
        &b.boundary,
        &b.barrier,
        &b.closed_by_structure,
        &b.uncertain_barrier,
        &b.closed_by_gravity,
    ]
    .map(|set| rows.clone().map(|i| set.contains(i)).collect())
}

/// The integer columns that are runs or steps of one value (node indices,
/// the layer, the branch's signs, component labels): delta-encoded, which
/// is as small as their dictionaries and needs no hashing of every value.
const DELTA_COLUMNS: [&str; 7] = ["ix", "iy", "iz", "iw", "component", "sigma1", "sigma2"];

/// The node table's writer settings. Besides [`DELTA_COLUMNS`]: pages are
/// cut by size only (1 MiB, not every 20 000 rows) and values are handed
/// to the encoders 8192 at a time, and min/max statistics are kept per
/// column chunk (a row group), not per page. Together they take about a
/// third off the writer's CPU time at 200³ and a quarter off the file
/// (`docs/benchmarks.md`).
fn properties() -> WriterProperties {
    let mut builder = parquet_properties()
        .set_data_page_row_count_limit(usize::MAX)
        .set_write_batch_size(8192)
        .set_statistics_enabled(EnabledStatistics::Chunk);
    for name in DELTA_COLUMNS {
        let column = ColumnPath::from(name);
        builder = builder
            .set_column_dictionary_enabled(column.clone(), false)
            .set_column_encoding(column, Encoding::DELTA_BINARY_PACKED);
    }
    builder.build()
}
