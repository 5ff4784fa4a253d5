//! The climb: a stance graph searched for the fewest steps. A stance is
//! the footholds of the physical feet A and B; an edge moves one foot to
//! a foothold that is reachable while the other holds. Lazy A*
//! (heuristic: the nearer foot's distance to the goal over the most a step
//! brings it nearer): an edge is tested only when the stance it reaches is
//! popped — the engine's emptiness test at the footholds' relative pose
//! ([`reachable_at`], cached, symmetric under the role swap, batches in
//! parallel), after a necessary condition on the distances. The motions
//! (joint-space planner, retreat and approach) are planned only on the
//! route found, step after step, each starting from the posture the
//! previous one ended with (swapped when the other foot moves); an edge
//! whose motion fails is removed and the search resumed.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::time::Instant;

use super::face::{FaceFrame, Foothold, Lattice};
use super::file::{ClimbStructure, Foot, Goal};
use super::stance::structure_in;
use super::step::plan_step_from;
use super::swap::{relative_pose, swap_roles};
use crate::error::{Error, Result};
use crate::kinematics::{Pose, Posture};
use crate::mechanism::leg_length_range;
use crate::motion::Start;
use crate::planning::{Plan, PlanOutcome, PosePlanOptions};
use crate::robot::Robot;
use crate::workspace::reachable_at;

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
    /// Most steps of a climb.
    pub max_steps: usize,
    /// Most motions planned (failed ones included).
    pub max_motions: usize,
    /// Seed of the emptiness tests and the motions.
    pub seed: u64,
}

impl Default for ClimbOptions {
    /// The default lattice (5 cm, 90°), 500 samples per test, the pose
    /// planner's defaults, at most 16 steps and 64 motions, seed 1.
    fn default() -> Self {
        ClimbOptions {
            lattice: Lattice::default(),
            samples: 500,
            motion: PosePlanOptions::default(),
            max_steps: 16,
            max_motions: 64,
            seed: 1,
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

/// A stance: the footholds (indices) of the physical feet A and B.
type Stance = [usize; 2];

/// Entries whose edges are tested together, in parallel.
const PREFETCH: usize = 32;

/// The search's state: the footholds, their poses and distances to the
/// goal, the tested pairs, the edges whose motion failed.
struct Graph<'a> {
    robot: &'a Robot,
    s: &'a ClimbStructure,
    holds: Vec<Foothold>,
    poses: Vec<Pose>,
    /// Each foothold's pivot's distance to the goal, less the pivot's
    /// height over a face (cm, ≥ 0).
    to_goal: Vec<f64>,
    reach: f64,
    /// The longest leg, ψ_max (cm).
    psi_max: f64,
    options: &'a ClimbOptions,
    tested: HashMap<(usize, usize), bool>,
    failed: HashSet<(Stance, Stance)>,
}

/// An entry of the open list: f = g + h, then h (deeper first among
/// equals), g, the stance and the one it is reached from.
type Entry = Reverse<(usize, usize, usize, Stance, Option<Stance>)>;

impl Graph<'_> {
    /// Whether foothold `j` is reachable by the moving foot while the other
    /// holds on `i`: the emptiness test at their relative pose, cached for
    /// the unordered pair (the role swap makes it symmetric).
    fn reachable(&mut self, i: usize, j: usize) -> bool {
        let key = (i.min(j), i.max(j));
        if let Some(&r) = self.tested.get(&key) {
            return r;
        }
        let r = self.test(key);
        self.tested.insert(key, r);
        r
    }

    /// The emptiness test of the pair `key` (the lower index fixed),
    /// seeded by the pair.
    fn test(&self, key: (usize, usize)) -> bool {
        let (a, b) = (&self.poses[key.0], &self.poses[key.1]);
        structure_in(self.robot, a, &self.s.beams).is_ok_and(|st| {
            let rel = relative_pose(a, b);
            let seed = self.options.seed ^ ((key.0 as u64) << 20) ^ key.1 as u64;
            reachable_at(self.robot, &st, &rel, self.options.samples, seed).is_some()
        })
    }

    /// Whether a stance is a goal.
    fn is_goal(&self, st: Stance) -> bool {
        match &self.s.goal {
            Goal::Beam(b) => st.iter().any(|&i| self.holds[i].beam == *b),
            Goal::Foothold(foot, h) => {
                let i = st[usize::from(*foot == Foot::B)];
                self.holds[i] == *h
            }
        }
    }

    /// A lower bound on the steps from `st` to a goal: a step puts the
    /// moving foot within `reach` of the fixed one, so the nearer foot's
    /// distance to the goal falls by at most `reach` per step.
    fn heuristic(&self, st: Stance) -> usize {
        if self.is_goal(st) {
            return 0;
        }
        let d = self.to_goal[st[0]].min(self.to_goal[st[1]]);
        ((d / self.reach).ceil() as usize).max(1)
    }

    /// A necessary condition for feet at world poses `a` and `b` to be one
    /// posture apart: the pivots within `reach`, and each pivot within
    /// ψ_max + t of the other leg's plane (z = 0 of its foot frame: the
    /// hip pivot of a leg lies in its plane, ψ ≤ ψ_max from its pivot, and
    /// the two hip pivots are t apart).
    fn plausible(&self, a: &Pose, b: &Pose) -> bool {
        let d = b.translation.vector - a.translation.vector;
        if d.norm() > self.reach {
            return false;
        }
        let off_plane = self.reach - self.psi_max;
        let z = |p: &Pose| -> f64 { p.rotation.matrix().column(2).dot(&d).abs() };
        z(a) <= off_plane && z(b) <= off_plane
    }

    /// The stances one step from `st` that the distance allows (their
    /// edges are tested when popped).
    fn candidates(&self, st: Stance) -> Vec<Stance> {
        let mut out = Vec::new();
        for moving in 0..2 {
            let fixed = &self.poses[st[1 - moving]];
            for (j, p) in self.poses.iter().enumerate() {
                if j == st[0] || j == st[1] || !self.plausible(fixed, p) {
                    continue;
                }
                let mut to = st;
                to[moving] = j;
                if !self.failed.contains(&(st, to)) {
                    out.push(to);
                }
            }
        }
        out
    }

    /// The pair an entry's edge tests (`None` for the start).
    fn edge_key(entry: &Entry) -> Option<(usize, usize)> {
        let Reverse((_, _, _, st, from)) = entry;
        from.map(|p| {
            let moving = usize::from(p[0] == st[0]);
            let (i, j) = (st[1 - moving], st[moving]);
            (i.min(j), i.max(j))
        })
    }

    /// Tests, in parallel, the untested edges of the next [`PREFETCH`]
    /// entries of `open` (popped and pushed back: the order of the search
    /// is unchanged, the answers only cached before they are asked for).
    fn prefetch(&mut self, open: &mut BinaryHeap<Entry>, closed: &HashSet<Stance>) {
        use rayon::prelude::*;
        let untested =
            |g: &Self, e: &Entry| Self::edge_key(e).filter(|k| !g.tested.contains_key(k));
        if open.peek().is_none_or(|e| untested(self, e).is_none()) {
            return;
        }
        let mut batch: Vec<Entry> = Vec::with_capacity(PREFETCH);
        while batch.len() < PREFETCH
            && let Some(e) = open.pop()
        {
            batch.push(e);
        }
        let mut keys: Vec<(usize, usize)> = batch
            .iter()
            .filter(|e| !closed.contains(&e.0.3))
            .filter_map(|e| untested(self, e))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let this = &*self;
        let answers: Vec<bool> = keys.par_iter().map(|&k| this.test(k)).collect();
        self.tested.extend(keys.into_iter().zip(answers));
        open.extend(batch);
    }

    /// Lazy A* for the fewest steps from `start`: an edge is tested by the
    /// emptiness test only when the stance it reaches is popped.
    fn route(&mut self, start: Stance) -> Option<Vec<Stance>> {
        let mut parent: HashMap<Stance, Stance> = HashMap::new();
        let mut closed: HashSet<Stance> = HashSet::new();
        let h0 = self.heuristic(start);
        let mut open: BinaryHeap<Entry> = BinaryHeap::from([Reverse((h0, h0, 0, start, None))]);
        loop {
            self.prefetch(&mut open, &closed);
            let Some(Reverse((_, _, g, st, from))) = open.pop() else {
                break;
            };
            if closed.contains(&st) {
                continue;
            }
            if let Some(p) = from {
                let moving = usize::from(p[0] == st[0]);
                if !self.reachable(st[1 - moving], st[moving]) {
                    continue;
                }
                parent.insert(st, p);
            }
            closed.insert(st);
            if self.is_goal(st) {
                let mut path = vec![st];
                while let Some(p) = parent.get(path.last().expect("non-empty")) {
                    path.push(*p);
                }
                path.reverse();
                return Some(path);
            }
            if g >= self.options.max_steps {
                continue;
            }
            for to in self.candidates(st) {
                if !closed.contains(&to) {
                    let h = self.heuristic(to);
                    open.push(Reverse((g + 1 + h, h, g + 1, to, Some(st))));
                }
            }
        }
        None
    }
}

/// The candidate footholds: the start's, the exact goal's, the lattice's.
fn footholds(robot: &Robot, s: &ClimbStructure, lattice: &Lattice) -> Vec<Foothold> {
    let mut out = s.start.to_vec();
    if let Goal::Foothold(_, h) = &s.goal {
        out.push(*h);
    }
    out.extend(lattice.footholds(robot, &s.beams));
    out
}

/// The distance (cm, ≥ 0) from a foot pivot at `p` to the goal, less the
/// pivot's height over a face (a foot on the goal is at 0).
fn goal_distance(robot: &Robot, s: &ClimbStructure, p: &Pose) -> f64 {
    let x = p.translation.vector;
    let d = match &s.goal {
        Goal::Beam(b) => s.beams[*b].obb().distance_to_point(&x),
        Goal::Foothold(_, h) => (h.pose(robot, &s.beams).translation.vector - x).norm(),
    };
    (d - robot.collision.foot_height - 1e-6).max(0.0)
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
    let clock = Instant::now();
    let holds = footholds(robot, s, &options.lattice);
    let poses: Vec<Pose> = holds.iter().map(|h| h.pose(robot, &s.beams)).collect();
    let reach = 2.0 * leg_length_range(robot).hi + robot.geometry.t;
    let to_goal = poses.iter().map(|p| goal_distance(robot, s, p)).collect();
    let mut graph = Graph {
        robot,
        s,
        holds,
        poses,
        to_goal,
        reach,
        psi_max: leg_length_range(robot).hi,
        options,
        tested: HashMap::new(),
        failed: HashSet::new(),
    };
    let mut out = Climb {
        outcome: ClimbOutcome::Found,
        steps: Vec::new(),
        footholds: graph.holds.len(),
        footholds_tried: 0,
        motions_planned: 0,
        motions_failed: 0,
        time_s: 0.0,
    };
    let start: Stance = [0, 1];
    let mut last_failure = String::new();
    let reason = loop {
        let Some(route) = graph.route(start) else {
            break format!(
                "no stance with a foot on the goal within {} steps of the start among {} footholds ({} pairs tested{})",
                options.max_steps,
                graph.holds.len(),
                graph.tested.len(),
                if out.motions_failed > 0 {
                    format!(
                        "; {} motions failed, the last: {last_failure}",
                        out.motions_failed
                    )
                } else {
                    String::new()
                }
            );
        };
        match execute(&mut graph, &route, &mut out) {
            Ok(steps) => {
                out.steps = steps;
                out.footholds_tried = graph.tested.len();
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
    out.footholds_tried = graph.tested.len();
    out.time_s = clock.elapsed().as_secs_f64();
    Ok(out)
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
            None => Start::Pose(relative_pose(&graph.poses[st[f]], &graph.poses[st[m]])),
        };
        let (fixed, from, target) = (graph.holds[st[f]], graph.holds[st[m]], graph.holds[to[m]]);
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
            fixed_pose: graph.poses[st[f]],
            from,
            to: target,
            motion,
        });
    }
    Ok(steps)
}

/// The face frame of a foothold (for drawing).
pub fn face_of(s: &ClimbStructure, h: &Foothold) -> FaceFrame {
    FaceFrame::of(&s.beams[h.beam], h.face)
}
