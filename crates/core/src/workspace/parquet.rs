//! `nodes.parquet`: the node table of `workspace::table` as Arrow record
//! batches, one per branch, written as Parquet (feature `parquet`).

use std::io::Write;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int8Builder, StringDictionaryBuilder, UInt32Builder,
};
use arrow_array::types::Int8Type;
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};

use super::table::{COLUMNS, NodeRow, for_each_row};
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

/// Column builders of one record batch.
struct Builders {
    index: [UInt32Builder; 3],
    position: [Float64Builder; 3],
    sigma: [Int8Builder; 2],
    classes: [BooleanBuilder; 3],
    component: UInt32Builder,
    witness: [Float64Builder; 3],
    closed: BooleanBuilder,
    iw: UInt32Builder,
    gamma: Float64Builder,
    status: StringDictionaryBuilder<Int8Type>,
    uncertain: BooleanBuilder,
}

impl Builders {
    fn new(rows: usize) -> Self {
        let f = || Float64Builder::with_capacity(rows);
        let u = || UInt32Builder::with_capacity(rows);
        let b = || BooleanBuilder::with_capacity(rows);
        Builders {
            index: [u(), u(), u()],
            position: [f(), f(), f()],
            sigma: [
                Int8Builder::with_capacity(rows),
                Int8Builder::with_capacity(rows),
            ],
            classes: [b(), b(), b()],
            component: u(),
            witness: [f(), f(), f()],
            closed: b(),
            iw: u(),
            gamma: f(),
            status: StringDictionaryBuilder::new(),
            uncertain: b(),
        }
    }

    fn push(&mut self, r: &NodeRow) {
        for k in 0..3 {
            self.index[k].append_value(r.index[k] as u32);
            self.position[k].append_value(r.position[k]);
            self.classes[k].append_value(r.classes[k]);
            self.witness[k].append_option(r.witness.map(|w| w[k]));
        }
        for k in 0..2 {
            self.sigma[k].append_value(r.sigma[k]);
        }
        self.component.append_option(r.component);
        self.closed.append_value(r.closed_by_structure);
        self.iw.append_value(r.iw as u32);
        self.gamma.append_value(r.gamma_deg);
        self.status.append_value(r.status);
        self.uncertain.append_value(r.uncertain_barrier);
    }

    fn finish(mut self) -> Vec<ArrayRef> {
        let mut out: Vec<ArrayRef> = Vec::with_capacity(COLUMNS.len());
        for b in &mut self.index {
            out.push(Arc::new(b.finish()));
        }
        for b in &mut self.position {
            out.push(Arc::new(b.finish()));
        }
        for b in &mut self.sigma {
            out.push(Arc::new(b.finish()));
        }
        for b in &mut self.classes {
            out.push(Arc::new(b.finish()));
        }
        out.push(Arc::new(self.component.finish()));
        for b in &mut self.witness {
            out.push(Arc::new(b.finish()));
        }
        out.push(Arc::new(self.closed.finish()));
        out.push(Arc::new(self.iw.finish()));
        out.push(Arc::new(self.gamma.finish()));
        out.push(Arc::new(self.status.finish()));
        out.push(Arc::new(self.uncertain.finish()));
        out
    }
}

/// The table as Arrow record batches, one per branch.
pub fn record_batches(ws: &Workspace, robot: &Robot) -> Vec<RecordBatch> {
    let schema = Arc::new(schema());
    let rows = ws.slice.grid.len();
    let mut batches = Vec::with_capacity(ws.branches.len());
    let mut builders = Builders::new(rows);
    let mut in_batch = 0;
    for_each_row::<std::convert::Infallible>(ws, robot, |r| {
        builders.push(r);
        in_batch += 1;
        if in_batch == rows {
            let full = std::mem::replace(&mut builders, Builders::new(rows));
            batches.push(
                RecordBatch::try_new(schema.clone(), full.finish())
                    .expect("columns built for the schema"),
            );
            in_batch = 0;
        }
        Ok(())
    })
    .unwrap_or_else(|never| match never {});
    batches
}

/// Writes `nodes.parquet` (Snappy-compressed, one row group per branch).
pub fn write_nodes_parquet(
    out: &mut dyn Write,
    ws: &Workspace,
    robot: &Robot,
) -> std::io::Result<()> {
    write_parquet(out, Arc::new(schema()), record_batches(ws, robot))
}
