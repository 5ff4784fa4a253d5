//! `hyrecro._hyrecro`: the extension module under the Python package
//! `hyrecro` (`python/hyrecro/__init__.py` wraps it). It holds the core
//! crate's robot, scenes and workspaces as Python objects and passes
//! everything else as JSON text (postures and poses in, plan.json and
//! climb.json out), which the package turns into dicts. Every
//! computation runs with the GIL released; errors are
//! `hyrecro.HyrecroError` (a `ValueError`) with the library's message,
//! which names the field.

mod convert;
mod motion;
mod progress;
mod workspace;

use pyo3::prelude::*;

pyo3::create_exception!(
    _hyrecro,
    HyrecroError,
    pyo3::exceptions::PyValueError,
    "An error of the hyrecro library: bad input (the message names the field and the reason) or a failed computation."
);

/// The library's error as a Python exception.
pub(crate) fn error(e: impl std::fmt::Display) -> PyErr {
    HyrecroError::new_err(e.to_string())
}

/// The robot: its geometry, limits and collision boxes (cm, degrees in
/// the file), and the TOML text it was read from.
#[pyclass(frozen, module = "hyrecro._hyrecro")]
pub struct Robot {
    pub(crate) robot: hyrecro_core::Robot,
    pub(crate) text: String,
    pub(crate) origin: String,
}

#[pymethods]
impl Robot {
    /// The paper's robot (assets/robot/icinco2016.toml).
    #[staticmethod]
    fn default() -> Self {
        Robot {
            robot: hyrecro_core::Robot::default(),
            text: hyrecro_core::robot::DEFAULT_ROBOT_TOML.to_string(),
            origin: "embedded".to_string(),
        }
    }

    /// A robot from TOML text; `origin` names it in errors.
    #[staticmethod]
    fn from_toml_text(text: &str, origin: &str) -> PyResult<Self> {
        let robot = hyrecro_core::Robot::from_toml_str(text, origin).map_err(error)?;
        Ok(Robot {
            robot,
            text: text.to_string(),
            origin: origin.to_string(),
        })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.robot.name.clone()
    }

    /// Where it was read from (`embedded` for the default).
    #[getter]
    fn origin(&self) -> String {
        self.origin.clone()
    }

    /// The TOML text.
    #[getter]
    fn toml(&self) -> String {
        self.text.clone()
    }

    fn __repr__(&self) -> String {
        format!("Robot({:?}, origin={:?})", self.robot.name, self.origin)
    }
}

/// A scene: the slice of foot B's poses (grid, orientation, beams), the
/// search defaults, an optional trajectory and plan.
#[pyclass(frozen, module = "hyrecro._hyrecro")]
pub struct Scene {
    pub(crate) scene: hyrecro_core::Scene,
}

#[pymethods]
impl Scene {
    /// Example 1 or 2 of the paper, as shipped.
    #[staticmethod]
    fn example(n: u8) -> PyResult<Self> {
        let scene = hyrecro_core::Scene::example(n).map_err(error)?;
        Ok(Scene { scene })
    }

    /// A scene from TOML text; `origin` names it in errors.
    #[staticmethod]
    fn from_toml_text(text: &str, origin: &str) -> PyResult<Self> {
        let scene = hyrecro_core::Scene::from_toml_str(text, origin).map_err(error)?;
        Ok(Scene { scene })
    }

    /// The scene's title.
    #[getter]
    fn name(&self) -> String {
        self.scene.name.clone()
    }

    /// Nodes per position axis and the number of layers:
    /// (nx, ny, nz, layers); a fixed axis has one node.
    #[getter]
    fn grid(&self) -> (usize, usize, usize, usize) {
        let g = &self.scene.slice.grid;
        let [nx, ny, nz] = g.dims();
        (nx, ny, nz, g.layers)
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?})", self.scene.name)
    }
}

/// The extension module.
#[pymodule]
fn _hyrecro(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HyrecroError", m.py().get_type::<HyrecroError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Robot>()?;
    m.add_class::<Scene>()?;
    m.add_class::<workspace::Workspace>()?;
    m.add_class::<workspace::NodeStream>()?;
    m.add_function(wrap_pyfunction!(workspace::compute, m)?)?;
    m.add_function(wrap_pyfunction!(convert::fk, m)?)?;
    m.add_function(wrap_pyfunction!(convert::ik, m)?)?;
    m.add_function(wrap_pyfunction!(motion::plan, m)?)?;
    m.add_function(wrap_pyfunction!(motion::climb, m)?)?;
    Ok(())
}
