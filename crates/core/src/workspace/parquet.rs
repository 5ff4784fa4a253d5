//! `nodes.parquet`: the node table of `workspace::table` as Arrow record
//! batches, one per branch, written as Parquet (feature `parquet`).

use std::io::Write;
use std::ops::Range;
use std::sync::Arc;

use arrow_array::types::Int8Type;
use arrow_array::{
    ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int8Array, RecordBatch, StringArray,
    UInt32Array,
};
use arrow_buffer::{BooleanBuffer, BooleanBufferBuilder, NullBuffer};
use arrow_schema::{DataType, Field, Schema};

use super::bitset::NodeSet;
use super::result::BranchWorkspace;
use super::table::{COLUMNS, STATUSES, fixed_alpha_b, status_index};
use parquet::basic::Encoding;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;

use crate::files::{parquet_properties, write_parquet};
use crate::robot::Robot;
use crate::workspace::Workspace;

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
    ];
    Schema::new(
        COLUMNS
            .iter()
            .zip(types)
            .map(|(name, (t, nullable))| Field::new(*name, t, nullable))
            .collect::<Vec<_>>(),
    )
}

/// The columns of one branch's rows, built column by column (the values
/// of [`for_each_row`], which the CSV writes row by row).
fn branch_columns(
    ws: &Workspace,
    robot: &Robot,
    b: &BranchWorkspace,
    rows: Range<usize>,
) -> Vec<ArrayRef> {
    let grid = &ws.slice.grid;
    let n = rows.len();
    let at = rows.start;
    let bools = |set: &NodeSet| -> ArrayRef {
        Arc::new(BooleanArray::from(BooleanBuffer::collect_bool(n, |i| {
            set.contains(at + i)
        })))
    };
    let fixed_alpha_b = fixed_alpha_b(ws, robot, b);
    let layer_len = grid.layer_len();
    let mut witness: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut valid = BooleanBufferBuilder::new(n);
    for i in rows.clone() {
        let dv = b.witness(i);
        valid.append(dv.is_some());
        let [phi1_b, psi_b, alpha_b] = match dv {
            Some(dv) => [
                dv.phi1_b.to_degrees(),
                dv.psi_b,
                fixed_alpha_b[i / layer_len]
                    .unwrap_or(dv.alpha_b)
                    .to_degrees(),
            ],
            None => [0.0; 3],
        };
        witness[0].push(phi1_b);
        witness[1].push(psi_b);
        witness[2].push(alpha_b);
    }
    let valid = NullBuffer::new(valid.finish());
    let [phi1_b, psi_b, alpha_b] =
        witness.map(|v| Arc::new(Float64Array::new(v.into(), Some(valid.clone()))) as ArrayRef);
    let [ix, iy, iz, px, py, pz, iw, gamma] = coordinate_columns(ws, rows.clone());
    let mut out: Vec<ArrayRef> = vec![ix, iy, iz, px, py, pz];
    out.push(Arc::new(Int8Array::from_value(
        b.branch.sigma1_or_zero(),
        n,
    )));
    out.push(Arc::new(Int8Array::from_value(b.branch.sigma2(), n)));
    out.extend([bools(&b.reachable), bools(&b.boundary), bools(&b.barrier)]);
    out.push(Arc::new(UInt32Array::from_iter(
        rows.clone().map(|i| b.component(i)),
    )));
    out.extend([phi1_b, psi_b, alpha_b]);
    out.push(bools(&b.closed_by_structure));
    out.extend([iw, gamma]);
    out.push(Arc::new(status_column(ws, b, rows)));
    out.push(bools(&b.uncertain_barrier));
    out
}

/// The columns of the node indices and coordinates of `rows`, in one pass
/// (no division per value): ix, iy, iz, px, py, pz, iw, gamma_deg.
fn coordinate_columns(ws: &Workspace, rows: Range<usize>) -> [ArrayRef; 8] {
    let grid = &ws.slice.grid;
    let n = rows.len();
    let values: Vec<Vec<f64>> = grid
        .axes
        .iter()
        .map(|a| (0..a.n).map(|k| a.value(k)).collect())
        .collect();
    let gamma: Vec<f64> = (0..grid.layers).map(|k| ws.slice.gamma_deg(k)).collect();
    let mut index: [Vec<u32>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut value: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let dims = grid.dims();
    let mut c = grid.coords(rows.start);
    let mut layer = grid.layer(rows.start);
    for _ in rows {
        for k in 0..3 {
            index[k].push(c[k] as u32);
            value[k].push(values[k][c[k]]);
        }
        index[3].push(layer as u32);
        value[3].push(gamma[layer]);
        // The next node: x fastest, then y, z and the layer.
        let mut k = 0;
        while k < 3 {
            c[k] += 1;
            if c[k] < dims[k] {
                break;
            }
            c[k] = 0;
            k += 1;
        }
        if k == 3 {
            layer += 1;
        }
    }
    let [ix, iy, iz, iw] = index.map(|v| Arc::new(UInt32Array::from(v)) as ArrayRef);
    let [px, py, pz, gamma] = value.map(|v| Arc::new(Float64Array::from(v)) as ArrayRef);
    [ix, iy, iz, px, py, pz, iw, gamma]
}

/// The `status` column, its dictionary in the order the values first
/// appear (as a dictionary builder fed row by row makes it).
fn status_column(
    ws: &Workspace,
    b: &BranchWorkspace,
    rows: Range<usize>,
) -> DictionaryArray<Int8Type> {
    let mut values: Vec<&'static str> = Vec::with_capacity(STATUSES.len());
    let mut key_of = [-1i8; STATUSES.len()];
    let keys: Vec<i8> = rows
        .map(|i| {
            let s = status_index(ws, b, i);
            if key_of[s] < 0 {
                key_of[s] = values.len() as i8;
                values.push(STATUSES[s]);
            }
            key_of[s]
        })
        .collect();
    DictionaryArray::new(Int8Array::from(keys), Arc::new(StringArray::from(values)))
}

/// Rows per record batch of [`record_batch_chunks`] (about 16 MB of
/// columns).
pub const BATCH_ROWS: usize = 1 << 18;

/// Rows per row group of nodes.parquet: what the writer holds of the table
/// at once (four batches).
pub const GROUP_ROWS: usize = 1 << 20;

/// The table as Arrow record batches, one per branch.
pub fn record_batches(ws: &Workspace, robot: &Robot) -> Vec<RecordBatch> {
    let schema = Arc::new(schema());
    let n = ws.slice.grid.len();
    ws.branches
        .iter()
        .map(|b| batch(&schema, ws, robot, b, 0..n))
        .collect()
}

/// The table as row groups of at most `group` rows, each record batches
/// of at most `rows` rows (built in parallel), made as they are asked for:
/// branches in order, nodes in grid order, no group across two branches.
pub fn record_batch_chunks<'a>(
    ws: &'a Workspace,
    robot: &'a Robot,
    rows: usize,
    group: usize,
) -> impl Iterator<Item = Vec<RecordBatch>> + 'a {
    use rayon::prelude::*;
    let schema = Arc::new(schema());
    let n = ws.slice.grid.len();
    ws.branches.iter().flat_map(move |b| {
        let schema = schema.clone();
        pieces(0..n, group).into_iter().map(move |g| {
            pieces(g, rows)
                .into_par_iter()
                .map(|r| batch(&schema, ws, robot, b, r))
                .collect()
        })
    })
}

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
/// [`GROUP_ROWS`] rows (none across two branches), each built in batches
/// of [`BATCH_ROWS`] and its columns encoded in parallel.
pub fn write_nodes_parquet(
    out: &mut (dyn Write + Send),
    ws: &Workspace,
    robot: &Robot,
) -> std::io::Result<()> {
    let groups = record_batch_chunks(ws, robot, BATCH_ROWS, GROUP_ROWS);
    write_parquet(out, Arc::new(schema()), properties(), groups)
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
