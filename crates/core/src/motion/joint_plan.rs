//! Motion planning in the joint space of one stance (foot A fixed): from a
//! start posture (or the postures of a start pose) to a goal pose of foot
//! B, with [`rrt_connect`] in the [`StanceSpace`] and the goal set of
//! [`pose_postures`]: the planner chooses the branch and the posture
//! family. Deterministic for a seed (see [`super::rrt`] for the time limit).

use std::f64::consts::PI;
use std::time::{Duration, Instant};

use super::ContinuityBound;
use super::goal::{NoPosture, PosePosture, PoseSetError, PoseSetOptions, pose_postures};
use super::rrt::{Budget, RrtOptions, Search, SearchFailure, SearchStats, rrt_connect};
use super::space::Space;
use super::stance::StanceSpace;
use crate::error::{Error, Result};
use crate::feasibility::{assess_in, posture_is_feasible};
use crate::kinematics::{Branch, Case, ORTHONORMAL_TOL, Pose, Posture, forward};
use crate::robot::Robot;
use crate::structure::Structure;

/// The default [`JointPlanOptions::sweep`] (cm): no box moves by more
/// than this between checked postures, a fraction of the thinnest box of
/// the paper's robot (the feet, 2 cm).
pub const DEFAULT_SWEEP: f64 = 1.0;

/// The smallest continuity bound accepted (rad for the angles, cm for ψ).
const MIN_BOUND: f64 = 1e-4;

/// The smallest sweep accepted (cm).
const MIN_SWEEP: f64 = 1e-3;

/// Where a joint-space plan starts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Start {
    /// Given postures (each must be feasible): the start tree's roots.
    Postures(Vec<Posture>),
    /// A pose of foot B in {A}: its postures ([`pose_postures`]) are the roots.
    Pose(Pose),
}

/// The options of [`plan_postures`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointPlanOptions {
    /// Seed of the search, the shortcuts and the pose sets.
    pub seed: u64,
    /// Iterations (≥ 1) and an optional wall-time limit of the search
    /// (the pose sets and shortcutting have fixed budgets of draws and
    /// attempts: a plan found is the same on any machine).
    pub budget: Budget,
    /// The continuity bound: one step of the distance (angles rad, ψ cm).
    pub bound: ContinuityBound,
    /// Longest edge one extension adds (continuity steps).
    pub extend: f64,
    /// Spacing of the checked (and returned) postures on every edge
    /// (continuity steps, in (0, 1]).
    pub resolution: f64,
    /// Largest displacement (cm) of any point of the robot between
    /// consecutive checked postures (`StanceSpace::sweep_bound`, a bound
    /// over the whole straight motion); `None`: the continuity steps
    /// alone, and a 10° step of φ1A may move foot B by 25 cm.
    pub sweep: Option<f64>,
    /// Random shortcut attempts on the path found.
    pub shortcut_attempts: usize,
    /// How the goal set (and a start pose's set) is drawn and spread.
    pub pose_set: PoseSetOptions,
}

impl Default for JointPlanOptions {
    /// Seed 1, 20 000 iterations without a time limit, the default step's
    /// bound (10°, 1 cm), extensions of 4 steps, edges checked every step
    /// and every [`DEFAULT_SWEEP`] cm of the robot's motion, 300 shortcut
    /// attempts, the default pose sets.
    fn default() -> Self {
        JointPlanOptions {
            seed: 1,
            budget: Budget {
                max_iterations: 20_000,
                time_limit: None,
            },
            bound: ContinuityBound::default_step(),
            extend: 4.0,
            resolution: 1.0,
            sweep: Some(DEFAULT_SWEEP),
            shortcut_attempts: 300,
            pose_set: PoseSetOptions::default(),
        }
    }
}

impl JointPlanOptions {
    /// The search's options.
    fn rrt(&self) -> RrtOptions {
        RrtOptions {
            seed: self.seed,
            budget: self.budget,
            extend: self.extend,
            resolution: self.resolution,
            shortcut_attempts: self.shortcut_attempts,
        }
    }

    /// Checks every option; the error names the field and the value (a
    /// zero budget is an error).
    pub(crate) fn validate(&self) -> Result<()> {
        self.rrt().validate()?;
        let bounds = [
            ("bound.angle", self.bound.angle, "rad", PI),
            ("bound.psi", self.bound.psi, "cm", f64::INFINITY),
        ];
        for (name, v, unit, most) in bounds {
            if !(v.is_finite() && (MIN_BOUND..=most).contains(&v)) {
                return Err(Error::invalid(
                    name,
                    format!(
                        "{v} {unit}: a bound in [{MIN_BOUND:e}, {most}] (a smaller one cuts an edge into millions of postures)"
                    ),
                ));
            }
        }
        if let Some(v) = self.sweep
            && !(v.is_finite() && v >= MIN_SWEEP)
        {
            return Err(Error::invalid(
                "sweep",
                format!("{v} cm: a displacement of at least {MIN_SWEEP} cm, or none"),
            ));
        }
        self.pose_set.validate("pose_set.")
    }
}

/// One posture of a joint-space path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointStep {
    /// The posture (rad, cm).
    pub posture: Posture,
    /// Foot B's pose in {A} by forward kinematics (cm).
    pub pose: Pose,
    /// The IK case of that pose's orientation.
    pub case: Case,
    /// The branch of the posture at that pose ([`Branch::of_posture`]).
    pub branch: Branch,
}

/// A joint-space path found.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath {
    /// Every posture, start to goal: each feasible, consecutive ones within
    /// the resolution of the bound in every joint.
    pub steps: Vec<JointStep>,
    /// Index of the start posture used (into the given postures or the
    /// start set).
    pub start: usize,
    /// Index of the goal posture reached (into [`JointPlan::goal_set`]).
    pub goal: usize,
    /// The path's length: the sum of the stance's max-norm distances of its
    /// steps (continuity steps).
    pub length: f64,
    /// The same before shortcutting (along the trees' vertices).
    pub tree_length: f64,
    /// Vertices of the trees' path.
    pub tree_vertices: usize,
}

/// Why [`plan_postures`] found no path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoJointPath {
    /// The start pose has no feasible posture.
    #[error("{0}")]
    NoStartPosture(NoPosture),
    /// The goal pose has no feasible posture.
    #[error("{0}")]
    NoGoalPosture(NoPosture),
    /// The budget of iterations is used up.
    #[error(
        "no path within the budget: {iterations} iterations used, trees of {start_nodes} (start) and {goal_nodes} (goal) postures"
    )]
    Iterations {
        /// Iterations used (the budget).
        iterations: usize,
        /// Nodes of the start tree.
        start_nodes: usize,
        /// Nodes of the goal tree.
        goal_nodes: usize,
    },
    /// The wall-time limit stopped the search.
    #[error(
        "no path within the time limit of {:.3} s: {iterations} iterations done, trees of {start_nodes} and {goal_nodes} postures",
        limit.as_secs_f64()
    )]
    TimeLimit {
        /// The limit.
        limit: Duration,
        /// Iterations done.
        iterations: usize,
        /// Nodes of the start tree.
        start_nodes: usize,
        /// Nodes of the goal tree.
        goal_nodes: usize,
    },
}

/// Found or not.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum JointOutcome {
    /// A path.
    Found(JointPath),
    /// No path, and why.
    NotFound(NoJointPath),
}

/// The result of [`plan_postures`].
#[derive(Debug, Clone, PartialEq)]
pub struct JointPlan {
    /// The path, or why none.
    pub outcome: JointOutcome,
    /// The start set when the start is a pose (empty for given postures).
    pub start_set: Vec<PosePosture>,
    /// The goal set: the goal pose's postures, the goal tree's roots.
    pub goal_set: Vec<PosePosture>,
    /// The search's iterations, tree sizes, checks and times (zero when
    /// no search ran).
    pub stats: SearchStats,
    /// Wall time of the pose sets.
    pub pose_set_time: Duration,
    /// Wall time of everything.
    pub total_time: Duration,
}

/// Checks that `pose` is a pose (finite, R a rotation); the error names `field`.
pub(crate) fn check_pose(pose: &Pose, field: &str) -> Result<()> {
    let r = pose.rotation.matrix();
    let finite = pose
        .translation
        .vector
        .iter()
        .chain(r.iter())
        .all(|x| x.is_finite());
    let defect = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if !finite || defect > ORTHONORMAL_TOL || r.determinant() <= 0.0 {
        return Err(Error::invalid(
            field,
            "not a pose: finite position, rotation orthonormal with det 1",
        ));
    }
    Ok(())
}

/// Checks given start postures: at least one, each finite and feasible
/// (else the error names `start[k]` and why, as [`assess_in`] says).
fn check_postures(
    robot: &Robot,
    structure: &Structure,
    postures: &[Posture],
    field: &str,
) -> Result<()> {
    if postures.is_empty() {
        return Err(Error::invalid(field, "no posture given"));
    }
    for (k, q) in postures.iter().enumerate() {
        let v = [
            q.phi1_a, q.phi2_a, q.psi_a, q.theta_a, q.phi1_b, q.phi2_b, q.psi_b, q.theta_b,
        ];
        if v.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(format!("{field}[{k}]"), "not finite"));
        }
        if !posture_is_feasible(robot, structure, q) {
            let a = assess_in(robot, q, structure);
            let why = a
                .limit_reason()
                .unwrap_or_else(|| format!("collides: {}", a.collisions().join(", ")));
            return Err(Error::invalid(
                format!("{field}[{k}]"),
                format!("infeasible: {why}"),
            ));
        }
    }
    Ok(())
}

/// Plans a motion of the robot standing on foot A (fixed on `structure`)
/// from `start` to a posture at the `goal` pose of foot B: the goal set of
/// [`pose_postures`] (and the start pose's, for [`Start::Pose`]) are the
/// roots of `rrt_connect` in the [`StanceSpace`]; the path found is
/// shortcut and densified, each step with its pose by forward kinematics
/// and its branch. `Err` for invalid options, a goal or start that is not
/// a pose, or given start postures that are infeasible (the error names
/// the field); a pose without a feasible posture and an exhausted budget
/// are [`JointOutcome::NotFound`].
///
/// ```
/// use hyrecro_core::collision::Obb;
/// use hyrecro_core::motion::{JointOutcome, JointPlanOptions, Start, plan_postures};
/// use hyrecro_core::structure::Structure;
/// use hyrecro_core::{Pose, Robot, Scene};
/// use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
///
/// let robot = Robot::default();
/// let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
/// let structure = Structure::new(&Scene::example(2)?.slice.beams, &foot_a)?;
/// // Foot B from beam 1's top (R = I) to beam 2's face (R = Rz(90°)).
/// let start = Pose::from_parts(Translation3::new(40.0, 0.5, 0.0), Rotation3::identity());
/// let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians());
/// let goal = Pose::from_parts(Translation3::new(63.0, 40.0, 0.0), turn);
/// let options = JointPlanOptions::default();
/// let plan = plan_postures(&robot, &structure, &Start::Pose(start), &goal, &options)?;
/// let JointOutcome::Found(path) = &plan.outcome else { panic!("{:?}", plan.outcome) };
/// let last = path.steps.last().unwrap();
/// assert!((last.pose.translation.vector - goal.translation.vector).norm() < 1e-9);
/// # Ok::<(), hyrecro_core::Error>(())
/// ```
pub fn plan_postures(
    robot: &Robot,
    structure: &Structure,
    start: &Start,
    goal: &Pose,
    options: &JointPlanOptions,
) -> Result<JointPlan> {
    plan_between(robot, structure, start, &Start::Pose(*goal), options)
}

/// [`plan_postures`] to a goal that is a pose or given postures (each
/// feasible: the goal tree's roots, [`JointPlan::goal_set`] then empty).
pub(crate) fn plan_between(
    robot: &Robot,
    structure: &Structure,
    start: &Start,
    goal: &Start,
    options: &JointPlanOptions,
) -> Result<JointPlan> {
    options.validate()?;
    for (end, field) in [(goal, "goal"), (start, "start")] {
        match end {
            Start::Postures(p) => check_postures(robot, structure, p, field)?,
            Start::Pose(p) => check_pose(p, field)?,
        }
    }
    let clock = Instant::now();
    let space = StanceSpace::new(robot, structure, options.bound).with_sweep(options.sweep);
    let mut plan = JointPlan {
        outcome: JointOutcome::NotFound(NoJointPath::Iterations {
            iterations: 0,
            start_nodes: 0,
            goal_nodes: 0,
        }),
        start_set: Vec::new(),
        goal_set: Vec::new(),
        stats: SearchStats {
            iterations: 0,
            start_nodes: 0,
            goal_nodes: 0,
            checks: 0,
            nearest_queries: 0,
            nearest_scanned: 0,
            search_time: Duration::ZERO,
            smoothing_time: Duration::ZERO,
        },
        pose_set_time: Duration::ZERO,
        total_time: Duration::ZERO,
    };
    let sets = pose_sets(&space, start, goal, options);
    plan.pose_set_time = clock.elapsed();
    let (starts, goal_set) = match sets {
        Ok(s) => s,
        Err(PoseSetError::NoPosture(e)) => {
            plan.outcome = JointOutcome::NotFound(if e.role == "start" {
                NoJointPath::NoStartPosture(e)
            } else {
                NoJointPath::NoGoalPosture(e)
            });
            plan.total_time = clock.elapsed();
            return Ok(plan);
        }
        Err(PoseSetError::Options(e)) => return Err(e),
    };
    if let Start::Pose(_) = start {
        plan.start_set = starts.clone();
    }
    let goal_postures: Vec<Posture> = goal_set.iter().map(|p| p.posture).collect();
    if let Start::Pose(_) = goal {
        plan.goal_set = goal_set;
    }
    let start_postures: Vec<Posture> = starts.iter().map(|p| p.posture).collect();
    let search = rrt_connect(&space, &start_postures, &goal_postures, &options.rrt())?;
    plan.stats = search.stats;
    plan.outcome = outcome_of(robot, &space, search, options);
    plan.total_time = clock.elapsed();
    Ok(plan)
}

/// What a joint-space search found: the path with its steps and
/// lengths, or why not (the time limit or the iteration budget: every
/// root was checked feasible before).
fn outcome_of(
    robot: &Robot,
    space: &StanceSpace,
    search: Search<Posture>,
    options: &JointPlanOptions,
) -> JointOutcome {
    let (start_nodes, goal_nodes) = (search.stats.start_nodes, search.stats.goal_nodes);
    match search.outcome {
        Ok(c) => JointOutcome::Found(JointPath {
            steps: c.path.iter().map(|q| step(robot, q)).collect(),
            start: c.start,
            goal: c.goal,
            length: path_length(space, &c.path),
            tree_length: path_length(space, &c.tree_path),
            tree_vertices: c.tree_path.len(),
        }),
        Err(SearchFailure::TimeLimit) => JointOutcome::NotFound(NoJointPath::TimeLimit {
            limit: options.budget.time_limit.unwrap_or_default(),
            iterations: search.stats.iterations,
            start_nodes,
            goal_nodes,
        }),
        // Every root was checked feasible above: only the budget is left.
        Err(_) => JointOutcome::NotFound(NoJointPath::Iterations {
            iterations: search.stats.iterations,
            start_nodes,
            goal_nodes,
        }),
    }
}

/// The start postures (as pose postures, branch of the start's own case)
/// and the goal set.
fn pose_sets(
    space: &StanceSpace,
    start: &Start,
    goal: &Start,
    options: &JointPlanOptions,
) -> std::result::Result<(Vec<PosePosture>, Vec<PosePosture>), PoseSetError> {
    // The goal's draws and the start's come from different seeds.
    let goal_set = end_set(space, goal, options, options.seed, "goal")?;
    let starts = end_set(space, start, options, options.seed.wrapping_add(1), "start")?;
    Ok((starts, goal_set))
}

/// The postures of one end: a pose's set, or the given postures.
fn end_set(
    space: &StanceSpace,
    end: &Start,
    options: &JointPlanOptions,
    seed: u64,
    role: &'static str,
) -> std::result::Result<Vec<PosePosture>, PoseSetError> {
    Ok(match end {
        Start::Pose(p) => pose_postures(space, p, &options.pose_set, seed, role)?,
        Start::Postures(list) => list
            .iter()
            .map(|q| {
                let s = step(space.robot(), q);
                PosePosture {
                    posture: *q,
                    branch: s.branch,
                    decision: q.decision(),
                }
            })
            .collect(),
    })
}

/// A step: the posture with its pose, case and branch.
fn step(robot: &Robot, q: &Posture) -> JointStep {
    let pose = forward(robot, q);
    let case = Case::of_rotation(pose.rotation.matrix());
    JointStep {
        posture: *q,
        pose,
        case,
        branch: Branch::of_posture(q, case),
    }
}

/// The sum of the stance's distances between consecutive postures.
fn path_length(space: &StanceSpace, path: &[Posture]) -> f64 {
    path.windows(2).map(|w| space.distance(&w[0], &w[1])).sum()
}
