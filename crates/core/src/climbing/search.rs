//! The climb: a stance graph searched for the fewest steps. A stance is
//! the footholds of the physical feet A and B; an edge moves one foot to
//! a foothold that is reachable while the other holds. Edges are
//! evaluated lazily: a foothold pair by the engine's emptiness test at
//! their relative pose ([`reachable_at`], cached, symmetric under the role
//! swap) as the A* search (heuristic: the feet's distance to the goal over
//! the largest distance a step can move a foot) expands a stance; the
//! motions (joint-space planner, retreat and approach) only on the route
//! found, step after step, each starting from the posture the previous
//! one ended with (swapped when the other foot moves). An edge whose
//! motion fails is removed and the search resumed.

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

/// The search's state: the footholds, their poses, the tested pairs.
struct Graph<'a> {
    robot: &'a Robot,
    s: &'a ClimbStructure,
    holds: Vec<Foothold>,
    poses: Vec<Pose>,
    reach: f64,
    options: &'a ClimbOptions,
    tested: HashMap<(usize, usize), bool>,
    failed: HashSet<(Stance, Stance)>,
}

impl Graph<'_> {
    /// Whether foothold `j` is reachable by the moving foot while the other
    /// holds on `i` (cached for the unordered pair).
    fn reachable(&mut self, i: usize, j: usize) -> bool {
        let key = (i.min(j), i.max(j));
        if let Some(&r) = self.tested.get(&key) {
            return r;
        }
        let r = self.test(key);
        self.tested.insert(key, r);
        r
    }

    /// The emptiness test of the pair `key` (lower index fixed).
    fn test(&self, key: (usize, usize)) -> bool {
        let (a, b) = (&self.poses[key.0], &self.poses[key.1]);
        let within = (a.translation.vector - b.translation.vector).norm() <= self.reach;
        within
            && structure_in(self.robot, a, &self.s.beams).is_ok_and(|st| {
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

    /// A lower bound on the steps from `st` to a goal: the nearest foot's
    /// distance to the goal over the most a step moves a foot (2 × reach).
    fn heuristic(&self, st: Stance) -> usize {
        let target = |p: &Pose| -> f64 {
            let x = p.translation.vector;
            match &self.s.goal {
                Goal::Beam(b) => self.s.beams[*b].obb().distance_to_point(&x),
                Goal::Foothold(_, h) => {
                    (h.pose(self.robot, &self.s.beams).translation.vector - x).norm()
                }
            }
        };
        // A foot on the goal beam has its pivot foot_height off the face.
        let slack = self.robot.collision.foot_height + 1e-6;
        let d = st
            .iter()
            .map(|&i| target(&self.poses[i]))
            .fold(f64::INFINITY, f64::min);
        ((d - slack).max(0.0) / (2.0 * self.reach)).ceil() as usize
    }

    /// Tests the untested pairs (`fixed`, j) for every j, in parallel
    /// (each test seeded by its pair: the same answers on any thread count).
    fn test_all(&mut self, fixed: usize) {
        use rayon::prelude::*;
        let keys: Vec<(usize, usize)> = (0..self.holds.len())
            .filter(|&j| j != fixed)
            .map(|j| (fixed.min(j), fixed.max(j)))
            .filter(|k| !self.tested.contains_key(k))
            .collect();
        let this = &*self;
        let answers: Vec<bool> = keys.par_iter().map(|&k| this.test(k)).collect();
        self.tested.extend(keys.into_iter().zip(answers));
    }

    /// The stances one step from `st`: either foot to a reachable foothold.
    fn next(&mut self, st: Stance) -> Vec<Stance> {
        self.test_all(st[0]);
        self.test_all(st[1]);
        let mut out = Vec::new();
        for moving in 0..2 {
            let fixed = st[1 - moving];
            for j in 0..self.holds.len() {
                if j == st[0] || j == st[1] {
                    continue;
                }
                let mut to = st;
                to[moving] = j;
                if !self.failed.contains(&(st, to)) && self.reachable(fixed, j) {
                    out.push(to);
                }
            }
        }
        out
    }

    /// A* for the fewest steps from `start`: the stances of the route.
    fn route(&mut self, start: Stance) -> Option<Vec<Stance>> {
        let mut parent: HashMap<Stance, Stance> = HashMap::new();
        let mut cost: HashMap<Stance, usize> = HashMap::from([(start, 0)]);
        // Ordered by f = g + h, then by h (deeper first among equals).
        let h0 = self.heuristic(start);
        let mut open = BinaryHeap::from([Reverse((h0, h0, 0usize, start))]);
        while let Some(Reverse((_, _, g, st))) = open.pop() {
            if self.is_goal(st) {
                let mut path = vec![st];
                while let Some(p) = parent.get(path.last().expect("non-empty")) {
                    path.push(*p);
                }
                path.reverse();
                return Some(path);
            }
            if g > cost[&st] || g >= self.options.max_steps {
                continue;
            }
            for to in self.next(st) {
                if cost.get(&to).is_none_or(|&c| g + 1 < c) {
                    cost.insert(to, g + 1);
                    parent.insert(to, st);
                    let h = self.heuristic(to);
                    open.push(Reverse((g + 1 + h, h, g + 1, to)));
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
    let poses = holds.iter().map(|h| h.pose(robot, &s.beams)).collect();
    let reach = 2.0 * leg_length_range(robot).hi + robot.geometry.t;
    let mut graph = Graph {
        robot,
        s,
        holds,
        poses,
        reach,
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
