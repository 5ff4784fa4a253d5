//! Scene files (`assets/scenes/*.toml`): a workspace slice (fixed
//! orientation of foot B, grid box, the beams of the climbed structure),
//! search options and a default trajectory. Lengths in cm, angles in degrees.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::kinematics::{Branch, Case, rotation_from_euler_zyx_deg, rotation_from_matrix};
use crate::structure::{Beam, coordinate, unique_names};
use crate::trajectory::TrajectoryRequest;
use crate::workspace::Sweep;
use crate::workspace::{Axis, Grid};
use crate::workspace::{Method, Options, Slice};

/// The paper's Example 1 (R = I, p_z = 0), embedded.
pub const EXAMPLE1_TOML: &str = include_str!("../../../assets/scenes/example1.toml");
/// The paper's Example 2 (R = Rz(90°), p_z = 0), embedded.
pub const EXAMPLE2_TOML: &str = include_str!("../../../assets/scenes/example2.toml");
/// Our case-1 slice with four branches (R = Rx(90°), p_z = −40), embedded.
pub const PERPENDICULAR_TOML: &str = include_str!("../../../assets/scenes/perpendicular.toml");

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
    plan: Option<PlanFile>,
    #[serde(default, rename = "beam")]
    beams: Vec<BeamFile>,
    gravity: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrientationFile {
    matrix: Option<[[f64; 3]; 3]>,
    euler_zyx_deg: Option<[f64; 3]>,
    sweep: Option<SweepFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    axis: AxisName,
    from: f64,
    to: f64,
    n: i64,
}

/// A sweep's axis: `"x"`, `"y"`, `"z"` or a vector.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum AxisName {
    Name(String),
    Vector([f64; 3]),
}

impl SweepFile {
    fn validate(&self) -> Result<Sweep> {
        let axis = match &self.axis {
            AxisName::Name(name) => Sweep::named_axis(name).ok_or_else(|| {
                Error::invalid(
                    "orientation.sweep.axis",
                    format!("`{name}`: expected \"x\", \"y\", \"z\" or a vector [x, y, z]"),
                )
            })?,
            AxisName::Vector(v) => Vector3::from(*v),
        };
        if self.n < 1 {
            return Err(Error::invalid(
                "orientation.sweep.n",
                format!("{}: at least one layer", self.n),
            ));
        }
        Sweep::new(
            axis,
            self.from,
            self.to,
            self.n as usize,
            "orientation.sweep",
        )
    }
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
    method: Option<Method>,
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
struct PlanFile {
    from: [f64; 3],
    to: [f64; 3],
    from_gamma: Option<f64>,
    to_gamma: Option<f64>,
    sigma1: Option<i64>,
    sigma2: Option<i64>,
    step: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BeamFile {
    name: Option<String>,
    centre: [f64; 3],
    size: [f64; 3],
    euler_zyx_deg: Option<[f64; 3]>,
    matrix: Option<[[f64; 3]; 3]>,
    #[serde(default = "yes")]
    collide: bool,
    #[serde(default)]
    support: bool,
}

fn yes() -> bool {
    true
}

/// Search options of a scene (overridable at the CLI); `None` keeps
/// [`crate::workspace::Options::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct SearchDefaults {
    /// The emptiness test.
    pub method: Option<Method>,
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
    pub trajectory: Option<TrajectoryRequest>,
    /// Default motion to plan (`hyrecro plan`, and the main job), if any.
    pub plan: Option<ScenePlan>,
}

/// A scene's `[plan]`: the motion `hyrecro plan` and the main job plan by
/// default.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePlan {
    /// Start of foot B (cm, γ in degrees on a stack).
    pub from: crate::planning::Target,
    /// Goal of foot B.
    pub to: crate::planning::Target,
    /// The start branch, if the scene fixes it.
    pub branch: Option<Branch>,
    /// Largest step (cm).
    pub step: f64,
}

impl PlanFile {
    /// The plan, its numbers finite and its branch valid for the case.
    fn validate(self, case: Case) -> Result<ScenePlan> {
        for (name, v) in [("from", self.from), ("to", self.to)] {
            for x in v {
                finite(&format!("plan.{name}"), x)?;
            }
        }
        for (name, g) in [("from_gamma", self.from_gamma), ("to_gamma", self.to_gamma)] {
            if let Some(g) = g {
                finite(&format!("plan.{name}"), g)?;
            }
        }
        let branch = match self.sigma2 {
            Some(s2) => Some(Branch::from_signs(self.sigma1, s2, case, "plan.")?),
            None if self.sigma1.is_some() => {
                return Err(Error::invalid("plan.sigma2", "required with plan.sigma1"));
            }
            None => None,
        };
        let step = self.step.unwrap_or(TrajectoryRequest::DEFAULT_STEP);
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::invalid(
                "plan.step",
                format!("{step} cm must be a positive length"),
            ));
        }
        Ok(ScenePlan {
            from: crate::planning::Target {
                position: Vector3::from(self.from),
                gamma_deg: self.from_gamma,
            },
            to: crate::planning::Target {
                position: Vector3::from(self.to),
                gamma_deg: self.to_gamma,
            },
            branch,
            step,
        })
    }
}

fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::invalid(field, format!("{v} is not a finite number")))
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
        let file: SceneFile = toml::from_str(text).map_err(|source| Error::Toml {
            origin: origin.to_string(),
            source,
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
                    "example",
                    format!("{n}: the examples are 1 and 2 (the paper's) and 3 (four branches)"),
                ));
            }
        };
        Scene::from_toml_str(text, name)
    }
}

impl SceneFile {
    fn validate(self) -> Result<Scene> {
        let rotation = self.orientation.rotation()?;
        let grid = Grid::new([
            self.grid.x.to_axis("x")?,
            self.grid.y.to_axis("y")?,
            self.grid.z.to_axis("z")?,
        ]);
        if grid.dimension() == 0 {
            return Err(Error::invalid("grid", "at least one axis must be free"));
        }
        let samples = match self.search.samples {
            Some(n) if n < 1 => {
                return Err(Error::invalid("search.samples", format!("{n} must be ≥ 1")));
            }
            n => n.map(|n| n as usize),
        };
        let sweep = self
            .orientation
            .sweep
            .as_ref()
            .map(SweepFile::validate)
            .transpose()?;
        // The case of every layer (a stack's are checked to agree).
        let case = match &sweep {
            Some(sw) => {
                let rotations: Vec<_> = (0..sw.n).map(|k| sw.rotation(&rotation, k)).collect();
                crate::workspace::common_case(&rotations, "orientation.sweep")?
            }
            None => Case::of_rotation(rotation.matrix()),
        };
        let trajectory = self.trajectory.map(|t| t.validate(case)).transpose()?;
        let plan = self.plan.map(|p| p.validate(case)).transpose()?;
        let beams = scene_beams(self.beams)?;
        let gravity = match self.gravity {
            Some(g) => crate::statics::gravity("gravity", g)?,
            None => None,
        };
        let slice = Slice {
            rotation,
            sweep: None,
            grid,
            beams,
            gravity,
        }
        .with_sweep(sweep);
        slice.case()?;
        Ok(Scene {
            name: self.name,
            description: self.description,
            slice,
            search: SearchDefaults {
                method: self.search.method,
                samples,
                seed: self.search.seed,
            },
            trajectory,
            plan,
        })
    }
}

impl OrientationFile {
    /// R of the slice from `matrix` or `euler_zyx_deg` (exactly one).
    fn rotation(&self) -> Result<Rotation3<f64>> {
        match (self.matrix, self.euler_zyx_deg) {
            (Some(m), None) => {
                rotation_from_matrix(&Matrix3::from_fn(|i, j| m[i][j]), "orientation.matrix")
            }
            (None, Some(e)) => {
                for (k, v) in e.iter().enumerate() {
                    finite(&format!("orientation.euler_zyx_deg[{k}]"), *v)?;
                }
                Ok(rotation_from_euler_zyx_deg(e))
            }
            _ => Err(Error::invalid(
                "orientation",
                "give exactly one of `matrix` (rows) or `euler_zyx_deg` ([z, y, x])",
            )),
        }
    }
}

/// The scene's beams, each valid and named once, at most one the support.
fn scene_beams(files: Vec<BeamFile>) -> Result<Vec<Beam>> {
    let beams = files
        .into_iter()
        .enumerate()
        .map(|(i, b)| b.validate(i))
        .collect::<Result<Vec<_>>>()?;
    unique_names(beams.iter().map(|b| b.name.as_str()), |i| {
        format!("beam[{i}].name")
    })?;
    if beams.iter().filter(|b| b.support).count() > 1 {
        return Err(Error::invalid(
            "beam",
            "more than one beam has `support = true`: foot A stands on one",
        ));
    }
    Ok(beams)
}

impl TrajectoryFile {
    /// The request, its branch validated for the slice's case.
    fn validate(self, case: Case) -> Result<TrajectoryRequest> {
        let branch = Branch::from_signs(self.sigma1, self.sigma2, case, "trajectory.")?;
        TrajectoryRequest::new(
            self.waypoints.iter().map(|w| Vector3::from(*w)).collect(),
            branch,
            self.step.unwrap_or(TrajectoryRequest::DEFAULT_STEP),
            "trajectory.",
        )
    }
}

impl BeamFile {
    pub(crate) fn validate(self, i: usize) -> Result<Beam> {
        let field = format!("beam[{i}].size");
        for v in self.size {
            coordinate(&field, v)?;
            if v <= 0.0 {
                return Err(Error::invalid(field, format!("{v} cm must be > 0")));
            }
        }
        for v in self.centre {
            coordinate(&format!("beam[{i}].centre"), v)?;
        }
        let rotation = match (self.matrix, self.euler_zyx_deg) {
            (None, None) => Rotation3::identity(),
            (Some(m), None) => rotation_from_matrix(
                &Matrix3::from_fn(|r, c| m[r][c]),
                &format!("beam[{i}].matrix"),
            )?,
            (None, Some(e)) => {
                for v in e {
                    finite(&format!("beam[{i}].euler_zyx_deg"), v)?;
                }
                rotation_from_euler_zyx_deg(e)
            }
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    format!("beam[{i}]"),
                    "give at most one of `matrix` (rows) or `euler_zyx_deg` ([z, y, x])",
                ));
            }
        };
        Ok(Beam {
            name: self.name.unwrap_or_else(|| format!("beam{i}")),
            centre: Vector3::from(self.centre),
            size: Vector3::from(self.size),
            rotation,
            collide: self.collide,
            support: self.support,
        })
    }
}

impl Scene {
    /// The engine's options with this scene's `[search]` defaults applied
    /// over [`Options::default`].
    pub fn options(&self) -> Options {
        let defaults = Options::default();
        Options {
            method: self.search.method.unwrap_or(defaults.method),
            samples: self.search.samples.unwrap_or(defaults.samples),
            seed: self.search.seed.unwrap_or(defaults.seed),
            ..defaults
        }
    }
}
