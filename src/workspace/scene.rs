//! Scene files (`assets/scenes/*.toml`): a workspace slice (fixed
//! orientation of foot B, grid box), search options, a default trajectory
//! and optional beams for the viewer. Lengths in cm, angles in degrees.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::kinematics::{Pose, rotation_from_euler_zyx_deg, rotation_from_matrix};
use crate::workspace::grid::{Axis, Grid};

/// The paper's Example 1 (R = I, p_z = 0), embedded.
pub const EXAMPLE1_TOML: &str = include_str!("../../assets/scenes/example1.toml");
/// The paper's Example 2 (R = Rz(90°), p_z = 0), embedded.
pub const EXAMPLE2_TOML: &str = include_str!("../../assets/scenes/example2.toml");
/// Our case-1 slice with four branches (R = Rx(90°), p_z = −40), embedded.
pub const PERPENDICULAR_TOML: &str = include_str!("../../assets/scenes/perpendicular.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: String,
    #[serde(default)]
    description: String,
    orientation: OrientationFile,
    grid: GridFile,
    #[serde(default)]
    search: SearchFile,
    trajectory: Option<TrajectoryFile>,
    #[serde(default, rename = "beam")]
    beams: Vec<BeamFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrientationFile {
    matrix: Option<[[f64; 3]; 3]>,
    euler_zyx_deg: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    x: AxisFile,
    y: AxisFile,
    z: AxisFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    min: Option<f64>,
    max: Option<f64>,
    n: Option<i64>,
    value: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SearchFile {
    method: Option<String>,
    samples: Option<i64>,
    seed: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrajectoryFile {
    waypoints: Vec<[f64; 3]>,
    sigma1: Option<i64>,
    sigma2: i64,
    step: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BeamFile {
    name: Option<String>,
    centre: [f64; 3],
    size: [f64; 3],
    #[serde(default)]
    euler_zyx_deg: [f64; 3],
}

/// A slice of the workspace: fixed orientation of foot B and a grid of positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// Orientation ᴬR_B of foot B, the same at every node.
    pub rotation: Rotation3<f64>,
    /// Grid of positions of foot B in {A} (cm).
    pub grid: Grid,
}

impl Slice {
    /// The pose of foot B at position `p` (cm, in {A}) with the slice's orientation.
    pub fn pose_at(&self, p: &Vector3<f64>) -> Pose {
        Pose::from_parts((*p).into(), self.rotation)
    }

    /// The pose of foot B at grid node `i`.
    pub fn node_pose(&self, i: usize) -> Pose {
        self.pose_at(&self.grid.position(i))
    }
}

/// A default trajectory of foot B at the slice's orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectorySpec {
    /// Polyline of foot B positions in {A} (cm), start first.
    pub waypoints: Vec<Vector3<f64>>,
    /// Branch σ1 (0 in case 2).
    pub sigma1: i8,
    /// Branch σ2.
    pub sigma2: i8,
    /// Largest step length along the path (cm).
    pub step: f64,
}

/// A beam of the climbed structure, drawn as a grey box (not collided with yet).
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// Label.
    pub name: String,
    /// Centre in {A} (cm).
    pub centre: Vector3<f64>,
    /// Full size along the beam's axes (cm).
    pub size: Vector3<f64>,
    /// Orientation in {A}.
    pub rotation: Rotation3<f64>,
}

/// Search options of a scene (overridable at the CLI).
#[derive(Debug, Clone, PartialEq)]
pub struct SearchDefaults {
    /// `fast` or `monte-carlo`.
    pub method: Option<String>,
    /// Monte-Carlo sample budget n_t per (node, branch).
    pub samples: Option<usize>,
    /// Seed of every random draw.
    pub seed: Option<u64>,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Title, e.g. "Example 1".
    pub name: String,
    /// Free text shown in summaries.
    pub description: String,
    /// The slice to compute.
    pub slice: Slice,
    /// Search options.
    pub search: SearchDefaults,
    /// Default trajectory, if any.
    pub trajectory: Option<TrajectorySpec>,
    /// Beams for the viewer.
    pub beams: Vec<Beam>,
}

fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("{v} is not a finite number")))
    }
}

fn sigma(field: &str, v: i64) -> Result<i8> {
    match v {
        1 => Ok(1),
        -1 => Ok(-1),
        _ => Err(Error::invalid(field, format!("{v} must be 1 or -1"))),
    }
}

impl AxisFile {
    fn to_axis(&self, name: &str) -> Result<Axis> {
        let field = |k: &str| format!("grid.{name}.{k}");
        match (self.value, self.min, self.max, self.n) {
            (Some(v), None, None, None) => Ok(Axis::fixed(finite(&field("value"), v)?)),
            (None, Some(min), Some(max), Some(n)) => {
                let min = finite(&field("min"), min)?;
                let max = finite(&field("max"), max)?;
                if n < 2 {
                    return Err(Error::invalid(
                        field("n"),
                        format!("{n} nodes: a free axis needs n ≥ 2 (use `value` to fix it)"),
                    ));
                }
                if max <= min {
                    return Err(Error::invalid(
                        field("max"),
                        format!("{max} must be greater than min = {min}"),
                    ));
                }
                Ok(Axis {
                    min,
                    max,
                    n: n as usize,
                })
            }
            _ => Err(Error::invalid(
                format!("grid.{name}"),
                "give either `value` (a fixed coordinate) or all of `min`, `max`, `n`",
            )),
        }
    }
}

impl Scene {
    /// Parses and validates a scene; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let file: SceneFile = toml::from_str(text).map_err(|e| Error::Toml {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        file.validate()
    }

    /// Reads, parses and validates a scene file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Scene::from_toml_str(&text, &path.display().to_string())
    }

    /// The paper's Example 1 or 2, or (3) our four-branch case-1 slice.
    pub fn example(n: u8) -> Result<Self> {
        let (text, name) = match n {
            1 => (EXAMPLE1_TOML, "<embedded example1.toml>"),
            2 => (EXAMPLE2_TOML, "<embedded example2.toml>"),
            3 => (PERPENDICULAR_TOML, "<embedded perpendicular.toml>"),
            _ => {
                return Err(Error::invalid(
                    "--example",
                    format!("{n}: the examples are 1 and 2 (the paper's) and 3 (four branches)"),
                ));
            }
        };
        Scene::from_toml_str(text, name)
    }
}

impl SceneFile {
    fn validate(self) -> Result<Scene> {
        let rotation = match (self.orientation.matrix, self.orientation.euler_zyx_deg) {
            (Some(m), None) => {
                rotation_from_matrix(&Matrix3::from_fn(|i, j| m[i][j]), "orientation.matrix")?
            }
            (None, Some(e)) => {
                for (k, v) in e.iter().enumerate() {
                    finite(&format!("orientation.euler_zyx_deg[{k}]"), *v)?;
                }
                rotation_from_euler_zyx_deg(e)
            }
            _ => {
                return Err(Error::invalid(
                    "orientation",
                    "give exactly one of `matrix` (rows) or `euler_zyx_deg` ([z, y, x])",
                ));
            }
        };
        let grid = Grid {
            axes: [
                self.grid.x.to_axis("x")?,
                self.grid.y.to_axis("y")?,
                self.grid.z.to_axis("z")?,
            ],
        };
        if grid.dimension() == 0 {
            return Err(Error::invalid("grid", "at least one axis must be free"));
        }
        let samples = match self.search.samples {
            Some(n) if n < 1 => {
                return Err(Error::invalid("search.samples", format!("{n} must be ≥ 1")));
            }
            n => n.map(|n| n as usize),
        };
        let trajectory = self.trajectory.map(|t| t.validate()).transpose()?;
        let beams = self
            .beams
            .into_iter()
            .enumerate()
            .map(|(i, b)| b.validate(i))
            .collect::<Result<Vec<_>>>()?;
        Ok(Scene {
            name: self.name,
            description: self.description,
            slice: Slice { rotation, grid },
            search: SearchDefaults {
                method: self.search.method,
                samples,
                seed: self.search.seed,
            },
            trajectory,
            beams,
        })
    }
}

impl TrajectoryFile {
    fn validate(self) -> Result<TrajectorySpec> {
        if self.waypoints.len() < 2 {
            return Err(Error::invalid(
                "trajectory.waypoints",
                "needs at least a start and a goal",
            ));
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            for v in w {
                finite(&format!("trajectory.waypoints[{i}]"), *v)?;
            }
        }
        let step = finite("trajectory.step", self.step.unwrap_or(0.5))?;
        if step <= 0.0 {
            return Err(Error::invalid(
                "trajectory.step",
                format!("{step} cm must be > 0"),
            ));
        }
        Ok(TrajectorySpec {
            waypoints: self.waypoints.iter().map(|w| Vector3::from(*w)).collect(),
            sigma1: match self.sigma1 {
                None | Some(0) => 0,
                Some(s) => sigma("trajectory.sigma1", s)?,
            },
            sigma2: sigma("trajectory.sigma2", self.sigma2)?,
            step,
        })
    }
}

impl BeamFile {
    fn validate(self, i: usize) -> Result<Beam> {
        let field = format!("beam[{i}].size");
        for v in self.size {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(field, format!("{v} cm must be > 0")));
            }
        }
        for v in self.centre {
            finite(&format!("beam[{i}].centre"), v)?;
        }
        Ok(Beam {
            name: self.name.unwrap_or_else(|| format!("beam{i}")),
            centre: Vector3::from(self.centre),
            size: Vector3::from(self.size),
            rotation: rotation_from_euler_zyx_deg(self.euler_zyx_deg),
        })
    }
}
