//! Planning a climb (`search.rs` has its options and results): the search
//! for the fewest steps over the whole climb, within a budget of pair
//! tests; past it, the climb in legs — each leg the fewest steps that bring
//! the nearer foot half a step's reach (2·ψ_max + t) nearer the goal, the
//! last leg to the goal itself — so that a long climb costs as many legs as its
//! route is long. Each leg's motions are planned as it is found, from the
//! posture the one before ended in (`moves.rs`); an edge whose motion fails
//! is removed and the leg searched again.

use std::collections::{HashMap, HashSet};
use std::time::Instant;

use super::file::{ClimbStructure, Foot, Goal};
use super::graph::{Graph, goal_distance, out_of_reach};
use super::moves::execute;
use super::open::Stance;
use super::search::{Climb, ClimbOptions, ClimbOutcome, ClimbStep, NoClimb, check_memory};
use super::stance::Reach;
use super::store::Holds;
use crate::error::Result;
use crate::kinematics::Posture;
use crate::mechanism::leg_length_range;
use crate::robot::Robot;

/// How much nearer the goal a leg brings the nearer foot, in steps' reach
/// (2·ψ_max + t): half, which one step of the robot's usually makes, so
/// that a leg is one step or two and its search stays short.
const LEG_PROGRESS: f64 = 0.5;

/// A leg kept by [`in_legs`]: the stance it began at, the posture it began
/// in, the steps before it, and the edge it ended with.
type KeptLeg = (Stance, Option<(Foot, Posture)>, usize, (Stance, Stance));

/// How one leg of a climb ended.
enum Leg {
    /// Its route (stances) and steps.
    Found(Vec<Stance>, Vec<ClimbStep>),
    /// No route: why.
    NoPath(NoClimb),
    /// The pair tests' budget ran out first.
    OverBudget,
    /// [`STUCK_FAILURES`] first steps failed from the posture the leg
    /// started in: that posture, not the edges, is the trouble (why).
    Stuck(NoClimb),
}

/// First steps of a leg whose motions may fail from the posture the leg
/// inherited before the leg before it is planned again.
const STUCK_FAILURES: usize = 3;

/// Most legs planned again for a posture that led nowhere.
const MAX_BACKTRACKS: usize = 8;

/// [`super::climb`] to `s.goal` from the robot's `posture` at the start stance
/// (with the physical foot that holds in it; `None`: any posture there):
/// one leg of a tour.
pub fn climb_from(
    robot: &Robot,
    s: &ClimbStructure,
    options: &ClimbOptions,
    posture: Option<(Foot, Posture)>,
) -> Result<Climb> {
    options.validate()?;
    check_memory(&options.lattice, &s.beams, options.max_memory_mib)?;
    let clock = Instant::now();
    let psi_max = leg_length_range(robot).hi;
    let reach = 2.0 * psi_max + robot.geometry.t;
    let mut fixed = s.start.to_vec();
    if let Goal::Foothold(_, h) = &s.goal {
        fixed.push(*h);
    }
    let holds = Holds::new(robot, &s.beams, options.lattice, &fixed, 0.5 * reach, |p| {
        goal_distance(robot, &s.beams, &s.goal, p)
    });
    let mut graph = Graph {
        robot,
        s,
        holds,
        reach,
        psi_max,
        options,
        tested: HashMap::new(),
        seen: HashMap::new(),
        failed: HashSet::new(),
        motions: HashMap::new(),
        failed_moves: Vec::new(),
        skip_similar: true,
        skipped: HashSet::new(),
        exhausted: false,
        depth_cut: false,
        over_budget: false,
        pair_budget: None,
        budget_from: 0,
        subgoal: None,
        max_steps: options.max_steps,
        expanded: 0,
    };
    let mut out = Climb {
        outcome: ClimbOutcome::Found,
        steps: Vec::new(),
        footholds: graph.holds.len(),
        footholds_tried: 0,
        footholds_proved: 0,
        motions_planned: 0,
        motions_failed: 0,
        motions_skipped: 0,
        legs: 1,
        goals_order: Vec::new(),
        time_s: 0.0,
    };
    let start: Stance = [0, 1];
    if let Some(why) = out_of_reach(&graph) {
        out.outcome = ClimbOutcome::NoPath {
            reason: NoClimb::OutOfReach(why),
        };
        out.time_s = clock.elapsed().as_secs_f64();
        return Ok(out);
    }
    graph.pair_budget = (options.exact_pairs > 0).then_some(options.exact_pairs);
    let whole = leg(&mut graph, &mut out, start, posture);
    graph.pair_budget = None;
    out.outcome = match whole {
        Leg::Found(_, steps) => {
            out.steps = steps;
            ClimbOutcome::Found
        }
        Leg::NoPath(reason) | Leg::Stuck(reason) => ClimbOutcome::NoPath { reason },
        Leg::OverBudget => in_legs(&mut graph, &mut out, start, posture),
    };
    tally(&graph, &mut out);
    out.time_s = clock.elapsed().as_secs_f64();
    Ok(out)
}

/// The climb in legs from `start` (the search over the whole climb ran out
/// of its budget): each leg to a stance whose nearer foot is one reach
/// nearer the goal, or to the goal when it is within a step's reach; a leg
/// that finds no such stance is searched to the goal itself.
fn in_legs(
    graph: &mut Graph,
    out: &mut Climb,
    start: Stance,
    mut posture: Option<(Foot, Posture)>,
) -> ClimbOutcome {
    out.legs = 0;
    let mut current = start;
    // The legs kept: where each began, in which posture, after how many
    // steps, and the edge it ended with; the stance each kept step began at.
    let mut kept: Vec<KeptLeg> = Vec::new();
    let mut befores: Vec<Stance> = Vec::new();
    let mut backtracks = 0;
    loop {
        let near = graph.nearer_distance(current);
        let progress = LEG_PROGRESS * graph.reach;
        graph.subgoal = (near > progress).then_some(near - progress);
        out.legs += 1;
        let mut found = leg(graph, out, current, posture);
        if let (Leg::NoPath(_), Some(_)) = (&found, graph.subgoal) {
            graph.subgoal = None;
            found = leg(graph, out, current, posture);
        }
        let last_leg = graph.subgoal.is_none();
        match found {
            Leg::Found(mut route, mut steps) => {
                let before = befores.last().copied();
                if let Some((joined, start)) = before.and_then(|b| joined(graph, out, b, &route)) {
                    // The step before is part of this leg's first move now.
                    out.steps.pop();
                    befores.pop();
                    (route, steps) = joined;
                    (current, posture) = (route[0], Some(start));
                }
                let (Some(last), [.., a, b]) = (steps.last(), route.as_slice()) else {
                    return ClimbOutcome::Found;
                };
                kept.push((current, posture, out.steps.len(), (*a, *b)));
                befores.extend_from_slice(&route[..route.len() - 1]);
                posture = Some(last.end_posture());
                current = *b;
                out.steps.extend(steps);
                if last_leg || graph.is_goal_of_climb(current) {
                    return ClimbOutcome::Found;
                }
            }
            Leg::Stuck(_) if backtracks < MAX_BACKTRACKS && !kept.is_empty() => {
                // The posture the previous leg ended in leads nowhere: that
                // leg is planned again without its last edge.
                let (at, q, steps, edge) = kept.pop().expect("not empty");
                backtracks += 1;
                graph.failed.insert(edge);
                out.steps.truncate(steps);
                befores.truncate(steps);
                (current, posture) = (at, q);
            }
            Leg::NoPath(reason) | Leg::Stuck(reason) => {
                return ClimbOutcome::NoPath {
                    reason: NoClimb::InLeg {
                        leg: out.legs,
                        after_steps: out.steps.len(),
                        why: Box::new(reason),
                    },
                };
            }
            Leg::OverBudget => unreachable!("legs have no pair budget"),
        }
    }
}

/// A joined leg ([`joined`]): its route and steps, and the posture (with
/// the foot that holds in it) its first step begins in.
type Joined = ((Vec<Stance>, Vec<ClimbStep>), (Foot, Posture));

/// A leg's route and steps from the stance `before` the climb's last
/// step began at, when the leg's first step moves the foot that step moved
/// (the other foot holding on the same foothold all along) and not back to
/// where it was: the two moves made one, from the posture the last step
/// began in (returned with them). `None` otherwise, or when a motion of
/// the joined route fails: the two moves then stand, and the attempt
/// leaves no trace (counts, failed moves, skips). Legs end at sub-goals,
/// so the foot need not stop between them.
fn joined(graph: &mut Graph, out: &mut Climb, before: Stance, route: &[Stance]) -> Option<Joined> {
    let last = out.steps.last()?;
    let (st, to) = (*route.first()?, *route.get(1)?);
    let moving = if st[0] != to[0] { Foot::A } else { Foot::B };
    let m = usize::from(moving == Foot::B);
    let list = &graph.holds.list;
    // The last step went from `before` to the leg's start, by that foot.
    let follows = list[before[m]] == last.from && list[st[m]] == last.to;
    if moving != last.moving || to == before || !follows {
        return None;
    }
    let start = (last.moving.other(), last.motion.steps.first()?.posture);
    let route: Vec<Stance> = std::iter::once(before)
        .chain(route[1..].iter().copied())
        .collect();
    let counts = (out.motions_planned, out.motions_failed, out.motions_skipped);
    let (failed_moves, skipped) = (graph.failed_moves.len(), graph.skipped.clone());
    let Ok(mut steps) = execute(graph, &route, out, Some(start)) else {
        (out.motions_planned, out.motions_failed, out.motions_skipped) = counts;
        graph.failed_moves.truncate(failed_moves);
        graph.skipped = skipped;
        return None;
    };
    // The same fixed footholds as the leg's own steps: proved already.
    fill_candidates(graph, &route, &mut steps);
    Some(((route, steps), start))
}

/// One leg from `start` to [`Graph`]'s goal (or sub-goal): the search,
/// the proofs when it ends for want of edges, the motions from `posture`;
/// an edge whose motion fails is removed and the search resumed.
fn leg(graph: &mut Graph, out: &mut Climb, start: Stance, posture: Option<(Foot, Posture)>) -> Leg {
    graph.max_steps = graph.options.max_steps.max(3 * graph.heuristic(start));
    graph.over_budget = false;
    graph.budget_from = graph.tested.len();
    let mut last_failure = String::new();
    // Motions that failed from each stance: past STUCK_FAILURES, the
    // posture the robot reaches it in is the trouble.
    let mut failed_from: HashMap<Stance, Vec<(Stance, Stance)>> = HashMap::new();
    graph.skip_similar = true;
    graph.skipped.clear();
    loop {
        let Some(route) = graph.route(start) else {
            if graph.over_budget {
                return Leg::OverBudget;
            }
            if plan_skipped_moves(graph) {
                continue;
            }
            // A search that ended for want of edges may have missed some:
            // the certified method proves the rejected pairs or finds them
            // reachable, and the search resumes with those.
            let complete = !graph.exhausted && !graph.depth_cut && out.motions_failed == 0;
            if complete && graph.prove(None) > 0 {
                continue;
            }
            return Leg::NoPath(NoClimb::NoRoute(no_route(graph, out, &last_failure)));
        };
        match execute(graph, &route, out, posture) {
            Ok(mut steps) => {
                add_candidates(graph, &route, &mut steps);
                return Leg::Found(route, steps);
            }
            Err((edge, why)) => {
                last_failure = why;
                if graph.skip_similar && graph.skipped.contains(&edge) {
                    // Not planned: says nothing of the posture; the route
                    // leaves the edge out while skipping.
                    continue;
                }
                graph.failed.insert(edge);
                let from = failed_from.entry(edge.0).or_default();
                from.push(edge);
                if from.len() >= STUCK_FAILURES {
                    // Forget these edges: the posture failed, not they.
                    for e in failed_from.remove(&edge.0).expect("just added") {
                        graph.failed.remove(&e);
                    }
                    if edge.0 == start {
                        if posture.is_some() && !plan_skipped_moves(graph) {
                            return Leg::Stuck(NoClimb::Stuck(last_failure));
                        }
                    } else if let Some(w) = route.windows(2).find(|w| w[1] == edge.0) {
                        graph.failed.insert((w[0], w[1]));
                    }
                }
                if out.motions_planned >= graph.options.max_motions {
                    return Leg::NoPath(NoClimb::MotionBudget {
                        planned: out.motions_planned,
                        failed: out.motions_failed,
                        last: last_failure,
                    });
                }
            }
        }
    }
}

/// When the leg skipped moves like failed ones ([`SKIP_AFTER`](super::moves::SKIP_AFTER)) and then
/// found no way on, they may have been the only way: skipping stops for
/// the leg, and the routes take their edges again, to be planned (true);
/// false when nothing was skipped.
fn plan_skipped_moves(graph: &mut Graph) -> bool {
    if !graph.skip_similar || graph.skipped.is_empty() {
        return false;
    }
    graph.skip_similar = false;
    graph.skipped.clear();
    true
}

/// Each step's candidates: the footholds tested from its fixed foothold,
/// the rejected ones submitted to the certified method first.
fn add_candidates(graph: &mut Graph, route: &[Stance], steps: &mut [ClimbStep]) {
    for w in route.windows(2) {
        graph.prove(Some(&graph.tested_with(fixed_of(w))));
    }
    fill_candidates(graph, route, steps);
}

/// The foothold the fixed foot holds on in the step from `w[0]` to `w[1]`.
fn fixed_of(w: &[Stance]) -> usize {
    if w[0][0] == w[1][0] { w[0][0] } else { w[0][1] }
}

/// Each step's candidates as tested (and proved) so far: the footholds
/// tested from its fixed foothold and what each test found.
fn fill_candidates(graph: &Graph, route: &[Stance], steps: &mut [ClimbStep]) {
    for (w, step) in route.windows(2).zip(steps.iter_mut()) {
        let fixed = fixed_of(w);
        step.candidates = graph
            .tested_from(fixed)
            .into_iter()
            .map(|(j, r)| (graph.holds.list[j], r))
            .collect();
    }
}

/// The pairs tested and proved.
fn tally(graph: &Graph, out: &mut Climb) {
    out.footholds = graph.holds.len();
    out.footholds_tried = graph.tested.len();
    out.footholds_proved = graph
        .tested
        .values()
        .filter(|&&r| r == Reach::Proved)
        .count();
}

/// Why the search found no route: the budget, the depth, failed motions,
/// or — when every stance reachable from the start was expanded and every
/// pair it ruled out is proved — a proof that the goal is out of reach
/// (for the lattice's footholds).
fn no_route(graph: &Graph, out: &Climb, last_failure: &str) -> String {
    if graph.over_budget {
        return format!(
            "not found within the budget: {} pairs tested (the limit), {} stances expanded; the goal is not proven unreachable",
            graph.tested.len(),
            graph.expanded
        );
    }
    let tested = graph.tested.len();
    if graph.exhausted {
        return format!(
            "not found within the budget: {} stances expanded (the limit), {tested} pairs tested; the goal is not proven unreachable",
            graph.options.max_stances
        );
    }
    let holds = graph.holds.len();
    if graph.depth_cut {
        return format!(
            "no stance with a foot on the goal within {} steps of the start among {holds} footholds ({tested} pairs tested); not proven beyond that depth",
            graph.max_steps
        );
    }
    if out.motions_failed > 0 {
        return format!(
            "every stance reachable from the start expanded ({}), but {} motions failed, the last: {last_failure}; not proven",
            graph.expanded, out.motions_failed
        );
    }
    let count = |k: Reach| graph.tested.values().filter(|&&r| r == k).count();
    let (proved, unproved) = (count(Reach::Proved), count(Reach::Unreachable));
    if unproved == 0 {
        format!(
            "proven unreachable from every stance reachable from the start (for the lattice's {holds} footholds): {} stances expanded; every foothold pair they ruled out fails the reach condition or was proved empty by the certified method ({proved} pairs)",
            graph.expanded
        )
    } else {
        format!(
            "not found among the {} stances reachable from the start (every one expanded); not proven: {unproved} of the {} pairs ruled out were rejected by sampling only (the certified method, {} boxes per branch, proved {proved})",
            graph.expanded,
            proved + unproved,
            graph.options.proof_boxes
        )
    }
}
