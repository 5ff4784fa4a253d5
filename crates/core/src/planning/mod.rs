//! Motion planning around barriers (the paper's future work; `docs/model.md`,
//! "Stacks and branch changes", and `docs/planning.md`).
//!
//! [`plan`] searches the graph of (node, layer, branch) states of a computed
//! [`Workspace`] — a slice or an orientation stack — by A* (`planning::graph`), then
//! *executes* the route with the trajectory follower's continuity rule
//! extended to orientation steps and branch changes (`execute.rs`): every
//! step of a found plan is a valid posture (limits, no interference, the
//! structure when the scene has one) within the continuity bound of the
//! previous one. Where the follower blocks on an edge the graph thought
//! open, the edge is removed and the route planned again from where the
//! robot is, at most [`PlanOptions::max_replans`] times.

mod execute;
mod graph;
mod joint;
mod poses;
mod reasons;
mod report;
mod route;
mod step;

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::kinematics::Branch;
use crate::motion::FollowerOptions;
use crate::robot::Robot;
use crate::trajectory::TrajectoryRequest;
use crate::workspace::Workspace;
pub(crate) use poses::plan_from;
pub use poses::{PosePlan, PosePlanOptions, plan_poses};
pub use reasons::NoPlan;
pub use report::{PlanReport, Segment, StepRecord, StraightLine, plan_timeline, segments};
pub use route::plan;
pub use step::{Blocked, PlanStep, Planner, StepKind};

/// A pose of foot B to plan from or to: a position in {A} (cm) and, in an
/// orientation stack, γ (degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Position of foot B in {A} (cm).
    pub position: Vector3<f64>,
    /// γ of the orientation (degrees); `None`: at the start, the layer
    /// nearest γ = 0 (the scene's R_0); at the goal, any layer.
    pub gamma_deg: Option<f64>,
}

/// What to plan: from a start to a goal, optionally on a given start branch.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// Where foot B starts.
    pub from: Target,
    /// Where foot B should go.
    pub to: Target,
    /// The start branch; `None`: any branch the start node is reachable on.
    /// The goal's branch is free.
    pub branch: Option<Branch>,
    /// Largest step of foot B (cm); the continuity bound scales with it.
    pub step: f64,
}

/// How plans are searched and executed. The defaults are stated in
/// `docs/planning.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlanOptions {
    /// The cost of turning foot B by one degree of γ, in cm of travel.
    pub gamma_cost_per_deg: f64,
    /// Clearance margin m: nodes closer than m steps to a boundary or
    /// barrier node of their branch cost more to enter (0: no clearance
    /// term).
    pub clearance_nodes: usize,
    /// Extra cost factor of entering a boundary or barrier node (falling
    /// linearly to 0 at m steps from one).
    pub clearance_weight: f64,
    /// The cost of a branch change (cm).
    pub branch_change_cost: f64,
    /// Largest change of γ per step (degrees).
    pub max_turn_deg: f64,
    /// Replans allowed after the follower blocks on an edge.
    pub max_replans: usize,
    /// Where the follower blocks on an edge u → v, close v to every edge
    /// (unless it is a goal), not only u → v.
    pub close_blocked_nodes: bool,
    /// The follower's continuity rule and search.
    pub follower: FollowerOptions,
    /// Iterations of RRT-Connect on the slice's IK manifold each time the
    /// follower blocks on an edge (4× for the last connection to the goal
    /// once the grid has no route left); 0: no joint-space planning, the
    /// edge is closed and the route planned again.
    pub joint_iterations: usize,
}

impl PlanOptions {
    /// Checks the costs and the turn step: finite, ≥ 0 (the turn per step
    /// > 0); the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let costs = [
            (
                "gamma_cost_per_deg",
                self.gamma_cost_per_deg,
                "a cost ≥ 0 in cm per degree",
            ),
            (
                "clearance_weight",
                self.clearance_weight,
                "a cost factor ≥ 0",
            ),
            (
                "branch_change_cost",
                self.branch_change_cost,
                "a cost ≥ 0 in cm",
            ),
        ];
        for (field, v, what) in costs {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(field, format!("{v}: {what}")));
            }
        }
        let turn = self.max_turn_deg;
        if !(turn.is_finite() && turn > 0.0) {
            return Err(Error::invalid(
                "max_turn_deg",
                format!("{turn}: a positive angle in degrees"),
            ));
        }
        Ok(())
    }
}

impl Default for PlanOptions {
    /// 0.25 cm per degree of γ (a half turn costs as much as 45 cm of
    /// travel), a clearance margin of 2 nodes with weight 2 (a boundary
    /// node costs 3× to enter), 1 cm per branch change, 1° of γ per step,
    /// 200 replans, the follower's default bounds, 1500 iterations per
    /// joint-space connection.
    fn default() -> Self {
        PlanOptions {
            gamma_cost_per_deg: 0.25,
            clearance_nodes: 2,
            clearance_weight: 2.0,
            branch_change_cost: 1.0,
            max_turn_deg: 1.0,
            max_replans: 200,
            close_blocked_nodes: true,
            follower: FollowerOptions::default(),
            joint_iterations: 1500,
        }
    }
}

/// How a plan ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlanOutcome {
    /// Foot B reached the goal; every step is valid and continuous.
    Found,
    /// No plan: why, in words a user can act on (`to_string()`).
    NoPath {
        /// The reason.
        reason: NoPlan,
    },
}

/// A planned and executed motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// How it ended.
    pub outcome: PlanOutcome,
    /// The executed steps, the start first (empty without a start).
    pub steps: Vec<PlanStep>,
    /// The last route planned, as (branch index, node) pairs.
    pub route: Vec<(usize, usize)>,
    /// How often the follower blocked on an edge and the route was planned
    /// again.
    pub replans: usize,
    /// The blocks behind the replans, in order.
    pub blocks: Vec<Blocked>,
}

impl Plan {
    /// Whether foot B reached the goal.
    pub fn is_found(&self) -> bool {
        self.outcome == PlanOutcome::Found
    }

    /// Distance travelled by foot B (cm).
    pub fn length_cm(&self) -> f64 {
        self.steps
            .windows(2)
            .map(|w| (w[1].position - w[0].position).norm())
            .sum()
    }

    /// Total turn of foot B: the sum of the rotation angles between
    /// consecutive orientations (degrees; Σ|Δγ| in a stack).
    pub fn rotation_deg(&self) -> f64 {
        self.steps
            .windows(2)
            .map(|w| {
                w[0].rotation
                    .rotation_to(&w[1].rotation)
                    .angle()
                    .to_degrees()
            })
            .sum()
    }

    /// Branch changes executed.
    pub fn branch_changes(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.kind == StepKind::BranchChange)
            .count()
    }

    /// One or two lines for a terminal.
    pub fn describe(&self) -> String {
        match &self.outcome {
            PlanOutcome::Found => format!(
                "plan: found, {} steps, {:.1} cm, {:.1}° of turn, {} branch change(s), {} replan(s)",
                self.steps.len(),
                self.length_cm(),
                self.rotation_deg(),
                self.branch_changes(),
                self.replans
            ),
            PlanOutcome::NoPath { reason } => format!("plan: no path: {reason}"),
        }
    }
}

impl PlanRequest {
    /// A validated request: finite positions and γ, γ only on a stack and
    /// within its sweep, a positive step. `prefix` goes before the field
    /// names (`"--"` for options: `--from`, `--to`, `--step`).
    pub fn new(
        ws: &Workspace,
        from: Target,
        to: Target,
        branch: Option<Branch>,
        step: f64,
        prefix: &str,
    ) -> Result<Self> {
        for (name, t) in [("from", &from), ("to", &to)] {
            if t.position.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    format!("{prefix}{name}"),
                    "the position must be finite",
                ));
            }
            if let Some(g) = t.gamma_deg {
                check_gamma(ws, g, &format!("{prefix}{name}"))?;
            }
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::invalid(
                format!("{prefix}step"),
                format!("{step} cm must be a positive length"),
            ));
        }
        Ok(PlanRequest {
            from,
            to,
            branch,
            step,
        })
    }
}

/// How close (matrix entries, cm) a pose must be to a slice's orientation
/// and plane to lie on it.
const ON_SLICE_TOLERANCE: f64 = 1e-6;

/// The target of `slice` at foot B's pose (position in {A}, cm; rotation
/// ᴬR_B) when the slice holds it: the position in the grid's box (its
/// fixed coordinates within 1e-6 cm), the rotation the slice's own, or a
/// layer's of its stack (then γ is that layer's). `None` when no slice
/// layer holds the pose: plan it in the joint space ([`plan_poses`]).
pub fn target_on(
    slice: &crate::workspace::Slice,
    position: &Vector3<f64>,
    rotation: &nalgebra::Rotation3<f64>,
) -> Option<Target> {
    let inside = slice.grid.axes.iter().enumerate().all(|(k, a)| {
        position[k] >= a.min - ON_SLICE_TOLERANCE && position[k] <= a.max + ON_SLICE_TOLERANCE
    });
    if !inside {
        return None;
    }
    let same = |r: &nalgebra::Rotation3<f64>| {
        (r.matrix() - rotation.matrix()).abs().max() <= ON_SLICE_TOLERANCE
    };
    let gamma_deg = match &slice.sweep {
        None => same(&slice.rotation).then_some(None)?,
        Some(_) => {
            let k = (0..slice.grid.layers).find(|&k| same(&slice.layer_rotation(k)))?;
            Some(slice.gamma_deg(k))
        }
    };
    Some(Target {
        position: *position,
        gamma_deg,
    })
}

/// Checks that γ (degrees) names an orientation of `ws`'s stack.
fn check_gamma(ws: &Workspace, g: f64, field: &str) -> Result<()> {
    let Some(sw) = &ws.slice.sweep else {
        return Err(Error::invalid(
            field,
            format!("@{g}: γ needs an orientation stack (a scene with [orientation.sweep])"),
        ));
    };
    let half = 0.5 * sw.step_deg();
    if !g.is_finite() || (!sw.wraps() && (g < sw.from_deg - half || g > sw.to_deg + half)) {
        return Err(Error::invalid(
            field,
            format!(
                "@{g}: outside the sweep, γ ∈ [{}°, {}°]",
                sw.from_deg, sw.to_deg
            ),
        ));
    }
    Ok(())
}

/// The layer of a target: its γ's nearest, else the layer nearest γ = 0.
fn layer_of(ws: &Workspace, gamma_deg: Option<f64>) -> usize {
    ws.slice
        .sweep
        .as_ref()
        .map_or(0, |sw| sw.nearest_layer(gamma_deg.unwrap_or(0.0)))
}

/// The layer the start is in, and its exact γ.
pub(crate) fn start_layer(ws: &Workspace, request: &PlanRequest) -> (usize, f64) {
    let k = layer_of(ws, request.from.gamma_deg);
    (
        k,
        request
            .from
            .gamma_deg
            .unwrap_or_else(|| ws.slice.gamma_deg(k)),
    )
}

/// The straight-line attempt the plan is compared with: from the start to
/// the goal at the start's orientation, on `branch`.
pub(crate) fn straight_line(
    ws: &Workspace,
    request: &PlanRequest,
    branch: Branch,
) -> TrajectoryRequest {
    TrajectoryRequest {
        waypoints: vec![request.from.position, request.to.position],
        branch,
        step: request.step,
        layer: start_layer(ws, request).0,
    }
}

/// Plans `request` ([`plan`]) and attempts the straight line it is compared
/// with (`straight_line`), on the plan's start branch, else the requested
/// one, else the first branch reaching the start's grid node; the follower
/// of `options` for both.
pub fn plan_and_straight_line(
    robot: &Robot,
    ws: &Workspace,
    request: &PlanRequest,
    options: &PlanOptions,
) -> Result<(Plan, crate::trajectory::Trajectory)> {
    let plan = plan(robot, ws, request, options)?;
    let branch = plan
        .steps
        .first()
        .map(|s| s.branch)
        .or(request.branch)
        .unwrap_or_else(|| {
            let (k, _) = start_layer(ws, request);
            let i = ws.slice.grid.nearest_in(&request.from.position, k);
            ws.branches
                .iter()
                .find(|b| b.reachable.contains(i))
                .unwrap_or(&ws.branches[0])
                .branch
        });
    let line = straight_line(ws, request, branch);
    let straight = crate::trajectory::attempt(robot, ws, &line, &options.follower);
    Ok((plan, straight))
}
