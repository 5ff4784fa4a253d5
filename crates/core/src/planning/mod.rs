//! Motion planning around barriers (the paper's future work; `docs/model.md`,
//! "Stacks and branch changes", and `docs/planning.md`).
//!
//! [`plan`] searches the graph of (node, layer, branch) states of a computed
//! [`Workspace`] — a slice or an orientation stack — by A* (`planning::graph`), then
//! *executes* the route with the trajectory follower's continuity rule
//! extended to orientation steps and branch changes ([`execute`]): every
//! step of a found plan is a valid posture (limits, no interference, the
//! structure when the scene has one) within the continuity bound of the
//! previous one. Where the follower blocks on an edge the graph thought
//! open, the edge is removed and the route planned again from where the
//! robot is, at most [`PlanOptions::max_replans`] times.

pub mod execute;
mod graph;
mod reasons;
mod report;

use std::collections::HashSet;

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::kinematics::Branch;
use crate::motion::{ContinuityBound, FollowerOptions};
use crate::robot::Robot;
use crate::trajectory::TrajectoryRequest;
use crate::workspace::Workspace;
use execute::Executor;
pub use execute::{Blocked, PlanStep, StepKind};
use graph::{Goal, State, StateGraph};
use reasons::{no_route_reason, unreachable_reason};
pub use report::{PlanReport, StepRecord, StraightLine};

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
    /// 200 replans, the follower's default bounds.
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
        }
    }
}

/// How a plan ended.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanOutcome {
    /// Foot B reached the goal; every step is valid and continuous.
    Found,
    /// No plan: why, in words a user can act on.
    NoPath {
        /// The reason.
        reason: String,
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

    /// Total turn of foot B, Σ|Δγ| (degrees; a step turns by at most a
    /// few degrees, so a difference past 180° is a step across ±180°).
    pub fn rotation_deg(&self) -> f64 {
        self.steps
            .windows(2)
            .map(|w| ((w[1].gamma_deg - w[0].gamma_deg + 180.0).rem_euclid(360.0) - 180.0).abs())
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

/// Checks that γ (degrees) names an orientation of `ws`'s stack.
fn check_gamma(ws: &Workspace, g: f64, field: &str) -> Result<()> {
    let Some(sw) = &ws.slice.sweep else {
        return Err(Error::invalid(
            field,
            format!(
                "@{g}: γ needs an orientation stack (a scene with [orientation.sweep], or --sweep)"
            ),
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
pub fn start_layer(ws: &Workspace, request: &PlanRequest) -> (usize, f64) {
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
pub fn straight_line(ws: &Workspace, request: &PlanRequest, branch: Branch) -> TrajectoryRequest {
    TrajectoryRequest {
        waypoints: vec![request.from.position, request.to.position],
        branch,
        step: request.step,
        layer: start_layer(ws, request).0,
    }
}

/// Plans and executes the motion of `request` over `ws` (see the module
/// docs). The outcome explains a missing plan; the result is an error
/// only when the request does not fit the workspace.
pub fn plan(
    robot: &Robot,
    ws: &Workspace,
    request: &PlanRequest,
    options: &PlanOptions,
) -> Result<Plan> {
    options.validate()?;
    let grid = &ws.slice.grid;
    let mut out = Plan {
        outcome: PlanOutcome::Found,
        steps: Vec::new(),
        route: Vec::new(),
        replans: 0,
        blocks: Vec::new(),
    };
    if let Some(b) = request.branch
        && ws.branch_index(b).is_none()
    {
        return Err(Error::invalid(
            "branch",
            format!("{} is not a branch of this slice", b.label()),
        ));
    }
    let (start_k, start_gamma) = start_layer(ws, request);
    let start_node = grid.nearest_in(&request.from.position, start_k);
    let mut graph = StateGraph::new(ws, options);
    let mut starts: Vec<State> = (0..ws.branches.len())
        .filter(|&b| request.branch.is_none_or(|r| ws.branches[b].branch == r))
        .map(|b| graph.state(b, start_node))
        .filter(|&s| graph.is_open(s))
        .collect();
    if starts.is_empty() {
        out.outcome = PlanOutcome::NoPath {
            reason: unreachable_reason(ws, "start", start_node, request.branch),
        };
        return Ok(out);
    }
    let goal_layers: Vec<usize> = match request.to.gamma_deg {
        Some(g) => vec![layer_of(ws, Some(g))],
        None => (0..grid.layers).collect(),
    };
    let goal = Goal {
        states: goal_layers
            .iter()
            .flat_map(|&k| {
                let i = grid.nearest_in(&request.to.position, k);
                (0..ws.branches.len()).map(move |b| (b, i))
            })
            .map(|(b, i)| graph.state(b, i))
            .filter(|&s| graph.is_open(s))
            .collect::<HashSet<_>>(),
        position: request.to.position,
        gamma_deg: request.to.gamma_deg,
    };
    if goal.states.is_empty() {
        let i = grid.nearest_in(&request.to.position, goal_layers[0]);
        out.outcome = PlanOutcome::NoPath {
            reason: unreachable_reason(ws, "goal", i, None),
        };
        return Ok(out);
    }
    let bound = ContinuityBound::of_step(&options.follower, request.step);
    let mut exec = Executor::new(
        robot,
        ws,
        bound,
        request.step,
        options.max_turn_deg,
        options.follower.samples_per_shell,
        options.follower.seed,
    );
    // The robot's state: where it is in the graph and its last step.
    let mut at: Option<(State, PlanStep)> = None;
    loop {
        let from: Vec<State> = match &at {
            Some((s, _)) => vec![*s],
            None => starts.clone(),
        };
        let Some((route, _)) = graph.shortest(&from, &goal, true) else {
            out.outcome = PlanOutcome::NoPath {
                reason: if out.replans == 0 {
                    no_route_reason(ws, &graph, &starts, &goal)
                } else {
                    format!(
                        "the follower blocked on every route tried ({} replans); last block: {}",
                        out.replans,
                        out.blocks.last().map_or("", |b| b.reason.as_str())
                    )
                },
            };
            return Ok(out);
        };
        out.route = route.iter().map(|&s| graph.split(s)).collect();
        // The start posture, on the route's first branch.
        if at.is_none() {
            let s0 = route[0];
            let (b, i) = graph.split(s0);
            let witness = ws.branches[b]
                .witness(i)
                .expect("open states have witnesses");
            let start = Target {
                position: request.from.position,
                gamma_deg: Some(start_gamma),
            };
            match exec.start(start.position, start_gamma, ws.branches[b].branch, &witness) {
                Ok(step) => {
                    out.steps.push(step.clone());
                    at = Some((s0, step));
                }
                Err(blocked) => {
                    starts.retain(|&s| s != s0);
                    out.blocks.push(Blocked {
                        after_steps: out.steps.len(),
                        ..blocked
                    });
                    out.replans += 1;
                    if starts.is_empty() || out.replans > options.max_replans {
                        out.outcome = PlanOutcome::NoPath {
                            reason: format!(
                                "no feasible start posture: {}",
                                out.blocks.last().map_or("", |b| b.reason.as_str())
                            ),
                        };
                        return Ok(out);
                    }
                    continue;
                }
            }
        }
        match follow(&mut exec, &graph, &route, &mut at, &mut out.steps) {
            Ok(()) => {}
            Err((u, v, blocked)) => {
                // The follower's posture cannot enter v from u: close the
                // edge, and v itself unless it is a goal (the posture
                // family the robot is on does not continue there; going
                // round it costs fewer replans than trying its every edge).
                graph.remove_edge(u, v);
                if options.close_blocked_nodes && !goal.states.contains(&v) {
                    graph.close_state(v);
                }
                out.blocks.push(Blocked {
                    after_steps: out.steps.len(),
                    ..blocked
                });
                out.replans += 1;
                if out.replans > options.max_replans {
                    out.outcome = PlanOutcome::NoPath {
                        reason: format!(
                            "the follower blocked on every route tried ({} replans, the limit); last block: {}",
                            options.max_replans,
                            out.blocks.last().map_or("", |b| b.reason.as_str())
                        ),
                    };
                    return Ok(out);
                }
                continue;
            }
        }
        // At the goal node: the last step to the exact goal pose.
        let (s, last) = at.clone().expect("the robot has started");
        let (_, i) = graph.split(s);
        let goal_gamma = request
            .to
            .gamma_deg
            .unwrap_or_else(|| ws.slice.gamma_deg(grid.layer(i)));
        match exec.move_to(&last, request.to.position, goal_gamma) {
            Ok(steps) => {
                out.steps.extend(steps);
                return Ok(out);
            }
            Err(blocked) => {
                // Approach the goal another way: close the last edge in.
                let prev = route.len().checked_sub(2).map(|k| route[k]);
                out.blocks.push(Blocked {
                    after_steps: out.steps.len(),
                    ..blocked
                });
                out.replans += 1;
                match prev {
                    Some(p) if out.replans <= options.max_replans => {
                        graph.remove_edge(p, s);
                    }
                    _ => {
                        out.outcome = PlanOutcome::NoPath {
                            reason: format!(
                                "the follower cannot reach the exact goal from its grid node: {}",
                                out.blocks.last().map_or("", |b| b.reason.as_str())
                            ),
                        };
                        return Ok(out);
                    }
                }
            }
        }
    }
}

/// Executes `route` from the robot's state `at` (a state on the route),
/// appending the steps; on a block, the edge and why.
fn follow(
    exec: &mut Executor,
    graph: &StateGraph,
    route: &[State],
    at: &mut Option<(State, PlanStep)>,
    steps: &mut Vec<PlanStep>,
) -> std::result::Result<(), (State, State, Blocked)> {
    let ws = graph.ws;
    let grid = &ws.slice.grid;
    let (s, _) = at.as_ref().expect("started");
    let first = route.iter().position(|r| r == s).unwrap_or(0);
    for pair in route[first..].windows(2) {
        let (u, v) = (pair[0], pair[1]);
        let (_, last) = at.as_ref().expect("started");
        let last = last.clone();
        let (bv, j) = graph.split(v);
        let result = match graph.change_between(u, v) {
            Some(k) => {
                let c = &ws.branch_changes[k];
                let node_gamma = ws.slice.gamma_deg(grid.layer(c.node));
                // Reach the node's pose first (the start may be off-node).
                let mut pre = Vec::new();
                let from = if (last.position - grid.position(c.node)).norm() > 1e-9
                    || ws.slice.gamma_change(last.gamma_deg, node_gamma).abs() > 1e-9
                {
                    match exec.move_to(&last, grid.position(c.node), node_gamma) {
                        Ok(s) => {
                            pre = s;
                            pre.last().cloned().unwrap_or(last)
                        }
                        Err(b) => return Err((u, v, b)),
                    }
                } else {
                    last
                };
                exec.change(&from, c, ws.branches[bv].branch).map(|mut s| {
                    pre.append(&mut s);
                    pre
                })
            }
            None => move_or_recover(exec, graph, u, &last, j),
        };
        match result {
            Ok(new) => {
                let end = new.last().cloned().expect("an edge has steps");
                steps.extend(new);
                *at = Some((v, end));
            }
            Err(b) => return Err((u, v, b)),
        }
    }
    Ok(())
}

/// A move from the robot's step `last` (at state `u`) to node `j`; where
/// the follower blocks and the robot stands on `u`'s node, a self-motion to
/// `u`'s witness (a posture the grid found there, which its neighbours'
/// witnesses continue) and the move again.
fn move_or_recover(
    exec: &mut Executor,
    graph: &StateGraph,
    u: State,
    last: &PlanStep,
    j: usize,
) -> std::result::Result<Vec<PlanStep>, Blocked> {
    let ws = graph.ws;
    let grid = &ws.slice.grid;
    let (pj, gj) = (grid.position(j), ws.slice.gamma_deg(grid.layer(j)));
    let first = match exec.move_to(last, pj, gj) {
        Ok(steps) => return Ok(steps),
        Err(b) => b,
    };
    let (b, i) = graph.split(u);
    let on_node = (last.position - grid.position(i)).norm() < 1e-9
        && ws
            .slice
            .gamma_change(last.gamma_deg, ws.slice.gamma_deg(grid.layer(i)))
            .abs()
            < 1e-9;
    let Some(witness) = ws.branches[b].witness(i).filter(|_| on_node) else {
        return Err(first);
    };
    let mut steps = exec.self_motion(last, witness).map_err(|_| first.clone())?;
    let from = steps.last().cloned().unwrap_or_else(|| last.clone());
    steps.extend(exec.move_to(&from, pj, gj).map_err(|_| first)?);
    Ok(steps)
}

/// Plans `request` ([`plan`]) and attempts the straight line it is compared
/// with ([`straight_line`]), on the plan's start branch, else the requested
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
