//! Trajectory attempts at constant orientation (`docs/model.md`, "Trajectories
//! at constant orientation"; paper Fig. 5).
//!
//! Foot B moves along a polyline in {A} in steps of at most `step` cm. At
//! every step the branch is kept and the feasible posture nearest to the
//! previous one in the max-norm over (φ1B and αB in degrees, ψB in cm) is taken;
//! the motion is blocked when none lies within 20·step degrees and 2·step cm.

use nalgebra::Vector3;
use rand::Rng;
use rand::rngs::SmallRng;

use crate::check::{Assessment, assess_in};
use crate::error::{Error, Result};
use crate::interval::Interval;
use crate::kinematics::{Branch, Decision, InverseKinematics, Posture, wrap_angle};
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::workspace::Workspace;
use crate::workspace::kernel::{BranchSetup, NodeProblem};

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
    pub const DEFAULT_STEP: f64 = 0.5;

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

/// How the follower searches: continuity bounds per cm of path, budgets and
/// the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryOptions {
    /// Largest change of φ1B and αB per cm of path (degrees per cm).
    pub angle_per_cm: f64,
    /// Largest change of ψB per cm of path (cm per cm).
    pub psi_per_cm: f64,
    /// Candidates drawn per search shell around the previous posture.
    pub samples_per_shell: usize,
    /// Seed of the local search.
    pub seed: u64,
}

impl Default for TrajectoryOptions {
    /// The bounds of `docs/model.md` (20° and 2 cm per cm of path), 400
    /// candidates per shell, seed 1.
    fn default() -> Self {
        TrajectoryOptions {
            angle_per_cm: 20.0,
            psi_per_cm: 2.0,
            samples_per_shell: 400,
            seed: 1,
        }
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

/// The points of a polyline at most `step` apart, ends included.
pub fn discretise(waypoints: &[Vector3<f64>], step: f64) -> Vec<Vector3<f64>> {
    let mut points = vec![waypoints[0]];
    for pair in waypoints.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let n = ((b - a).norm() / step).ceil().max(1.0) as usize;
        points.extend((1..=n).map(|k| a + (b - a) * (k as f64 / n as f64)));
    }
    points
}

/// The continuity bound of one step of a motion (`docs/model.md`,
/// "Trajectories at constant orientation"): the largest change of an angle
/// (rad) and of a length (cm) between consecutive postures. Distances
/// measured against it are max-norms with every coordinate divided by its
/// bound, so a step is continuous when its distance is at most 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuityBound {
    /// Largest change of φ1B, αB (and, between two branches' postures, of
    /// every revolute and hip angle) per step (rad).
    pub angle: f64,
    /// Largest change of ψB (and of ψA) per step (cm).
    pub psi: f64,
}

impl ContinuityBound {
    /// The bound of a step of `step` cm: `options.angle_per_cm · step` and
    /// `options.psi_per_cm · step` (10° and 1 cm for the default 0.5 cm).
    pub fn of_step(options: &TrajectoryOptions, step: f64) -> Self {
        ContinuityBound {
            angle: (options.angle_per_cm * step).to_radians(),
            psi: options.psi_per_cm * step,
        }
    }

    /// The bound of the default step ([`TrajectoryRequest::DEFAULT_STEP`])
    /// with the default options.
    pub fn default_step() -> Self {
        Self::of_step(
            &TrajectoryOptions::default(),
            TrajectoryRequest::DEFAULT_STEP,
        )
    }

    /// The scaled max-norm distance between two decisions over (φ1B, αB,
    /// ψB), the angles wrapped.
    pub fn decision_distance(&self, a: &Decision, b: &Decision) -> f64 {
        scaled_distance(a, b, self.angle, self.psi)
    }

    /// The scaled max-norm distance between two postures over every joint:
    /// φ1A, φ2A, θA, φ1B, φ2B, θB (wrapped) against the angle bound, ψA,
    /// ψB against the length bound. What a branch change must keep within
    /// 1: the two branches' postures at the same pose are then the same
    /// posture up to one step.
    pub fn posture_distance(&self, a: &Posture, b: &Posture) -> f64 {
        let angles = [
            a.phi1_a - b.phi1_a,
            a.phi2_a - b.phi2_a,
            a.theta_a - b.theta_a,
            a.phi1_b - b.phi1_b,
            a.phi2_b - b.phi2_b,
            a.theta_b - b.theta_b,
        ];
        let angle = angles
            .iter()
            .map(|d| wrap_angle(*d).abs())
            .fold(0.0, f64::max);
        let psi = (a.psi_a - b.psi_a).abs().max((a.psi_b - b.psi_b).abs());
        (angle / self.angle).max(psi / self.psi)
    }
}

/// Max-norm distance between decisions, each coordinate divided by its bound.
fn scaled_distance(a: &Decision, b: &Decision, angle: f64, psi: f64) -> f64 {
    let da = wrap_angle(a.phi1_b - b.phi1_b).abs() / angle;
    let dal = wrap_angle(a.alpha_b - b.alpha_b).abs() / angle;
    let dp = (a.psi_b - b.psi_b).abs() / psi;
    da.max(dal).max(dp)
}

/// The feasible decision nearest to `prev` within the bounds (angle rad, psi
/// cm) at the problem's pose: `prev` itself when feasible, else shells of
/// growing radius (1/64 … 1 of the bounds), then bisection towards `prev`.
pub(crate) fn nearest_feasible(
    problem: &NodeProblem,
    prev: &Decision,
    angle: f64,
    psi: f64,
    samples_per_shell: usize,
    rng: &mut SmallRng,
) -> Option<(Decision, Posture)> {
    nearest_accepted(problem, prev, angle, psi, samples_per_shell, rng, &|dv| {
        problem.evaluate(dv)
    })
}

/// [`nearest_feasible`] with another acceptance test (e.g. limits only).
fn nearest_accepted(
    problem: &NodeProblem,
    prev: &Decision,
    angle: f64,
    psi: f64,
    samples_per_shell: usize,
    rng: &mut SmallRng,
    accept: &dyn Fn(&Decision) -> Option<Posture>,
) -> Option<(Decision, Posture)> {
    let prev = problem.normalise(*prev);
    if let Some(q) = accept(&prev) {
        return Some((prev, q));
    }
    let mut best: Option<(f64, Decision, Posture)> = None;
    for shell in (0..=6).rev() {
        let r = 0.5f64.powi(shell);
        for _ in 0..samples_per_shell {
            let phi1_b = prev.phi1_b + rng.random_range(-r..=r) * angle;
            let alpha_b = problem
                .fixed_alpha_b()
                .unwrap_or_else(|| prev.alpha_b + rng.random_range(-r..=r) * angle);
            let window = Interval::new(prev.psi_b - r * psi, prev.psi_b + r * psi)
                .intersect(&problem.psi_b_interval(phi1_b, alpha_b));
            if window.is_empty() {
                continue;
            }
            let psi_b = window.draw(rng);
            let dv = Decision {
                phi1_b,
                psi_b,
                alpha_b,
            };
            if let Some(q) = accept(&dv) {
                let dist = scaled_distance(&dv, &prev, angle, psi);
                if best.as_ref().is_none_or(|b| dist < b.0) {
                    best = Some((dist, dv, q));
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    let (_, mut dv, mut q) = best?;
    // Bisection along the segment from the best sample (feasible, λ = 0)
    // towards `prev` (infeasible, λ = 1): the feasible set ends in between.
    let start = dv;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        let cand = Decision {
            phi1_b: start.phi1_b + mid * (prev.phi1_b - start.phi1_b),
            psi_b: start.psi_b + mid * (prev.psi_b - start.psi_b),
            alpha_b: start.alpha_b + mid * (prev.alpha_b - start.alpha_b),
        };
        match accept(&cand) {
            Some(cq) => {
                lo = mid;
                dv = cand;
                q = cq;
            }
            None => hi = mid,
        }
    }
    Some((dv, q))
}

/// Attempts the request's motion of foot B at the slice's orientation,
/// starting from the witness of the grid node nearest the start.
pub fn attempt(
    robot: &Robot,
    ws: &Workspace,
    request: &TrajectoryRequest,
    options: &TrajectoryOptions,
) -> Trajectory {
    let (branch, waypoints) = (request.branch, &request.waypoints);
    let points = discretise(waypoints, request.step);
    let angle = (options.angle_per_cm * request.step).to_radians();
    let psi = options.psi_per_cm * request.step;
    let mut rng = rng(options.seed, 0, Stream::Trajectory);
    let mut traj = Trajectory {
        branch,
        waypoints: waypoints.to_vec(),
        steps: Vec::with_capacity(points.len()),
        outcome: Outcome::Reached,
    };
    let Some(b) = ws.branch_index(branch) else {
        traj.outcome = Outcome::NoStart {
            reason: format!("{} is not a branch of this slice", branch.label()),
        };
        return traj;
    };
    let layer = request.layer.min(ws.slice.grid.layers - 1);
    let start_node = ws.slice.grid.nearest_in(&points[0], layer);
    let Some(witness) = ws.branches[b].witness(start_node) else {
        traj.outcome = Outcome::NoStart {
            reason: format!(
                "the grid node nearest the start ({:.1}, {:.1}, {:.1}) is not reachable on {}",
                points[0].x,
                points[0].y,
                points[0].z,
                branch.label()
            ),
        };
        return traj;
    };
    let mut prev = witness;
    let mut last_feasible = points[0];
    // At the orientation of the request's layer.
    let setup = BranchSetup::new(
        robot,
        ws.slice.layer_rotation(layer).matrix(),
        branch,
        &ws.structure,
    );
    for (k, &p) in points.iter().enumerate() {
        let pose = ws.slice.pose_in(&p, layer);
        let problem = setup.node(&p);
        // The start re-solves the witness; a larger search box is allowed there
        // (the witness belongs to the nearest node, up to half a cell away).
        let scale = if k == 0 { 4.0 } else { 1.0 };
        match nearest_feasible(
            &problem,
            &prev,
            angle * scale,
            psi * scale,
            options.samples_per_shell,
            &mut rng,
        ) {
            Some((dv, q)) => {
                let jump = if k == 0 {
                    0.0
                } else {
                    scaled_distance(&dv, &problem.normalise(prev), angle, psi)
                };
                traj.steps.push(Step {
                    position: p,
                    posture: Some(q),
                    decision: dv,
                    jump,
                    assessment: Some(assess_in(robot, &q, &ws.structure)),
                    feasible: true,
                });
                prev = dv;
                last_feasible = p;
            }
            None => {
                // Explain the block with the nearest posture that keeps the
                // limits (its colliding pair), else the previous decision
                // variables at this position (the limit they break).
                let limits_only = nearest_accepted(
                    &problem,
                    &prev,
                    angle * scale,
                    psi * scale,
                    options.samples_per_shell,
                    &mut rng,
                    &|dv| problem.evaluate_limits(dv),
                );
                let ik = InverseKinematics::new(robot, &pose).branch(branch);
                let prev_n = problem.normalise(prev);
                let mut notes = Vec::new();
                let (dv, solved) = match limits_only {
                    Some((dv, q)) => (dv, Ok(q)),
                    None => {
                        if let Ok(q) = ik.solve(&prev_n)
                            && let Some(r) = assess_in(robot, &q, &ws.structure).limit_reason()
                        {
                            notes.push(format!(
                                "within the continuity bounds no posture keeps the limits ({r})"
                            ));
                        }
                        match nearest_anywhere(&problem, &prev_n, angle, psi, &mut rng) {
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
                        let a = assess_in(robot, &q, &ws.structure);
                        let reason = blocked_reason(&a, &notes);
                        (Some(q), Some(a), reason)
                    }
                    Err(e) => (None, None, e.to_string()),
                };
                traj.steps.push(Step {
                    position: p,
                    posture,
                    decision: dv,
                    jump: f64::INFINITY,
                    assessment,
                    feasible: false,
                });
                traj.outcome = if k == 0 {
                    Outcome::NoStart { reason }
                } else {
                    Outcome::Blocked {
                        step: k,
                        reason,
                        last_feasible,
                    }
                };
                break;
            }
        }
    }
    traj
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
