//! Planning and executing a route: A* over the workspace's states, the
//! route followed step by step, the edge where the follower blocks closed
//! and the route planned again from where the robot is.

use std::collections::HashSet;

use super::execute::Executor;
use super::graph::{Goal, State, StateGraph};
use super::joint::{self, Aim};
use super::reasons::{NoPlan, no_route_reason, unreachable_reason};
use super::{
    Blocked, Plan, PlanOptions, PlanOutcome, PlanRequest, PlanStep, Target, layer_of, start_layer,
};
use crate::error::{Error, Result};
use crate::motion::ContinuityBound;
use crate::robot::Robot;
use crate::workspace::Workspace;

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
    let graph = StateGraph::new(ws, options);
    let (starts, goal) = match endpoints(ws, request, &graph) {
        Ok(ends) => ends,
        Err(reason) => {
            out.outcome = PlanOutcome::NoPath {
                reason: NoPlan::Unreachable(reason),
            };
            return Ok(out);
        }
    };
    let bound = ContinuityBound::of_step(&options.follower, request.step);
    let exec = Executor::new(
        robot,
        ws,
        bound,
        request.step,
        options.max_turn_deg,
        options.follower.samples_per_shell,
        options.follower.seed,
    )
    .with_joint(options.joint_iterations);
    let mut run = RouteRun {
        ws,
        request,
        options,
        graph,
        exec,
        out,
        starts,
        goal,
        at: None,
    };
    while run.attempt() == Next::Again {}
    Ok(run.out)
}

/// The open start states (on the requested branch, at the start's
/// nearest node) and the goal (the open states at the goal's nearest node
/// of its layers); `Err` with the reason when either has none.
fn endpoints(
    ws: &Workspace,
    request: &PlanRequest,
    graph: &StateGraph,
) -> std::result::Result<(Vec<State>, Goal), String> {
    let grid = &ws.slice.grid;
    let (start_k, _) = start_layer(ws, request);
    let start_node = grid.nearest_in(&request.from.position, start_k);
    let starts: Vec<State> = (0..ws.branches.len())
        .filter(|&b| request.branch.is_none_or(|r| ws.branches[b].branch == r))
        .map(|b| graph.state(b, start_node))
        .filter(|&s| graph.is_open(s))
        .collect();
    if starts.is_empty() {
        return Err(unreachable_reason(ws, "start", start_node, request.branch));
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
        return Err(unreachable_reason(ws, "goal", i, None));
    }
    Ok((starts, goal))
}

/// Whether [`plan`] tries again (a new route from where the robot is).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Next {
    Again,
    Done,
}

/// One plan in progress: the graph with the edges closed so far, the
/// follower, the plan so far and the robot's state (where it is in the
/// graph and its last step).
struct RouteRun<'a> {
    ws: &'a Workspace,
    request: &'a PlanRequest,
    options: &'a PlanOptions,
    graph: StateGraph<'a>,
    exec: Executor<'a>,
    out: Plan,
    starts: Vec<State>,
    goal: Goal,
    at: Option<(State, PlanStep)>,
}

impl RouteRun<'_> {
    /// A route from the robot's state (or the starts) to the goal,
    /// followed; its end reached or the block recorded.
    fn attempt(&mut self) -> Next {
        let from: Vec<State> = match &self.at {
            Some((s, _)) => vec![*s],
            None => self.starts.clone(),
        };
        let Some((route, _)) = self.graph.shortest(&from, &self.goal, true) else {
            return self.no_route();
        };
        self.out.route = route.iter().map(|&s| self.graph.split(s)).collect();
        if self.at.is_none() && !self.start_on(route[0]) {
            return match self.out.outcome {
                PlanOutcome::Found => Next::Again,
                _ => Next::Done,
            };
        }
        let followed = follow(
            &mut self.exec,
            &self.graph,
            &route,
            &mut self.at,
            &mut self.out.steps,
        );
        match followed {
            Ok(()) => self.reach_goal(&route),
            Err((u, v, blocked)) => self.blocked_on(u, v, blocked),
        }
    }

    /// Records a block and counts a replan; true while replans are left.
    fn block(&mut self, blocked: Blocked) -> bool {
        self.out.blocks.push(Blocked {
            after_steps: self.out.steps.len(),
            ..blocked
        });
        self.out.replans += 1;
        self.out.replans <= self.options.max_replans
    }

    /// The last block's reason, for a person.
    fn last_block(&self) -> &str {
        self.out.blocks.last().map_or("", |b| b.reason.as_str())
    }

    /// [`last_connection`] from where the robot is: true when it reaches
    /// the goal.
    fn last_connection(&mut self) -> bool {
        last_connection(
            &mut self.exec,
            self.at.as_ref(),
            self.request,
            &mut self.out,
        )
    }

    /// No route left where the robot is: one last connection in the joint
    /// space, else why not.
    fn no_route(&mut self) -> Next {
        if self.last_connection() {
            return Next::Done;
        }
        let reason = if self.out.replans == 0 {
            NoPlan::NoRoute(no_route_reason(
                self.ws,
                &self.graph,
                &self.starts,
                &self.goal,
            ))
        } else {
            NoPlan::Blocked {
                iterations: self.options.joint_iterations,
                replans: self.out.replans,
                last: self.last_block().to_string(),
            }
        };
        self.out.outcome = PlanOutcome::NoPath { reason };
        Next::Done
    }

    /// The start posture on the route's first state `s0` (its branch);
    /// false when there is none: `s0` is dropped from the starts, and the
    /// plan fails when no start or replan is left.
    fn start_on(&mut self, s0: State) -> bool {
        let (b, i) = self.graph.split(s0);
        let witness = self.ws.branches[b]
            .witness(i)
            .expect("open states have witnesses");
        let (_, gamma) = start_layer(self.ws, self.request);
        let branch = self.ws.branches[b].branch;
        match self
            .exec
            .start(self.request.from.position, gamma, branch, &witness)
        {
            Ok(step) => {
                self.out.steps.push(step.clone());
                self.at = Some((s0, step));
                true
            }
            Err(blocked) => {
                self.starts.retain(|&s| s != s0);
                if !self.block(blocked) || self.starts.is_empty() {
                    self.out.outcome = PlanOutcome::NoPath {
                        reason: NoPlan::NoStartPosture {
                            last: self.last_block().to_string(),
                        },
                    };
                }
                false
            }
        }
    }

    /// The follower's posture cannot enter `v` from `u`: close the edge,
    /// and `v` itself unless it is a goal (the posture family the robot is
    /// on does not continue there; going round it costs fewer replans than
    /// trying its every edge).
    fn blocked_on(&mut self, u: State, v: State, blocked: Blocked) -> Next {
        self.graph.remove_edge(u, v);
        if self.options.close_blocked_nodes && !self.goal.states.contains(&v) {
            self.graph.close_state(v);
        }
        if self.block(blocked) {
            return Next::Again;
        }
        if self.last_connection() {
            return Next::Done;
        }
        self.out.outcome = PlanOutcome::NoPath {
            reason: NoPlan::Budget {
                iterations: self.options.joint_iterations,
                max_replans: self.options.max_replans,
                last: self.last_block().to_string(),
            },
        };
        Next::Done
    }

    /// At the goal node: the last step to the exact goal pose, or the last
    /// edge into it closed to approach another way.
    fn reach_goal(&mut self, route: &[State]) -> Next {
        let (s, last) = self.at.clone().expect("the robot has started");
        let (_, i) = self.graph.split(s);
        let grid = &self.ws.slice.grid;
        let goal_gamma = self
            .request
            .to
            .gamma_deg
            .unwrap_or_else(|| self.ws.slice.gamma_deg(grid.layer(i)));
        let moved = self
            .exec
            .move_to(&last, self.request.to.position, goal_gamma)
            .or_else(|why| connect_to_pose(&mut self.exec, &last, &self.request.to, 1, why));
        let blocked = match moved {
            Ok(steps) => {
                self.out.steps.extend(steps);
                return Next::Done;
            }
            Err(blocked) => blocked,
        };
        let prev = route.len().checked_sub(2).map(|k| route[k]);
        let replans_left = self.block(blocked);
        match prev {
            Some(p) if replans_left => {
                self.graph.remove_edge(p, s);
                Next::Again
            }
            _ => {
                self.out.outcome = PlanOutcome::NoPath {
                    reason: NoPlan::ExactGoal {
                        last: self.last_block().to_string(),
                    },
                };
                Next::Done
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
            None => move_or_recover(exec, graph, u, &last, j)
                .or_else(|why| connect_to_node(exec, graph, &last, v, why)),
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

/// Once the grid has no route left where the robot is (or the replans are
/// used up): one connection in the joint space straight to the goal, with
/// [`FINAL_SCALE`] × the budget. Appends its steps and returns true when
/// it reaches the goal; else records its block.
fn last_connection(
    exec: &mut Executor,
    at: Option<&(State, PlanStep)>,
    request: &PlanRequest,
    out: &mut Plan,
) -> bool {
    let Some((_, last)) = at else {
        return false;
    };
    let why = out.blocks.last().cloned().unwrap_or_else(|| Blocked {
        reason: "no grid route from where the robot is".into(),
        position: last.position,
        after_steps: out.steps.len(),
    });
    match connect_to_pose(exec, last, &request.to, FINAL_SCALE, why) {
        Ok(steps) => {
            out.steps.extend(steps);
            true
        }
        Err(b) => {
            out.blocks.push(Blocked {
                after_steps: out.steps.len(),
                ..b
            });
            false
        }
    }
}

/// The budget of the last connection, straight to the goal once the grid
/// has no route left, in connections' budgets.
const FINAL_SCALE: usize = 4;

/// Where the follower blocks on the edge to `v` on one branch: a
/// connection in the joint space (on the slice, turning within the stack)
/// to `v`'s node (its witness and other feasible decisions there); `why`
/// when there is none.
fn connect_to_node(
    exec: &mut Executor,
    graph: &StateGraph,
    last: &PlanStep,
    v: State,
    why: Blocked,
) -> std::result::Result<Vec<PlanStep>, Blocked> {
    let ws = graph.ws;
    let grid = &ws.slice.grid;
    let (bv, j) = graph.split(v);
    let to = ws.branches[bv].branch;
    if !joint::reaches_branch(ws, last.branch, to) {
        return Err(why);
    }
    let aim = Aim {
        position: grid.position(j),
        gamma_deg: ws.slice.gamma_deg(grid.layer(j)),
        decisions: ws.branches[bv].witness(j).into_iter().collect(),
        draw: true,
        sigma2: Some(to.sigma2()),
    };
    exec.connect(last, &[aim], 1, why)
}

/// A connection in the joint space from `last` to the exact pose of
/// `target` (at `last`'s γ when the target names none); `why` when there
/// is none.
fn connect_to_pose(
    exec: &mut Executor,
    last: &PlanStep,
    target: &Target,
    scale: usize,
    why: Blocked,
) -> std::result::Result<Vec<PlanStep>, Blocked> {
    let aim = Aim {
        position: target.position,
        gamma_deg: target.gamma_deg.unwrap_or(last.gamma_deg),
        decisions: Vec::new(),
        draw: true,
        sigma2: None,
    };
    exec.connect(last, &[aim], scale, why)
}
