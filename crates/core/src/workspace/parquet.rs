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
use arrow_buffer::BooleanBuffer;
use arrow_schema::{DataType, Field, Schema};

use super::bitset::NodeSet;
use super::result::BranchWorkspace;
use super::table::{COLUMNS, fixed_alpha_b, status};
use crate::files::write_parquet;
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
    let witness = |k: usize| -> ArrayRef {
        Arc::new(Float64Array::from_iter(rows.clone().map(|i| {
            b.witness(i).map(|dv| match k {
                0 => dv.phi1_b.to_degrees(),
                1 => dv.psi_b,
                _ => fixed_alpha_b[grid.layer(i)]
                    .unwrap_or(dv.alpha_b)
                    .to_degrees(),
            })
        })))
    };
    let mut out: Vec<ArrayRef> = Vec::with_capacity(COLUMNS.len());
    for k in 0..3 {
        out.push(Arc::new(UInt32Array::from_iter_values(
            rows.clone().map(|i| grid.coords(i)[k] as u32),
        )));
    }
    for (k, axis) in grid.axes.iter().enumerate() {
        out.push(Arc::new(Float64Array::from_iter_values(
            rows.clone().map(|i| axis.value(grid.coords(i)[k])),
        )));
    }
    out.push(Arc::new(Int8Array::from_value(
        b.branch.sigma1_or_zero(),
        n,
    )));
    out.push(Arc::new(Int8Array::from_value(b.branch.sigma2(), n)));
    out.extend([bools(&b.reachable), bools(&b.boundary), bools(&b.barrier)]);
    out.push(Arc::new(UInt32Array::from_iter(
        rows.clone().map(|i| b.component(i)),
    )));
    out.extend([witness(0), witness(1), witness(2)]);
    out.push(bools(&b.closed_by_structure));
    out.push(Arc::new(UInt32Array::from_iter_values(
        rows.clone().map(|i| grid.layer(i) as u32),
    )));
    let gamma: Vec<f64> = (0..grid.layers).map(|k| ws.slice.gamma_deg(k)).collect();
    out.push(Arc::new(Float64Array::from_iter_values(
        rows.clone().map(|i| gamma[grid.layer(i)]),
    )));
    out.push(Arc::new(status_column(ws, b, rows)));
    out.push(bools(&b.uncertain_barrier));
    out
}

/// The `status` column, its dictionary in the order the values first
/// appear (as a dictionary builder fed row by row makes it).
fn status_column(
    ws: &Workspace,
    b: &BranchWorkspace,
    rows: Range<usize>,
) -> DictionaryArray<Int8Type> {
    let mut values: Vec<&'static str> = Vec::with_capacity(4);
    let keys: Vec<i8> = rows
        .map(|i| {
            let v = status(ws, b, i);
            let k = values.iter().position(|&x| x == v).unwrap_or_else(|| {
                values.push(v);
                values.len() - 1
            });
            k as i8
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
    write_parquet(out, Arc::new(schema()), groups)
}
