//! What a sweep computes per (design, scene, branch): the [`Metrics`] of a
//! workspace, the [`SweepRow`]s of one design ([`run_design`]), read from
//! the result cache when a sound entry exists.

use crate::cache::Cache;
use crate::error::{Error, Result};
use crate::motion::FollowerOptions;
use crate::robot::Robot;
use crate::scene::Scene;
use crate::trajectory;
use crate::workspace::{Options, Workspace, compute};

use super::design::{Design, Vary, robot_for};

/// A scene of a sweep with the engine options it is computed with.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepScene {
    /// The scene (a 2D slice).
    pub scene: Scene,
    /// The method and budgets on this scene.
    pub options: Options,
}

/// What one (design, scene, branch) gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepRow {
    /// The design's index and values.
    pub design: Design,
    /// The scene's name.
    pub scene: String,
    /// The branch (σ1, σ2); `None` when the design is invalid.
    pub sigma: Option<[i8; 2]>,
    /// The validation error of an invalid design (then no metrics).
    pub error: Option<String>,
    /// The metrics (absent for an invalid design).
    pub metrics: Option<Metrics>,
}

/// The workspace's figures on one branch of one scene (2D slices: areas in
/// cm², lengths in cm as node counts × grid spacing).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    /// Reachable nodes.
    pub reachable: usize,
    /// Area of the reachable nodes (cm²).
    pub area_cm2: f64,
    /// Components of at least 1 % of the branch's reachable nodes.
    pub components: usize,
    /// Area of the largest component (cm²).
    pub largest_area_cm2: f64,
    /// Boundary nodes.
    pub boundary: usize,
    /// Length of the boundary (cm).
    pub boundary_length_cm: f64,
    /// Internal barrier nodes.
    pub barrier: usize,
    /// Length of the barriers (cm).
    pub barrier_length_cm: f64,
    /// Area reached by at least one branch (cm²).
    pub union_area_cm2: f64,
    /// Whether the scene's trajectory is blocked (`None`: no trajectory).
    pub blocked: Option<bool>,
    /// Where it was last feasible when blocked (cm).
    pub blocked_at: Option<[f64; 3]>,
}

/// The metrics of every branch of a computed workspace.
pub fn metrics(robot: &Robot, scene: &Scene, ws: &Workspace) -> Vec<([i8; 2], Metrics)> {
    let grid = &ws.slice.grid;
    let free: Vec<f64> = grid
        .axes
        .iter()
        .filter(|a| a.is_free())
        .map(|a| a.spacing())
        .collect();
    let cell: f64 = free.iter().product();
    let spacing = free.iter().copied().sum::<f64>() / free.len().max(1) as f64;
    let (blocked, blocked_at) = match &scene.trajectory {
        Some(request) => {
            let options = FollowerOptions {
                seed: ws.seed,
                ..FollowerOptions::default()
            };
            let t = trajectory::attempt(robot, ws, request, &options);
            let at = match &t.outcome {
                trajectory::Outcome::Blocked { last_feasible, .. } => {
                    Some([last_feasible.x, last_feasible.y, last_feasible.z])
                }
                _ => None,
            };
            (Some(t.is_blocked()), at)
        }
        None => (None, None),
    };
    ws.branches
        .iter()
        .map(|b| {
            let reachable = b.reachable.count();
            let big = b
                .component_sizes
                .iter()
                .filter(|&&n| 100 * n >= reachable)
                .count();
            let boundary = b.boundary.count();
            let barrier = b.barrier.count();
            (
                [b.branch.sigma1_or_zero(), b.branch.sigma2()],
                Metrics {
                    reachable,
                    area_cm2: reachable as f64 * cell,
                    components: big,
                    largest_area_cm2: b.component_sizes.first().copied().unwrap_or(0) as f64 * cell,
                    boundary,
                    boundary_length_cm: boundary as f64 * spacing,
                    barrier,
                    barrier_length_cm: barrier as f64 * spacing,
                    union_area_cm2: ws.union.count() as f64 * cell,
                    blocked,
                    blocked_at,
                },
            )
        })
        .collect()
}

/// One scene's outcome for one design: its branches' metrics, or the
/// validation error that stopped it. What the cache stores (as JSON).
pub type SceneOutcome = std::result::Result<Vec<([i8; 2], Metrics)>, String>;

/// The outcome of one design on one scene.
pub(crate) fn scene_outcome(
    robot: &Robot,
    scene: &Scene,
    options: &Options,
) -> Result<SceneOutcome> {
    match compute(robot, &scene.slice, options) {
        Ok(ws) => Ok(Ok(metrics(robot, scene, &ws))),
        Err(e @ (Error::Invalid { .. } | Error::Toml { .. })) => Ok(Err(e.to_string())),
        Err(e) => Err(e),
    }
}

/// The cache key of one design's robot on one scene with its options.
pub(crate) fn outcome_key(robot: &Robot, scene: &Scene, options: &Options) -> Result<String> {
    // What decides the outcome: the robot, the scene's slice and
    // trajectory, the options.
    crate::cache::key(
        "sweep design",
        &serde_json::json!({
            "robot": robot,
            "scene": scene.name,
            "slice": scene.slice.identity(),
            "trajectory": scene.trajectory.as_ref().map(crate::trajectory::TrajectoryRequest::identity),
            "options": options,
        }),
    )
}

/// The rows of one design over the scenes: an invalid design gives one
/// row per scene with its error. With `cache`, each (design, scene)
/// outcome is read back when a sound entry exists (`on_corrupt` hears of
/// entries that fail their checks: they are recomputed and rewritten);
/// returns the rows and the cache hits.
pub(crate) fn run_design(
    base: &str,
    varies: &[Vary],
    design: &Design,
    scenes: &[SweepScene],
    cache: Option<&Cache>,
    on_corrupt: &dyn Fn(&str),
) -> Result<(Vec<SweepRow>, usize)> {
    let row = |scene: &Scene, sigma, error, metrics| SweepRow {
        design: design.clone(),
        scene: scene.name.clone(),
        sigma,
        error,
        metrics,
    };
    let robot = match robot_for(base, varies, design) {
        Ok(r) => r,
        Err(e) => {
            let rows = scenes
                .iter()
                .map(|s| row(&s.scene, None, Some(e.to_string()), None))
                .collect();
            return Ok((rows, 0));
        }
    };
    let mut rows = Vec::new();
    let mut hits = 0;
    for SweepScene { scene, options } in scenes {
        let outcome = match cache {
            None => scene_outcome(&robot, scene, options)?,
            Some(cache) => {
                let (outcome, hit) = cache.get_or_compute(
                    &outcome_key(&robot, scene, options)?,
                    |bytes| {
                        serde_json::from_slice::<SceneOutcome>(bytes)
                            .map_err(|e| format!("not a sweep outcome: {e}"))
                    },
                    || {
                        let outcome = scene_outcome(&robot, scene, options)?;
                        let bytes = serde_json::to_vec(&outcome)
                            .map_err(|e| Error::invalid("cache", e.to_string()))?;
                        Ok((outcome, bytes))
                    },
                    on_corrupt,
                )?;
                hits += usize::from(hit);
                outcome
            }
        };
        match outcome {
            Ok(branches) => {
                for (sigma, m) in branches {
                    rows.push(row(scene, Some(sigma), None, Some(m)));
                }
            }
            Err(e) => rows.push(row(scene, None, Some(e), None)),
        }
    }
    Ok((rows, hits))
}
