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
//! | `load_factor` | float64, null if unreachable or without gravity | the witness's load factor k* |
//! | `closed_by_gravity` | bool | reachable without gravity (same beams), not with it |
//!
//! In the CSV, booleans are 0/1 and nulls empty fields. The Parquet writer
//! (feature `parquet`) is in `workspace::parquet`.

use std::io::Write;

use crate::kinematics::InverseKinematics;
use crate::robot::Robot;
use crate::workspace::{BranchWorkspace, Method, Workspace};

/// The columns, in order (the CSV header).
pub const COLUMNS: [&str; 22] = [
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
    "load_factor",
    "closed_by_gravity",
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
    /// The witness's load factor k* (reachable nodes under gravity only).
    pub load_factor: Option<f64>,
    /// Reachable without gravity, not with it.
    pub closed_by_gravity: bool,
}

/// The `status` column: `reachable` (a witness), and for the unreachable
/// nodes `unreachable` (proved, certified method), `undecided` (certified
/// method, no proof within the limits) or `not_found` (the other methods:
/// no posture found, nothing proved).
pub fn status(ws: &Workspace, b: &BranchWorkspace, i: usize) -> &'static str {
    STATUSES[status_index(ws, b, i)]
}

/// The values of the `status` column.
pub(crate) const STATUSES: [&str; 4] = ["reachable", "not_found", "undecided", "unreachable"];

/// [`status`] as an index into [`STATUSES`].
#[inline]
pub(crate) fn status_index(ws: &Workspace, b: &BranchWorkspace, i: usize) -> usize {
    if b.reachable.contains(i) {
        0
    } else if ws.method != Method::Certified {
        1
    } else if b.undecided.contains(i) {
        2
    } else {
        3
    }
}

/// αB per layer where the orientation fixes it (case 1: the same at every
/// node of a layer), `None` where it is a decision variable (case 2).
pub(crate) fn fixed_alpha_b(
    ws: &Workspace,
    robot: &Robot,
    b: &BranchWorkspace,
) -> Vec<Option<f64>> {
    let grid = &ws.slice.grid;
    (0..grid.layers)
        .map(|k| {
            InverseKinematics::new(robot, &ws.pose(k * grid.layer_len()))
                .branch(b.branch)
                .fixed_alpha_b()
        })
        .collect()
}

/// Calls `f` on every row, branches in order, nodes in grid order.
pub(crate) fn for_each_row<E>(
    ws: &Workspace,
    robot: &Robot,
    mut f: impl FnMut(&NodeRow) -> Result<(), E>,
) -> Result<(), E> {
    let grid = &ws.slice.grid;
    for b in &ws.branches {
        let fixed_alpha_b = fixed_alpha_b(ws, robot, b);
        for i in 0..grid.len() {
            let iw = grid.layer(i);
            let p = grid.position(i);
            let witness = b.witness(i);
            f(&NodeRow {
                index: grid.coords(i),
                position: [p.x, p.y, p.z],
                sigma: [b.branch.sigma1_or_zero(), b.branch.sigma2()],
                classes: [
                    b.reachable.contains(i),
                    b.boundary.contains(i),
                    b.barrier.contains(i),
                ],
                component: b.component(i),
                witness: witness.map(|dv| {
                    let alpha_b = fixed_alpha_b[iw].unwrap_or(dv.alpha_b);
                    [dv.phi1_b.to_degrees(), dv.psi_b, alpha_b.to_degrees()]
                }),
                closed_by_structure: b.closed_by_structure.contains(i),
                iw,
                gamma_deg: ws.slice.gamma_deg(iw),
                status: status(ws, b, i),
                uncertain_barrier: b.uncertain_barrier.contains(i),
                load_factor: b.load_factor(i),
                closed_by_gravity: b.closed_by_gravity.contains(i),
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
        write!(
            out,
            ",{},{},{},{},{},",
            b(r.closed_by_structure),
            r.iw,
            r.gamma_deg,
            r.status,
            b(r.uncertain_barrier),
        )?;
        if let Some(k) = r.load_factor {
            write!(out, "{k}")?;
        }
        writeln!(out, ",{}", b(r.closed_by_gravity))
    })
}
