//! Trajectory attempts at constant orientation (`docs/model.md`, "Trajectories
//! at constant orientation"; paper Fig. 5).
//!
//! Foot B moves along a polyline in {A} in steps of at most `step` cm. At
//! every step the branch is kept and the feasible posture nearest to the
//! previous one in the max-norm over (φ1B and αB in degrees, ψB in cm) is taken;
//! the motion is blocked when none lies within 20·step degrees and 2·step cm.

use nalgebra::{Rotation3, Vector3};
use rand::rngs::SmallRng;

use crate::error::{Error, Result};
use crate::feasibility::BranchSetup;
use crate::feasibility::kernel::NodeProblem;
use crate::feasibility::{Assessment, assess_in};
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::motion::{
    ContinuityBound, Follower, FollowerOptions, SETTLE_SCALE, discretise, nearest_accepted,
    scaled_distance,
};
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// What to attempt: foot B along a polyline at the slice's orientation, on
/// one branch, in steps of at most `step`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryRequest {
    /// Polyline of foot B positions in {A} (cm), start first.
    pub waypoints: Vec<Vector3<f64>>,
    /// The branch kept along the way.
    pub branch: Branch,
    /// Largest step along the path (cm); the continuity bounds scale with it.
    pub step: f64,
    /// The layer of an orientation stack whose orientation the motion keeps
    /// (0 for a plain slice).
    pub layer: usize,
}

impl TrajectoryRequest {
    /// The default step s (cm): `docs/model.md`, "Trajectories at constant
    /// orientation".
    pub const DEFAULT_STEP: f64 = crate::motion::DEFAULT_STEP;

    /// A validated request: at least two waypoints, all finite, and a
    /// positive finite step. `prefix` goes before `waypoints`/`step` in the
    /// error's field name (`"trajectory."` for a scene, `"--"` for options).
    pub fn new(
        waypoints: Vec<Vector3<f64>>,
        branch: Branch,
        step: f64,
        prefix: &str,
    ) -> Result<Self> {
        if waypoints.len() < 2 {
            return Err(Error::invalid(
                format!("{prefix}waypoints"),
                "needs at least a start and a goal",
            ));
        }
        for (i, w) in waypoints.iter().enumerate() {
            if w.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("{prefix}waypoints[{i}]"),
                    format!("({}, {}, {}) is not a finite position", w.x, w.y, w.z),
                ));
            }
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::invalid(
                format!("{prefix}step"),
                format!("{step} cm must be a positive length"),
            ));
        }
        Ok(TrajectoryRequest {
            waypoints,
            branch,
            step,
            layer: 0,
        })
    }
}

/// One step of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Position of foot B in {A} aimed at (cm).
    pub position: Vector3<f64>,
    /// The posture taken, or for a blocked step the nearest infeasible one:
    /// the nearest posture within limits (which then interferes), else the
    /// previous decision variables solved at this position.
    pub posture: Option<Posture>,
    /// Decision variables of `posture`.
    pub decision: Decision,
    /// Max-norm jump from the previous step's decision, as a fraction of the
    /// allowed bound (≤ 1 for a feasible step).
    pub jump: f64,
    /// Limits, joints and interference of `posture`.
    pub assessment: Option<Assessment>,
    /// True when the step continues the motion.
    pub feasible: bool,
}

/// How an attempt ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// Foot B reached the goal.
    Reached,
    /// No posture continues the motion at step `step`.
    Blocked {
        /// Index of the blocked step in [`Trajectory::steps`].
        step: usize,
        /// Why: colliding pair, violated limit or hip reach.
        reason: String,
        /// Last position reached with a feasible posture (cm).
        last_feasible: Vector3<f64>,
    },
    /// No feasible start posture on the branch.
    NoStart {
        /// Why.
        reason: String,
    },
}

/// A trajectory attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The branch kept along the way.
    pub branch: Branch,
    /// The path of foot B (cm).
    pub waypoints: Vec<Vector3<f64>>,
    /// Every step, the start first; ends with the blocked step if any.
    pub steps: Vec<Step>,
    /// How it ended.
    pub outcome: Outcome,
}

impl Trajectory {
    /// True when the motion was blocked.
    pub fn is_blocked(&self) -> bool {
        matches!(self.outcome, Outcome::Blocked { .. })
    }
}

/// Attempts the request's motion of foot B at the slice's orientation,
/// starting from the witness of the grid node nearest the start: the
/// follower ([`Follower`]) at a fixed orientation.
pub fn attempt(
    robot: &Robot,
    ws: &Workspace,
    request: &TrajectoryRequest,
    options: &FollowerOptions,
) -> Trajectory {
    let (branch, waypoints) = (request.branch, &request.waypoints);
    let points = discretise(waypoints, request.step);
    let mut traj = Trajectory {
        branch,
        waypoints: waypoints.to_vec(),
        steps: Vec::with_capacity(points.len()),
        outcome: Outcome::Reached,
    };
    let layer = request.layer.min(ws.slice.grid.layers - 1);
    let witness = match start_witness(ws, branch, &points[0], layer) {
        Ok(w) => w,
        Err(reason) => {
            traj.outcome = Outcome::NoStart { reason };
            return traj;
        }
    };
    // At the orientation of the request's layer.
    let rotation = ws.slice.layer_rotation(layer);
    let bound = ContinuityBound::of_step(options, request.step);
    let mut follower = Follower::new(
        robot,
        &ws.structure,
        bound,
        options.samples_per_shell,
        rng(options.seed, 0, Stream::Trajectory),
    );
    let feasible = |p: Vector3<f64>, decision: Decision, q: Posture, jump: f64| Step {
        position: p,
        posture: Some(q),
        decision,
        jump,
        assessment: Some(assess_in(robot, &q, &ws.structure)),
        feasible: true,
    };
    // The start re-solves the witness in a larger box: it belongs to the
    // nearest node, up to half a cell away.
    let Some((start, q)) = follower.settle(&points[0], &rotation, branch, &witness, SETTLE_SCALE)
    else {
        let at = points[0];
        let block = Block::new(robot, ws, &rotation, branch, at, witness, SETTLE_SCALE);
        let (step, reason) = block.explain(bound, options, follower.rng());
        traj.steps.push(step);
        traj.outcome = Outcome::NoStart { reason };
        return traj;
    };
    traj.steps.push(feasible(points[0], start, q, 0.0));
    let path = points[1..].iter().map(|p| (*p, rotation));
    let (steps, block) = follower.follow(branch, &start, path);
    let last = steps
        .last()
        .map_or((points[0], start), |s| (s.position, s.decision));
    for s in steps {
        traj.steps
            .push(feasible(s.position, s.decision, s.posture, s.jump));
    }
    if let Some((k, _)) = block {
        let p = points[k + 1];
        let block = Block::new(robot, ws, &rotation, branch, p, last.1, 1.0);
        let (step, reason) = block.explain(bound, options, follower.rng());
        traj.steps.push(step);
        traj.outcome = Outcome::Blocked {
            step: k + 1,
            reason,
            last_feasible: last.0,
        };
    }
    traj
}

/// The witness of the grid node nearest `start` in `layer` on `branch`,
/// or why there is none.
fn start_witness(
    ws: &Workspace,
    branch: Branch,
    start: &Vector3<f64>,
    layer: usize,
) -> std::result::Result<Decision, String> {
    let Some(b) = ws.branch_index(branch) else {
        return Err(format!("{} is not a branch of this slice", branch.label()));
    };
    let start_node = ws.slice.grid.nearest_in(start, layer);
    ws.branches[b].witness(start_node).ok_or_else(|| {
        format!(
            "the grid node nearest the start ({:.1}, {:.1}, {:.1}) is not reachable on {}",
            start.x,
            start.y,
            start.z,
            branch.label()
        )
    })
}

/// A step where no posture continues the motion, to be explained.
struct Block<'a> {
    robot: &'a Robot,
    ws: &'a Workspace,
    rotation: Rotation3<f64>,
    branch: Branch,
    position: Vector3<f64>,
    /// The decision of the last feasible posture (or the start's seed).
    prev: Decision,
    /// The search box's size in bounds.
    scale: f64,
}

impl<'a> Block<'a> {
    fn new(
        robot: &'a Robot,
        ws: &'a Workspace,
        rotation: &Rotation3<f64>,
        branch: Branch,
        position: Vector3<f64>,
        prev: Decision,
        scale: f64,
    ) -> Self {
        Block {
            robot,
            ws,
            rotation: *rotation,
            branch,
            position,
            prev,
            scale,
        }
    }

    /// The blocked step and why: the nearest posture that keeps the limits
    /// (its colliding pair), else the previous decision variables at this
    /// position (the limit they break).
    fn explain(
        &self,
        bound: ContinuityBound,
        options: &FollowerOptions,
        rng: &mut SmallRng,
    ) -> (Step, String) {
        let (robot, structure) = (self.robot, &self.ws.structure);
        let setup = BranchSetup::new(robot, self.rotation.matrix(), self.branch, structure);
        let problem = setup.node(&self.position);
        let (angle, psi) = (bound.angle, bound.psi);
        let prev = self.prev;
        let limits_only = nearest_accepted(
            &problem,
            &prev,
            angle * self.scale,
            psi * self.scale,
            options.samples_per_shell,
            rng,
            &|dv| problem.evaluate_limits(dv),
        );
        let pose = Pose::from_parts(self.position.into(), self.rotation);
        let ik = InverseKinematics::new(robot, &pose).branch(self.branch);
        let prev_n = problem.normalise(prev);
        let mut notes = Vec::new();
        let (dv, solved) = match limits_only {
            Some((dv, q)) => (dv, Ok(q)),
            None => {
                if let Ok(q) = ik.solve(&prev_n)
                    && let Some(r) = assess_in(robot, &q, structure).limit_reason()
                {
                    notes.push(format!(
                        "within the continuity bounds no posture keeps the limits ({r})"
                    ));
                }
                match nearest_anywhere(&problem, &prev_n, angle, psi, rng) {
                    Some((dv, q, dist)) => {
                        notes.push(format!(
                            "the nearest posture within limits is {dist:.1}× the continuity bound away"
                        ));
                        (dv, Ok(q))
                    }
                    None => (prev_n, ik.solve(&prev_n)),
                }
            }
        };
        let (posture, assessment, reason) = match solved {
            Ok(q) => {
                let a = assess_in(robot, &q, structure);
                let reason = blocked_reason(&a, &notes);
                (Some(q), Some(a), reason)
            }
            Err(e) => (None, None, e.to_string()),
        };
        let step = Step {
            position: self.position,
            posture,
            decision: dv,
            jump: f64::INFINITY,
            assessment,
            feasible: false,
        };
        (step, reason)
    }
}

fn blocked_reason(a: &Assessment, notes: &[String]) -> String {
    let mut parts: Vec<String> = notes.to_vec();
    let pairs: Vec<String> = a
        .interference
        .intersecting
        .iter()
        .map(|p| p.name())
        .collect();
    let beams: Vec<String> = a.structure.iter().map(|h| h.label()).collect();
    if !pairs.is_empty() {
        parts.push(format!("legs interfere: {}", pairs.join(", ")));
    }
    if !beams.is_empty() {
        parts.push(format!("the structure is in the way: {}", beams.join(", ")));
    }
    if pairs.is_empty() && beams.is_empty() {
        parts.push(
            a.limit_reason()
                .unwrap_or_else(|| "no feasible posture within the continuity bounds".into()),
        );
    }
    format!("blocked: {}", parts.join("; "))
}

/// Draws over the whole reduced decision space when the follower explains
/// a block by the nearest posture within limits.
const EXPLAIN_SAMPLES: usize = 20_000;

/// The posture within limits (interfering or not) nearest to `prev` over the
/// whole reduced decision space at this pose ([`EXPLAIN_SAMPLES`] draws),
/// with its scaled distance.
fn nearest_anywhere(
    problem: &NodeProblem,
    prev: &Decision,
    angle: f64,
    psi: f64,
    rng: &mut SmallRng,
) -> Option<(Decision, Posture, f64)> {
    let mut best: Option<(f64, Decision)> = None;
    for _ in 0..EXPLAIN_SAMPLES {
        if let Some(dv) = problem.draw_reduced(rng)
            && problem.evaluate_limits(&dv).is_some()
        {
            let d = scaled_distance(&dv, prev, angle, psi);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, dv));
            }
        }
    }
    let (_, dv) = best?;
    let q = problem.evaluate_limits(&dv)?;
    Some((dv, q, scaled_distance(&dv, prev, angle, psi)))
}

/// Whether a blocked attempt stopped "at the barrier": its last feasible
/// position lies within 2 grid nodes (Chebyshev, in node indices) of a
/// boundary or barrier node of its branch.
pub fn blocked_at_barrier(ws: &Workspace, traj: &Trajectory) -> bool {
    let Outcome::Blocked { last_feasible, .. } = &traj.outcome else {
        return false;
    };
    let Some(b) = ws.branch_index(traj.branch) else {
        return false;
    };
    let grid = &ws.slice.grid;
    let c = grid.coords(grid.nearest(last_feasible));
    let bw = &ws.branches[b];
    bw.boundary.iter().chain(bw.barrier.iter()).any(|i| {
        let n = grid.coords(i);
        (0..3).all(|k| n[k].abs_diff(c[k]) <= 2)
    })
}

impl Trajectory {
    /// One or two lines for a terminal: reached, blocked (where, why, and
    /// whether next to a boundary or barrier of the workspace `ws`), or no
    /// start.
    pub fn describe(&self, ws: &Workspace) -> String {
        match &self.outcome {
            Outcome::Reached => format!("trajectory: goal reached in {} steps", self.steps.len()),
            Outcome::Blocked {
                step,
                reason,
                last_feasible,
            } => format!(
                "trajectory: {reason}\n  at step {step} of {}, last feasible position ({:.2}, {:.2}, {:.2}) cm{}",
                self.steps.len(),
                last_feasible.x,
                last_feasible.y,
                last_feasible.z,
                if blocked_at_barrier(ws, self) {
                    ", next to a boundary/barrier of the start branch"
                } else {
                    ""
                }
            ),
            Outcome::NoStart { reason } => format!("trajectory: no start: {reason}"),
        }
    }
}

impl TrajectoryRequest {
    /// The request as plain JSON (waypoints, branch, step, layer): its
    /// identity in cache keys and sweep hashes (every field, by
    /// destructuring).
    pub(crate) fn identity(&self) -> serde_json::Value {
        let TrajectoryRequest {
            waypoints,
            branch,
            step,
            layer,
        } = self;
        let waypoints: Vec<[f64; 3]> = waypoints.iter().map(|w| (*w).into()).collect();
        serde_json::json!({
            "waypoints": waypoints,
            "branch": [branch.sigma1_or_zero(), branch.sigma2()],
            "step": step,
            "layer": layer,
        })
    }
}
