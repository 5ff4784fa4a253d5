//! The climb: a stance graph searched for the fewest steps. A stance is
//! the footholds of the physical feet A and B; an edge moves one foot to
//! a foothold that is reachable while the other holds. Lazy A*
//! (heuristic: the nearer foot's distance to the goal over the most a step
//! brings it nearer; among equals the deeper stance, then the shorter
//! travel of the feet): an edge is tested only when the stance it reaches is
//! popped — the engine's emptiness test at the footholds' relative pose
//! ([`reachable_at`](crate::workspace::reachable_at), cached, symmetric under the role swap, batches in
//! parallel), after a necessary condition on the distances. The motions
//! (joint-space planner, retreat and approach) are planned only on the
//! route found, step after step, each starting from the posture the
//! previous one ended with (swapped when the other foot moves); an edge
//! whose motion fails is removed and the search resumed.

use std::collections::{HashMap, HashSet};
use std::time::Instant;

use super::face::{FaceFrame, Foothold, Lattice};
use super::file::{ClimbStructure, Foot, Goal};
use super::graph::{Graph, Stance, goal_distance, out_of_reach};
use super::stance::Reach;
use super::step::plan_step_from;
use super::store::{BYTES_PER_FOOTHOLD, Holds};
use super::swap::{relative_pose, swap_roles};
use crate::certify::CertifyOptions;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, Posture};
use crate::mechanism::leg_length_range;
use crate::motion::Start;
use crate::planning::{Plan, PlanOutcome, PosePlanOptions};
use crate::robot::Robot;

/// How a climb is searched and planned.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ClimbOptions {
    /// The candidate footholds of every face.
    pub lattice: Lattice,
    /// Monte Carlo-equivalent budget of the emptiness test of a foothold
    /// pair (draws per branch).
    pub samples: usize,
    /// Each step's motion: the joint-space planner, approach and retreat.
    pub motion: PosePlanOptions,
    /// Most steps of a climb: this, or three times the fewest steps the
    /// distance from the start to the goal allows (2·ψ_max + t a step),
    /// whichever is more, so that a long span is not cut by the default.
    pub max_steps: usize,
    /// Most motions planned (failed ones included).
    pub max_motions: usize,
    /// Most stances the search expands before it gives up.
    pub max_stances: usize,
    /// Seed of the emptiness tests and the motions.
    pub seed: u64,
    /// Decision boxes per branch the certified method may examine to prove
    /// a foothold unreachable when the emptiness test found no posture
    /// (0: no proofs).
    pub proof_boxes: usize,
    /// Most memory (MiB) the footholds may take: a lattice whose footholds
    /// on the whole structure could exceed it is refused before any is
    /// made ([`Lattice::count_bound`] × [`BYTES_PER_FOOTHOLD`]).
    pub max_memory_mib: u64,
}

impl ClimbOptions {
    /// The emptiness test of the footholds `a` and `b`, whichever order
    /// they come in: the foothold that holds (the first of the two by
    /// [`Foothold::order_key`]), the one that moves, and the test's seed,
    /// from [`ClimbOptions::seed`] and both footholds (not from the order
    /// in which a search met them).
    pub fn pair_test(&self, a: Foothold, b: Foothold) -> (Foothold, Foothold, u64) {
        let (fixed, moving) = if a.order_key() <= b.order_key() {
            (a, b)
        } else {
            (b, a)
        };
        let mut bytes = Vec::with_capacity(80);
        for h in [&fixed, &moving] {
            let (beam, face, u, v, yaw) = h.order_key();
            bytes.extend((beam as u64).to_le_bytes());
            bytes.push(face as u8);
            for x in [u, v, yaw] {
                bytes.extend(x.to_le_bytes());
            }
        }
        (fixed, moving, self.seed ^ crate::cache::fnv64(&bytes))
    }

    /// The certified method's budget of a foothold's proof (`None`: no
    /// proofs): the default widths, [`ClimbOptions::proof_boxes`] boxes.
    pub fn proof(&self) -> Option<CertifyOptions> {
        (self.proof_boxes > 0).then(|| CertifyOptions {
            max_boxes: self.proof_boxes,
            ..CertifyOptions::default()
        })
    }
}

impl Default for ClimbOptions {
    /// The default lattice (5 cm, 90°), 500 samples per test, the pose
    /// planner's defaults, at most 16 steps, 64 motions and 20 000 stances
    /// expanded, seed 1, proofs of at most 300 boxes per branch, footholds
    /// within 4096 MiB.
    fn default() -> Self {
        ClimbOptions {
            lattice: Lattice::default(),
            samples: 500,
            motion: PosePlanOptions::default(),
            max_steps: 16,
            max_motions: 64,
            max_stances: 20_000,
            seed: 1,
            proof_boxes: 300,
            max_memory_mib: 4096,
        }
    }
}

/// One step of a climb.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbStep {
    /// The physical foot that moves.
    pub moving: Foot,
    /// The foothold the other foot holds on.
    pub fixed: Foothold,
    /// The fixed foot's world pose.
    pub fixed_pose: Pose,
    /// Where the moving foot leaves from and where it goes.
    pub from: Foothold,
    /// Where the moving foot goes.
    pub to: Foothold,
    /// The motion: postures in this step's labels (leg A the fixed foot),
    /// poses in the fixed foot's frame.
    pub motion: Plan,
    /// The footholds the search tested for the moving foot while the fixed
    /// foot holds on [`ClimbStep::fixed`], and what each test found.
    pub candidates: Vec<(Foothold, Reach)>,
}

/// How a climb ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ClimbOutcome {
    /// The goal is reached.
    Found,
    /// No climb: why.
    NoPath {
        /// The reason, with the numbers.
        reason: String,
    },
}

/// A planned climb and the work it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Climb {
    /// How it ended.
    pub outcome: ClimbOutcome,
    /// The steps, in order.
    pub steps: Vec<ClimbStep>,
    /// Candidate footholds on the structure.
    pub footholds: usize,
    /// Foothold pairs tested by the emptiness test.
    pub footholds_tried: usize,
    /// Of these, the pairs the certified method proved unreachable.
    pub footholds_proved: usize,
    /// Motions planned, and how many of them failed.
    pub motions_planned: usize,
    /// Motions that failed.
    pub motions_failed: usize,
    /// Wall time (s).
    pub time_s: f64,
}

impl Climb {
    /// One line for a terminal: found, steps, beams visited, work, time.
    pub fn describe(&self, s: &ClimbStructure) -> String {
        match &self.outcome {
            ClimbOutcome::Found => {
                let mut beams: Vec<&str> = Vec::new();
                for h in s.start.iter().chain(self.steps.iter().map(|st| &st.to)) {
                    let name = s.beams[h.beam].name.as_str();
                    if !beams.contains(&name) {
                        beams.push(name);
                    }
                }
                format!(
                    "climb: found, {} step(s), beams visited: {}; {} footholds, {} pairs tested, {} motions planned ({} failed), {:.2} s",
                    self.steps.len(),
                    beams.join(", "),
                    self.footholds,
                    self.footholds_tried,
                    self.motions_planned,
                    self.motions_failed,
                    self.time_s
                )
            }
            ClimbOutcome::NoPath { reason } => format!("climb: no path: {reason}"),
        }
    }
}

/// The candidate footholds of a climb, in the search's order: the start's
/// (feet A and B), the exact goal's, then the lattice's on every colliding
/// beam's faces whose foot box is in no beam.
pub fn candidate_footholds(robot: &Robot, s: &ClimbStructure, lattice: &Lattice) -> Vec<Foothold> {
    let mut out = s.start.to_vec();
    if let Goal::Foothold(_, h) = &s.goal {
        out.push(*h);
    }
    // A foothold whose foot box is inside a beam (at a joint of two beams)
    // can hold no foot.
    let free = |h: &Foothold| Holds::is_free(robot, &s.beams, h);
    out.extend(lattice.footholds(robot, &s.beams).into_iter().filter(free));
    out
}

/// Plans a climb of `s` (see the module docs). `Err` for invalid options;
/// no climb is [`ClimbOutcome::NoPath`] with the reason.
pub fn climb(robot: &Robot, s: &ClimbStructure, options: &ClimbOptions) -> Result<Climb> {
    options.lattice.validate()?;
    options.motion.validate()?;
    if options.samples == 0 {
        return Err(Error::invalid(
            "samples",
            "0: the test needs at least one draw",
        ));
    }
    check_memory(&options.lattice, &s.beams, options.max_memory_mib)?;
    let clock = Instant::now();
    let reach = 2.0 * leg_length_range(robot).hi + robot.geometry.t;
    let mut fixed = s.start.to_vec();
    if let Goal::Foothold(_, h) = &s.goal {
        fixed.push(*h);
    }
    let holds = Holds::new(robot, &s.beams, options.lattice, &fixed, 0.5 * reach, |p| {
        goal_distance(robot, s, p)
    });
    let mut graph = Graph {
        robot,
        s,
        holds,
        reach,
        psi_max: leg_length_range(robot).hi,
        options,
        tested: HashMap::new(),
        failed: HashSet::new(),
        exhausted: false,
        depth_cut: false,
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
        time_s: 0.0,
    };
    let start: Stance = [0, 1];
    graph.max_steps = options.max_steps.max(3 * graph.heuristic(start));
    if let Some(why) = out_of_reach(&graph) {
        out.outcome = ClimbOutcome::NoPath { reason: why };
        out.time_s = clock.elapsed().as_secs_f64();
        return Ok(out);
    }
    let mut last_failure = String::new();
    let reason = loop {
        let Some(route) = graph.route(start) else {
            // A search that ended for want of edges may have missed some:
            // the certified method proves the rejected pairs or finds them
            // reachable, and the search resumes with those.
            let complete = !graph.exhausted && !graph.depth_cut && out.motions_failed == 0;
            if complete && graph.prove(None) > 0 {
                continue;
            }
            break no_route(&graph, &out, &last_failure);
        };
        match execute(&mut graph, &route, &mut out) {
            Ok(mut steps) => {
                add_candidates(&mut graph, &route, &mut steps);
                out.steps = steps;
                tally(&graph, &mut out);
                out.time_s = clock.elapsed().as_secs_f64();
                return Ok(out);
            }
            Err((edge, why)) => {
                last_failure = why;
                graph.failed.insert(edge);
                if out.motions_planned >= options.max_motions {
                    break format!(
                        "the motions' budget is used up ({} planned, {} failed); the last failure: {last_failure}",
                        out.motions_planned, out.motions_failed
                    );
                }
            }
        }
    };
    out.outcome = ClimbOutcome::NoPath { reason };
    tally(&graph, &mut out);
    out.time_s = clock.elapsed().as_secs_f64();
    Ok(out)
}

/// `Err` naming the lattice's options when the footholds of `lattice` on
/// `beams` could take more than `max_mib` MiB.
fn check_memory(lattice: &Lattice, beams: &[crate::structure::Beam], max_mib: u64) -> Result<()> {
    let count = lattice.count_bound(beams);
    let bytes = count * BYTES_PER_FOOTHOLD as f64;
    let limit = max_mib as f64 * 1024.0 * 1024.0;
    if bytes > limit {
        return Err(Error::invalid(
            "spacing",
            format!(
                "a lattice of {} cm and {}° could make {count:.3e} footholds ({:.0} MiB), more than --max-memory {max_mib} MiB: raise --spacing or --yaw-step (or --max-memory)",
                lattice.spacing,
                lattice.yaw_step_deg,
                bytes / 1024.0 / 1024.0
            ),
        ));
    }
    Ok(())
}

/// Each step's candidates: the footholds tested from its fixed foothold,
/// the rejected ones submitted to the certified method first.
fn add_candidates(graph: &mut Graph, route: &[Stance], steps: &mut [ClimbStep]) {
    for (w, step) in route.windows(2).zip(steps.iter_mut()) {
        let fixed = if w[0][0] == w[1][0] { w[0][0] } else { w[0][1] };
        graph.prove(Some(&graph.tested_with(fixed)));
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

/// The motions of `route`, step after step; on a failure, the edge and why.
fn execute(
    graph: &mut Graph,
    route: &[Stance],
    out: &mut Climb,
) -> std::result::Result<Vec<ClimbStep>, ((Stance, Stance), String)> {
    let (robot, beams) = (graph.robot, &graph.s.beams);
    let mut steps: Vec<ClimbStep> = Vec::new();
    // The robot's posture, with the foot (physical) that holds in it.
    let mut posture: Option<(Foot, Posture)> = None;
    for w in route.windows(2) {
        let (st, to) = (w[0], w[1]);
        let moving = if st[0] != to[0] { Foot::A } else { Foot::B };
        let (m, f) = match moving {
            Foot::A => (0, 1),
            Foot::B => (1, 0),
        };
        let fixed_foot = if moving == Foot::A { Foot::B } else { Foot::A };
        let start = match posture {
            Some((held, q)) if held == fixed_foot => Start::Postures(vec![q]),
            Some((_, q)) => Start::Postures(vec![swap_roles(&q)]),
            None => Start::Pose(relative_pose(
                &graph.holds.poses[st[f]],
                &graph.holds.poses[st[m]],
            )),
        };
        let list = &graph.holds.list;
        let (fixed, from, target) = (list[st[f]], list[st[m]], list[to[m]]);
        out.motions_planned += 1;
        let planned = plan_step_from(robot, beams, &fixed, &start, &target, &graph.options.motion);
        let motion = match planned {
            Ok(p) if p.plan.outcome == PlanOutcome::Found => p.plan,
            Ok(p) => {
                out.motions_failed += 1;
                return Err(((st, to), p.plan.describe()));
            }
            Err(e) => {
                out.motions_failed += 1;
                return Err(((st, to), e.to_string()));
            }
        };
        let last = motion.steps.last().expect("a found plan has steps").posture;
        posture = Some((fixed_foot, last));
        steps.push(ClimbStep {
            moving,
            fixed,
            fixed_pose: graph.holds.poses[st[f]],
            from,
            to: target,
            motion,
            candidates: Vec::new(),
        });
    }
    Ok(steps)
}

/// The face frame of a foothold (for drawing).
pub fn face_of(s: &ClimbStructure, h: &Foothold) -> FaceFrame {
    FaceFrame::of(&s.beams[h.beam], h.face)
}
