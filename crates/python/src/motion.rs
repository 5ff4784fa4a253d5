//! `plan` (foot B between two poses, foot A fixed: the joint-space
//! planner of `hyrecro plan --from … --to …`) and `climb` (`hyrecro
//! climb`), each returning the JSON text of plan.json / climb.json.

use hyrecro_core::climbing::{self, ClimbOptions, ClimbReport, ClimbStructure, Source};
use hyrecro_core::collision::Obb;
use hyrecro_core::planning::{self, PlanReport, PosePlanOptions};
use hyrecro_core::structure::Structure;
use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;

use super::convert::pose_from_json;
use super::{Robot, Scene, error};

/// Plans foot B from pose `start` to pose `goal` (JSON, in {A}) among the
/// scene's beams; the plan.json text. `seed` (default: the scene's, else
/// 1), `iterations` the search's budget, `approach` the retreat/approach
/// along a face normal (cm). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (robot, scene, start, goal, seed=None, iterations=None, approach=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    py: Python<'_>,
    robot: &Robot,
    scene: &Scene,
    start: &str,
    goal: &str,
    seed: Option<u64>,
    iterations: Option<usize>,
    approach: Option<f64>,
) -> PyResult<String> {
    let (from, to) = (
        pose_from_json(start, "start")?,
        pose_from_json(goal, "goal")?,
    );
    let r = &robot.robot;
    let foot_a = Obb::foot(r, &Vector3::zeros(), &Matrix3::identity());
    let structure = Structure::new(&scene.scene.slice.beams, &foot_a)
        .map_err(error)?
        .with_support(hyrecro_core::workspace::support_of(r, &scene.scene.slice).map_err(error)?);
    let mut options = PosePlanOptions::default();
    options.joint.seed = seed.or(scene.scene.search.seed).unwrap_or(1);
    if let Some(n) = iterations {
        if n == 0 {
            return Err(error(
                "invalid `iterations`: 0: the search needs at least one",
            ));
        }
        options.joint.budget.max_iterations = n;
    }
    options.approach_cm = approach.unwrap_or(options.approach_cm);
    options.validate().map_err(error)?;
    let planned = py
        .detach(|| planning::plan_poses(r, &structure, &from, &to, &options))
        .map_err(error)?;
    Ok(PlanReport::new(&planned.plan, None)
        .with_robot(r, &planned.plan, &structure)
        .to_json_text())
}

/// Plans a climb of the structure (TOML text; `origin` names it in
/// errors and climb.json) as `hyrecro climb` does; the climb.json text.
/// `goal` as `--goal` (a beam's name or `FOOT:BEAM:FACE:U,V[:YAW]`);
/// `gravity` (m/s², world frame) as `--gravity`: it replaces the file's,
/// `[0, 0, 0]` for none. An option not given takes `ClimbOptions`'
/// default, as the CLI's flags do.
#[pyfunction]
#[pyo3(signature = (robot, structure, origin, goal=None, spacing=None, yaw_step=None, samples=None, max_steps=None, seed=None, proof_boxes=None, gravity=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn climb(
    py: Python<'_>,
    robot: &Robot,
    structure: &str,
    origin: &str,
    goal: Option<&str>,
    spacing: Option<f64>,
    yaw_step: Option<f64>,
    samples: Option<usize>,
    max_steps: Option<usize>,
    seed: Option<u64>,
    proof_boxes: Option<usize>,
    gravity: Option<[f64; 3]>,
) -> PyResult<String> {
    let r = &robot.robot;
    let mut s = ClimbStructure::from_toml_str(structure, origin, r).map_err(error)?;
    if let Some(g) = gravity {
        let g = hyrecro_core::statics::gravity("gravity", g).map_err(error)?;
        s.beams = s.beams.with_gravity(g);
    }
    if let Some(goal) = goal {
        s.goal = s.parse_goal(goal, r, "goal").map_err(error)?;
        s.tour.clear();
    }
    let mut options = ClimbOptions::default();
    let o = &mut options;
    o.lattice.spacing = spacing.unwrap_or(o.lattice.spacing);
    o.lattice.yaw_step_deg = yaw_step.unwrap_or(o.lattice.yaw_step_deg);
    o.samples = samples.unwrap_or(o.samples);
    o.max_steps = max_steps.unwrap_or(o.max_steps);
    o.seed = seed.unwrap_or(o.seed);
    o.motion.joint.seed = o.seed;
    o.proof_boxes = proof_boxes.unwrap_or(o.proof_boxes);
    options.validate().map_err(error)?;
    let c = py
        .detach(|| climbing::climb(r, &s, &options))
        .map_err(error)?;
    let sources = [
        Source::new(&r.name, &robot.origin, robot.text.as_bytes()),
        Source::new(&s.name, origin, structure.as_bytes()),
    ];
    Ok(ClimbReport::new(r, &s, &c, sources).to_json_text())
}
