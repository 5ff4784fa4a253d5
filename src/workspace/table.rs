//! The node table: one row per (node, branch), branches in order, nodes in
//! grid order, written as `nodes.parquet` (the default) or `nodes.csv`
//! (`--csv`) with the same columns (`docs/tables.md`).
//!
//! | column | Parquet type | meaning |
//! |---|---|---|
//! | `ix`, `iy`, `iz` | uint32 | grid indices |
//! | `px`, `py`, `pz` | float64 | foot B's position in {A} (cm) |
//! | `sigma1`, `sigma2` | int8 | the branch (σ1 = 0 in case 2) |
//! | `reachable`, `boundary`, `barrier` | bool | the node's classes on the branch |
//! | `component` | uint32, null if unreachable | component label, 1 = largest |
//! | `phi1_b`, `psi_b`, `alpha_b` | float64, null if unreachable | the witness (deg, cm, deg) |
//! | `closed_by_structure` | bool | reachable by the robot alone, closed by the beams |
//! | `iw`, `gamma_deg` | uint32, float64 | layer of a stack and its angle γ (deg) |
//! | `status` | utf8 | `reachable`, `unreachable` / `undecided` (certified), `not_found` (other methods) |
//! | `uncertain_barrier` | bool | a barrier node next to an undecided one (certified) |
//!
//! In the CSV, booleans are 0/1 and nulls empty fields.

use std::io::Write;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int8Builder, StringDictionaryBuilder, UInt32Builder,
};
use arrow_array::types::Int8Type;
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use crate::kinematics::InverseKinematics;
use crate::robot::Robot;
use crate::workspace::{BranchWorkspace, Method, Workspace};

/// The columns, in order (the CSV header).
pub const COLUMNS: [&str; 20] = [
    "ix",
    "iy",
    "iz",
    "px",
    "py",
    "pz",
    "sigma1",
    "sigma2",
    "reachable",
    "boundary",
    "barrier",
    "component",
    "phi1_b",
    "psi_b",
    "alpha_b",
    "closed_by_structure",
    "iw",
    "gamma_deg",
    "status",
    "uncertain_barrier",
];

/// One row of the node table: a (node, branch).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeRow {
    /// Grid indices.
    pub index: [usize; 3],
    /// Foot B's position in {A} (cm).
    pub position: [f64; 3],
    /// σ1 (0 in case 2) and σ2.
    pub sigma: [i8; 2],
    /// Reachable, boundary, barrier on this branch.
    pub classes: [bool; 3],
    /// Component label (reachable nodes only).
    pub component: Option<u32>,
    /// The witness φ1B (deg), ψB (cm), αB (deg) (reachable nodes only).
    pub witness: Option<[f64; 3]>,
    /// Reachable by the robot alone, closed by the structure.
    pub closed_by_structure: bool,
    /// Layer of a stack (0 for a slice).
    pub iw: usize,
    /// The layer's angle γ (deg).
    pub gamma_deg: f64,
    /// `reachable`, `unreachable`, `undecided` or `not_found`.
    pub status: &'static str,
    /// A barrier node next to an undecided one.
    pub uncertain_barrier: bool,
}

/// The `status` column: `reachable` (a witness), and for the unreachable
/// nodes `unreachable` (proved, certified method), `undecided` (certified
/// method, no proof within the limits) or `not_found` (the other methods:
/// no posture found, nothing proved).
pub fn status(ws: &Workspace, b: &BranchWorkspace, i: usize) -> &'static str {
    if b.reachable.contains(i) {
        "reachable"
    } else if ws.method != Method::Certified {
        "not_found"
    } else if b.undecided.contains(i) {
        "undecided"
    } else {
        "unreachable"
    }
}

/// Calls `f` on every row, branches in order, nodes in grid order.
pub fn for_each_row<E>(
    ws: &Workspace,
    robot: &Robot,
    mut f: impl FnMut(&NodeRow) -> Result<(), E>,
) -> Result<(), E> {
    let grid = &ws.slice.grid;
    for b in &ws.branches {
        // αB is fixed by the orientation in case 1, the same at every node
        // of a layer.
        let fixed_alpha_b: Vec<Option<f64>> = (0..grid.layers)
            .map(|k| {
                InverseKinematics::new(robot, &ws.pose(k * grid.layer_len()))
                    .branch(b.branch)
                    .fixed_alpha_b()
            })
            .collect();
        for i in 0..grid.len() {
            let iw = grid.layer(i);
            let p = grid.position(i);
            let witness = b.witness(i);
            f(&NodeRow {
                index: grid.coords(i),
                position: [p.x, p.y, p.z],
                sigma: [b.branch.sigma1(), b.branch.sigma2()],
                classes: [
                    b.reachable.contains(i),
                    b.boundary.contains(i),
                    b.barrier.contains(i),
                ],
                component: witness.map(|_| b.components[i]),
                witness: witness.map(|dv| {
                    let alpha_b = fixed_alpha_b[iw].unwrap_or(dv.alpha_b);
                    [dv.phi1_b.to_degrees(), dv.psi_b, alpha_b.to_degrees()]
                }),
                closed_by_structure: b.closed_by_structure.contains(i),
                iw,
                gamma_deg: ws.slice.gamma_deg(iw),
                status: status(ws, b, i),
                uncertain_barrier: b.uncertain_barrier.contains(i),
            })?;
        }
    }
    Ok(())
}

/// Writes `nodes.csv` (header [`COLUMNS`]); degrees and cm, witness columns
/// empty when unreachable.
pub fn write_nodes_csv(out: &mut dyn Write, ws: &Workspace, robot: &Robot) -> std::io::Result<()> {
    writeln!(out, "{}", COLUMNS.join(","))?;
    for_each_row(ws, robot, |r| {
        let [ix, iy, iz] = r.index;
        let b = |v: bool| u8::from(v);
        write!(
            out,
            "{ix},{iy},{iz},{},{},{},{},{},{},{},{},",
            r.position[0],
            r.position[1],
            r.position[2],
            r.sigma[0],
            r.sigma[1],
            b(r.classes[0]),
            b(r.classes[1]),
            b(r.classes[2]),
        )?;
        match (r.component, r.witness) {
            (Some(c), Some([phi1, psi, alpha])) => write!(out, "{c},{phi1},{psi},{alpha}")?,
            _ => write!(out, ",,,")?,
        }
        writeln!(
            out,
            ",{},{},{},{},{}",
            b(r.closed_by_structure),
            r.iw,
            r.gamma_deg,
            r.status,
            b(r.uncertain_barrier),
        )
    })
}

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

/// Writes record batches as a Parquet file (Snappy, one row group per
/// batch): the one Parquet writer of the crate's tables.
pub(crate) fn write_parquet(
    out: &mut dyn Write,
    schema: arrow_schema::SchemaRef,
    batches: impl IntoIterator<Item = RecordBatch>,
) -> std::io::Result<()> {
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .build();
    // ArrowWriter needs `Write + Send`; `out` is only `Write`.
    let mut buffer = Vec::new();
    {
        let mut writer = ArrowWriter::try_new(&mut buffer, schema, Some(props))
            .map_err(std::io::Error::other)?;
        for batch in batches {
            writer.write(&batch).map_err(std::io::Error::other)?;
            writer.flush().map_err(std::io::Error::other)?;
        }
        writer.close().map_err(std::io::Error::other)?;
    }
    out.write_all(&buffer)
}
