//! Why there is no plan, in words a user can act on: which branches and
//! components hold the start and the goal, and what the branch changes
//! offer.

use std::collections::HashSet;

use super::graph::{Goal, State, StateGraph};
use crate::kinematics::Branch;
use crate::workspace::Workspace;

/// Why the start or goal node is not a state of the graph.
pub(super) fn unreachable_reason(
    ws: &Workspace,
    what: &str,
    i: usize,
    branch: Option<Branch>,
) -> String {
    let p = ws.slice.grid.position(i);
    let k = ws.slice.grid.layer(i);
    let at = if ws.slice.sweep.is_some() {
        format!(", γ = {}°", ws.slice.gamma_deg(k))
    } else {
        String::new()
    };
    let reached: Vec<String> = ws
        .branches
        .iter()
        .filter(|b| b.reachable.contains(i))
        .map(|b| b.branch.label())
        .collect();
    match branch {
        Some(b) if !reached.is_empty() => format!(
            "the {what}'s grid node ({:.1}, {:.1}, {:.1}) cm{at} is not reachable on {}, only on {}: choose one of those branches",
            p.x,
            p.y,
            p.z,
            b.label(),
            reached.join(", ")
        ),
        _ => format!(
            "the {what}'s grid node ({:.1}, {:.1}, {:.1}) cm{at} is not reachable on any branch",
            p.x, p.y, p.z
        ),
    }
}

/// A branch's component as words: `component 1 of sigma2=+1 (23779 nodes)`.
fn component_words(ws: &Workspace, b: usize, i: usize) -> String {
    let bw = &ws.branches[b];
    match bw.component(i) {
        Some(c) => format!(
            "component {c} of {} ({} nodes)",
            bw.branch.label(),
            bw.component_sizes[c as usize - 1]
        ),
        None => format!("no component of {} (unreachable)", bw.branch.label()),
    }
}

/// Why no route joins the start to the goal (before any replan): the
/// components involved and what the branch changes offer.
pub(super) fn no_route_reason(
    ws: &Workspace,
    graph: &StateGraph,
    starts: &[State],
    goal: &Goal,
) -> String {
    // Each (branch, component) once, with the layers it is met on.
    let words = |states: &[State]| -> Vec<String> {
        let mut seen: Vec<((usize, Option<u32>), String, usize)> = Vec::new();
        for &s in states {
            let (b, i) = graph.split(s);
            let key = (b, ws.branches[b].component(i));
            match seen.iter_mut().find(|(k, _, _)| *k == key) {
                Some(entry) => entry.2 += 1,
                None => seen.push((key, component_words(ws, b, i), 1)),
            }
        }
        seen.into_iter()
            .map(|(_, w, layers)| {
                if layers > 1 {
                    format!("{w}, on {layers} layers")
                } else {
                    w
                }
            })
            .collect()
    };
    let start_words = words(starts);
    let mut goal_states: Vec<State> = goal.states.iter().copied().collect();
    goal_states.sort_unstable();
    let goal_words = words(&goal_states);
    let start_branches: HashSet<usize> = starts.iter().map(|&s| graph.split(s).0).collect();
    let same_branch = goal_states
        .iter()
        .any(|&s| start_branches.contains(&graph.split(s).0));
    let head = if same_branch {
        format!(
            "the start ({}) and the goal ({}) lie in different components",
            start_words.join("; "),
            goal_words.join("; ")
        )
    } else {
        format!(
            "the goal is reachable only on other branches ({}) than the start ({})",
            goal_words.join("; "),
            start_words.join("; ")
        )
    };
    // Branch changes touching the start's components.
    let in_start: usize = ws
        .branch_changes
        .iter()
        .filter(|c| {
            starts.iter().any(|&s| {
                let (b, i) = graph.split(s);
                c.branches.contains(&b)
                    && ws.branches[b].components[c.node] == ws.branches[b].components[i]
            })
        })
        .count();
    let tail = if ws.branch_changes.is_empty() {
        "and this slice has no branch change (no node where two branches give the same posture within the continuity bound): try a 3D slice that reaches p_z = ±t or a stack whose rotation tilts leg B's plane".to_string()
    } else if in_start == 0 {
        format!(
            "and none of the slice's {} branch changes lies in the start's component",
            ws.branch_changes.len()
        )
    } else {
        format!(
            "and the {in_start} branch changes in the start's component lead to components without the goal"
        )
    };
    format!("{head}, {tail}")
}

/// Why a plan has no path: which stage stopped it, with what it found.
/// Its `Display` is the sentence plan.json's `reason` gives.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NoPlan {
    /// The start or the goal node is open on no branch asked for: which
    /// node and what closes it.
    Unreachable(String),
    /// The grid has no route from the start to the goal: the components
    /// and the missing branch changes.
    NoRoute(String),
    /// The follower and the joint-space planner blocked on every edge the
    /// grid still offered.
    Blocked {
        /// The joint-space planner's iterations per connection.
        iterations: usize,
        /// Edges closed after blocks.
        replans: usize,
        /// The last block's reason.
        last: String,
    },
    /// The replans ran out before a route got through.
    Budget {
        /// The joint-space planner's iterations per connection.
        iterations: usize,
        /// The limit of replans.
        max_replans: usize,
        /// The last block's reason.
        last: String,
    },
    /// No feasible start posture on any start state.
    NoStartPosture {
        /// The last block's reason.
        last: String,
    },
    /// The follower and the joint-space planner reach the goal's node but
    /// not the exact goal pose.
    ExactGoal {
        /// The last block's reason.
        last: String,
    },
    /// Between two poses: no retreat or approach along a face's normal,
    /// or no joint-space path (why).
    Poses(String),
}

impl std::fmt::Display for NoPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoPlan::Unreachable(why) | NoPlan::NoRoute(why) | NoPlan::Poses(why) => {
                f.write_str(why)
            }
            NoPlan::Blocked {
                iterations,
                replans,
                last,
            } => write!(
                f,
                "no motion found: the grid has no route left after the follower and the joint-space planner ({iterations} iterations per connection) blocked on {replans} edges; last block: {last}"
            ),
            NoPlan::Budget {
                iterations,
                max_replans,
                last,
            } => write!(
                f,
                "no motion found within the budget: the follower and the joint-space planner ({iterations} iterations per connection) blocked on every route the grid offered ({max_replans} replans, the limit); last block: {last}"
            ),
            NoPlan::NoStartPosture { last } => write!(f, "no feasible start posture: {last}"),
            NoPlan::ExactGoal { last } => write!(
                f,
                "the follower cannot reach the exact goal from its grid node: {last}"
            ),
        }
    }
}
