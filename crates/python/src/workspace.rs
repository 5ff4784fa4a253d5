//! `compute`: a scene's workspace as the command line computes it, and the
//! result: the node table as an Arrow stream (the columns and types of
//! nodes.parquet, handed over through the Arrow C stream interface, no
//! copy), per-branch masks as bytes the package shapes as the grid, and
//! summary.json.

use std::ffi::CString;
use std::ops::Range;
use std::sync::Arc;

use arrow_array::RecordBatchIterator;
use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use hyrecro_core::workspace::{self, Method, Silent, Workspace as Ws};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyCapsule};

use super::progress::Callback;
use super::{Robot, Scene, error};

/// A computed workspace of a scene's slice.
#[pyclass(frozen, module = "hyrecro._hyrecro")]
pub struct Workspace {
    ws: Arc<Ws>,
    robot: hyrecro_core::Robot,
    scene_name: String,
}

/// The node table as an Arrow C stream (`__arrow_c_stream__`): record
/// batches of at most `BATCH_ROWS` rows, branches in order, each made when
/// the consumer asks for it.
#[pyclass(frozen, module = "hyrecro._hyrecro")]
pub struct NodeStream {
    ws: Arc<Ws>,
    robot: hyrecro_core::Robot,
}

#[pymethods]
impl NodeStream {
    /// The Arrow PyCapsule stream protocol: a capsule holding an
    /// `ArrowArrayStream` of the table's record batches.
    #[pyo3(signature = (requested_schema=None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema; // the table's own schema is the only one offered
        // Batches of BATCH_ROWS rows, each made when the consumer asks.
        let (ws, robot) = (self.ws.clone(), self.robot.clone());
        let n = ws.slice.grid.len();
        let chunks: Vec<(usize, Range<usize>)> = (0..ws.branches.len())
            .flat_map(|b| {
                workspace::pieces(0..n, workspace::BATCH_ROWS)
                    .into_iter()
                    .map(move |r| (b, r))
            })
            .collect();
        let batches = chunks
            .into_iter()
            .map(move |(b, rows)| Ok(workspace::record_batch_of(&ws, &robot, b, rows)));
        let reader = RecordBatchIterator::new(batches, Arc::new(workspace::schema()));
        let stream = FFI_ArrowArrayStream::new(Box::new(reader));
        let name = CString::new("arrow_array_stream").expect("no NUL");
        PyCapsule::new(py, stream, Some(name))
    }
}

#[pymethods]
impl Workspace {
    /// The node table as an Arrow stream object (`pyarrow.table(...)`
    /// reads it).
    fn node_stream(&self) -> NodeStream {
        NodeStream {
            ws: self.ws.clone(),
            robot: self.robot.clone(),
        }
    }

    /// summary.json as text.
    fn summary_json(&self) -> String {
        workspace::summary_json(&self.ws, &self.robot, &self.scene_name).to_string()
    }

    /// The branches, in the table's order: (σ1, σ2), σ1 = 0 in case 2.
    fn branches(&self) -> Vec<(i8, i8)> {
        self.ws
            .branches
            .iter()
            .map(|b| (b.branch.sigma1_or_zero(), b.branch.sigma2()))
            .collect()
    }

    /// Nodes per position axis and layers: (nx, ny, nz, layers); node
    /// i = ix + nx·(iy + ny·(iz + nz·layer)).
    fn dims(&self) -> (usize, usize, usize, usize) {
        let g = &self.ws.slice.grid;
        let [nx, ny, nz] = g.dims();
        (nx, ny, nz, g.layers)
    }

    /// One byte per node of branch `b` (index in [`Workspace::branches`]):
    /// 1 where the node is in `kind` (`reachable`, `boundary`, `barrier`),
    /// in grid order.
    fn mask<'py>(&self, py: Python<'py>, b: usize, kind: &str) -> PyResult<Bound<'py, PyBytes>> {
        let branch = self.branch(b)?;
        let set = match kind {
            "reachable" => &branch.reachable,
            "boundary" => &branch.boundary,
            "barrier" => &branch.barrier,
            _ => {
                return Err(error(format!(
                    "invalid `kind`: `{kind}`: expected reachable, boundary or barrier"
                )));
            }
        };
        let bytes: Vec<u8> = (0..self.ws.slice.grid.len())
            .map(|i| u8::from(set.contains(i)))
            .collect();
        Ok(PyBytes::new(py, &bytes))
    }

    /// The component label of every node of branch `b`, little-endian u32
    /// in grid order (1 = the largest component, 0 = unreachable).
    fn components<'py>(&self, py: Python<'py>, b: usize) -> PyResult<Bound<'py, PyBytes>> {
        let branch = self.branch(b)?;
        let bytes: Vec<u8> = (0..self.ws.slice.grid.len())
            .flat_map(|i| branch.component(i).unwrap_or(0).to_le_bytes())
            .collect();
        Ok(PyBytes::new(py, &bytes))
    }

    /// Wall time of the engine: the emptiness tests and the
    /// classification (s).
    #[getter]
    fn engine_seconds(&self) -> f64 {
        self.ws.elapsed.as_secs_f64()
    }

    /// The engine's one-paragraph report (as the command line prints it).
    fn report(&self) -> String {
        self.ws.report(&self.scene_name)
    }
}

impl Workspace {
    fn branch(&self, b: usize) -> PyResult<&workspace::BranchWorkspace> {
        self.ws.branches.get(b).ok_or_else(|| {
            error(format!(
                "invalid `branch`: index {b}, the workspace has {}",
                self.ws.branches.len()
            ))
        })
    }
}

/// A method by its command-line name.
fn method(name: &str) -> PyResult<Method> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        error(format!(
            "invalid `method`: `{name}`: expected fast, monte-carlo or certified"
        ))
    })
}

/// The workspace of `scene` for `robot`, as `hyrecro workspace` computes
/// it: the scene's `[search]` and grid where an argument is `None`;
/// `grid` the node counts of the free axes; `structure=False` leaves the
/// beams out; `progress(done, total)` is called as (node, branch) pairs
/// are decided. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (robot, scene, method=None, grid=None, seed=None, samples=None, structure=true, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn compute(
    py: Python<'_>,
    robot: &Robot,
    scene: &Scene,
    method: Option<&str>,
    grid: Option<Vec<usize>>,
    seed: Option<u64>,
    samples: Option<usize>,
    structure: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Workspace> {
    let mut s = scene.scene.clone();
    if !structure {
        s.slice = s.slice.without_structure();
    }
    if let Some(counts) = grid {
        apply_grid(&mut s, &counts)?;
    }
    let mut options = s.options();
    if let Some(m) = method {
        options.method = self::method(m)?;
    }
    options.seed = seed.unwrap_or(options.seed);
    options.samples = samples.unwrap_or(options.samples);
    options.validate().map_err(error)?;
    let robot = robot.robot.clone();
    let ws = match progress {
        Some(callback) => {
            let callback = Callback::new(callback);
            let ws = py
                .detach(|| workspace::compute_with_progress(&robot, &s.slice, &options, &callback));
            callback.into_result()?;
            ws
        }
        None => py.detach(|| workspace::compute_with_progress(&robot, &s.slice, &options, &Silent)),
    }
    .map_err(error)?;
    Ok(Workspace {
        ws: Arc::new(ws),
        robot,
        scene_name: s.name,
    })
}

/// Sets the node counts of the free axes, as `--grid` does.
fn apply_grid(s: &mut hyrecro_core::Scene, counts: &[usize]) -> PyResult<()> {
    let free: Vec<usize> = (0..3).filter(|&k| s.slice.grid.axes[k].is_free()).collect();
    if counts.len() != free.len() {
        return Err(error(format!(
            "invalid `grid`: scene `{}` has {} free axes, {} counts given",
            s.name,
            free.len(),
            counts.len()
        )));
    }
    if let Some(n) = counts.iter().find(|&&n| n < 2) {
        return Err(error(format!(
            "invalid `grid`: {n}: every axis needs at least 2 nodes"
        )));
    }
    for (k, n) in free.into_iter().zip(counts) {
        s.slice.grid.axes[k].n = *n;
    }
    Ok(())
}
