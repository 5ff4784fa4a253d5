//! The stance graph of a climb (`search.rs`): footholds, their poses
//! and distances to the goal, the lazy A* over stances, the emptiness
//! tests of foothold pairs (cached, in parallel), and the proof that a
//! goal is out of reach when no chain of plausible footholds gets there.

use std::collections::{HashMap, HashSet};

use super::face::Foothold;
use super::file::{ClimbStructure, Foot, Goal};
use super::open::{Key, Open, Popped, Stance};
use super::search::ClimbOptions;
use super::stance::{Reach, certify_reach, reach_seen, seen_by};
use super::store::Holds;
use crate::kinematics::Pose;
use crate::planning::Plan;
use crate::robot::Robot;
use crate::structure::{BeamSet, Structure};

/// What a change of plane between the feet (soles not in one plane, within
/// [`COPLANAR_CM`]) weighs among goal stances, in the travel's µm: 1 m.
const PLANE_CHANGE_UM: u64 = 1_000_000;

/// A step's motion's inputs beyond the structure and options: the edge,
/// and which foot held in which posture (its bits) at the step's start.
pub(super) type MotionKey = ((Stance, Stance), Option<(Foot, [u64; 8])>);

/// How far (cm) apart along their normal two soles on parallel faces may
/// be and still stand in one plane (a walk): a quarter of the shipped
/// foot's height. A sole a few cm below the other (a bracing under a
/// chord's flange) is a change of plane.
const COPLANAR_CM: f64 = 0.5;

/// Entries whose edges are tested together, in parallel.
const PREFETCH: usize = 32;

/// Stances' obstacles kept at most ([`Graph::seen`]; about 25 kB each on
/// a bridge, 90 boxes within a stance's reach): past it the cache starts
/// again.
const SEEN_KEPT: usize = 4096;

/// The search's state: the footholds, their poses and distances to the
/// goal, the tested pairs, the edges whose motion failed.
pub(super) struct Graph<'a> {
    pub(super) robot: &'a Robot,
    pub(super) s: &'a ClimbStructure,
    /// The footholds made so far (lazily, near the stances expanded), their
    /// poses and distances to the goal.
    pub(super) holds: Holds<'a>,
    pub(super) reach: f64,
    /// The longest leg, ψ_max (cm).
    pub(super) psi_max: f64,
    pub(super) options: &'a ClimbOptions,
    /// The tested pairs (lower index first) and what the test found.
    pub(super) tested: HashMap<(usize, usize), Reach>,
    /// The obstacle of each stance whose fixed foot holds on a foothold
    /// (its index), as the pair tests see it (`stance.rs`, `seen_by`;
    /// `None`: the foot's box is inside a beam), kept (up to [`SEEN_KEPT`])
    /// for the next pair tests and proofs from that foothold: a stance's
    /// structure is a BVH over the beams within its reach.
    pub(super) seen: HashMap<usize, Option<Structure>>,
    pub(super) failed: HashSet<(Stance, Stance)>,
    /// The motions planned so far that were found, by edge and the posture
    /// the robot began them in (none: from the stance's pose): a route
    /// planned again after a failure further on re-uses its first steps'
    /// motions instead of planning them again (the planner is
    /// deterministic, so they are the same motions).
    pub(super) motions: HashMap<MotionKey, Plan>,
    /// The moves whose motion failed: the fixed foot's foothold, the
    /// moving foot's from and to (`moves.rs`, `motion_options`).
    pub(super) failed_moves: Vec<(Foothold, Foothold, Foothold)>,
    /// Whether a move like two or more failed ones is skipped: not planned,
    /// its edge left out of the routes (`moves.rs`, `SKIP_AFTER`); on at a
    /// leg's start, off once the leg found no way on with it.
    pub(super) skip_similar: bool,
    /// The edges skipped in this leg: left out of the routes while
    /// [`Graph::skip_similar`], apart from the edges whose motion failed.
    pub(super) skipped: HashSet<(Stance, Stance)>,
    /// Whether the last search stopped at [`ClimbOptions::max_stances`].
    pub(super) exhausted: bool,
    /// Whether the last search left a stance unexpanded at
    /// [`Graph::max_steps`].
    pub(super) depth_cut: bool,
    /// Most steps: [`ClimbOptions::max_steps`] or three times the start's
    /// heuristic, whichever is more.
    pub(super) max_steps: usize,
    /// Most pairs the search may test (counted from `budget_from`), if any.
    pub(super) pair_budget: Option<usize>,
    /// The pairs tested when the search began.
    pub(super) budget_from: usize,
    /// Whether the last search stopped at `pair_budget`.
    pub(super) over_budget: bool,
    /// A leg's goal short of the climb's: any stance whose nearer foot is
    /// within this distance (cm, as `to_goal`) of the goal.
    pub(super) subgoal: Option<f64>,
    /// Stances the last search expanded.
    pub(super) expanded: usize,
}

impl Graph<'_> {
    /// Whether foothold `j` is reachable by the moving foot while the other
    /// holds on `i`: the emptiness test at their relative pose, cached for
    /// the unordered pair (the role swap makes it symmetric).
    fn reachable(&mut self, i: usize, j: usize) -> bool {
        let key = (i.min(j), i.max(j));
        if let Some(&r) = self.tested.get(&key) {
            return r == Reach::Reachable;
        }
        let pair = self.oriented(key);
        self.see(vec![pair.0]);
        let r = self.test(pair);
        self.tested.insert(key, r);
        r == Reach::Reachable
    }

    /// The pair `key` as its emptiness test takes it: (fixed, moving)
    /// foothold indices and the seed.
    fn oriented(&self, key: (usize, usize)) -> (usize, usize, u64) {
        let list = &self.holds.list;
        let (fixed, _, seed) = self.options.pair_test(list[key.0], list[key.1]);
        if fixed == list[key.0] {
            (key.0, key.1, seed)
        } else {
            (key.1, key.0, seed)
        }
    }

    /// Builds, in parallel, the obstacles of the stances fixed on
    /// `fixed` (foothold indices, at most [`SEEN_KEPT`] distinct) not yet
    /// in [`Graph::seen`]; when they would not fit, the cache starts again.
    fn see(&mut self, mut fixed: Vec<usize>) {
        use rayon::prelude::*;
        fixed.sort_unstable();
        fixed.dedup();
        debug_assert!(fixed.len() <= SEEN_KEPT, "a batch fits the cache");
        let missing = fixed.iter().filter(|i| !self.seen.contains_key(i)).count();
        if self.seen.len() + missing > SEEN_KEPT {
            self.seen.clear();
        } else {
            fixed.retain(|i| !self.seen.contains_key(i));
        }
        let (robot, beams, poses) = (self.robot, &self.s.beams, &self.holds.poses);
        let built: Vec<(usize, Option<Structure>)> = fixed
            .into_par_iter()
            .map(|i| (i, seen_by(robot, beams, &poses[i])))
            .collect();
        self.seen.extend(built);
    }

    /// The emptiness test of a pair as [`Graph::oriented`] gives it (fixed
    /// `i`, moving `j`, the pair's seed); the fixed foothold's obstacle
    /// must be in [`Graph::seen`].
    fn test(&self, (i, j, seed): (usize, usize, u64)) -> Reach {
        let seen = self.seen[&i].as_ref();
        let (a, b) = (&self.holds.poses[i], &self.holds.poses[j]);
        reach_seen(self.robot, seen, a, b, self.options.samples, seed)
    }

    /// Submits, in parallel, the pairs the test rejected among `keys` (all
    /// of them when `None`) to the certified method: a proved pair becomes
    /// [`Reach::Proved`], one where its search meets a witness
    /// [`Reach::Reachable`]. Nothing without [`ClimbOptions::proof`].
    /// Returns how many became reachable.
    pub(super) fn prove(&mut self, keys: Option<&[(usize, usize)]>) -> usize {
        use rayon::prelude::*;
        let Some(options) = self.options.proof() else {
            return 0;
        };
        let rejected = |k: &(usize, usize)| self.tested.get(k) == Some(&Reach::Unreachable);
        let mut todo: Vec<(usize, usize)> = match keys {
            Some(keys) => keys.iter().copied().filter(rejected).collect(),
            None => self.tested.keys().copied().filter(rejected).collect(),
        };
        todo.sort_unstable();
        let mut found = 0;
        // At most SEEN_KEPT pairs at a time: as many fixed footholds.
        for chunk in todo.chunks(SEEN_KEPT) {
            self.see(chunk.iter().map(|k| k.0).collect());
            let this = &*self;
            let answers: Vec<((usize, usize), Reach)> = chunk
                .par_iter()
                .map(|&k| {
                    let (a, b) = (&this.holds.poses[k.0], &this.holds.poses[k.1]);
                    let seen = this.seen[&k.0].as_ref();
                    (k, certify_reach(this.robot, seen, a, b, &options))
                })
                .collect();
            found += answers.iter().filter(|a| a.1 == Reach::Reachable).count();
            self.tested.extend(answers);
        }
        found
    }

    /// The tested pairs with foothold `i`, in index order.
    pub(super) fn tested_with(&self, i: usize) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = self
            .tested
            .keys()
            .copied()
            .filter(|&(a, b)| a == i || b == i)
            .collect();
        out.sort_unstable();
        out
    }

    /// The tested footholds of the stances whose fixed foot holds on `i`,
    /// and what their tests found, in index order.
    pub(super) fn tested_from(&self, i: usize) -> Vec<(usize, Reach)> {
        self.tested_with(i)
            .into_iter()
            .map(|k| (if k.0 == i { k.1 } else { k.0 }, self.tested[&k]))
            .collect()
    }

    /// The nearer foot's distance to the goal (cm, as `to_goal`).
    pub(super) fn nearer_distance(&self, st: Stance) -> f64 {
        self.holds.to_goal[st[0]].min(self.holds.to_goal[st[1]])
    }

    /// Whether a stance is a goal of the search: the climb's, or the leg's
    /// sub-goal.
    fn is_goal(&self, st: Stance) -> bool {
        self.is_goal_of_climb(st) || self.subgoal.is_some_and(|d| self.nearer_distance(st) <= d)
    }

    /// Whether a stance is the climb's goal.
    pub(super) fn is_goal_of_climb(&self, st: Stance) -> bool {
        match &self.s.goal {
            Goal::Beam(b) => st.iter().any(|&i| self.holds.list[i].beam == *b),
            Goal::Foothold(foot, h) => {
                let i = st[usize::from(*foot == Foot::B)];
                self.holds.list[i] == *h
            }
        }
    }

    /// A lower bound on the steps from `st` to a goal: a step puts the
    /// moving foot within `reach` of the fixed one, so the nearer foot's
    /// distance to the goal (or to the sub-goal's distance) falls by at
    /// most `reach` per step.
    pub(super) fn heuristic(&self, st: Stance) -> usize {
        if self.is_goal(st) {
            return 0;
        }
        let d = self.nearer_distance(st) - self.subgoal.unwrap_or(0.0);
        ((d.max(0.0) / self.reach).ceil() as usize).max(1)
    }

    /// A necessary condition for feet at world poses `a` and `b` to be one
    /// posture apart: the pivots within `reach`, and each pivot within
    /// ψ_max + t of the other leg's plane (z = 0 of its foot frame: the
    /// hip pivot of a leg lies in its plane, ψ ≤ ψ_max from its pivot, and
    /// the two hip pivots are t apart).
    pub(super) fn plausible(&self, a: &Pose, b: &Pose) -> bool {
        let d = b.translation.vector - a.translation.vector;
        if d.norm() > self.reach {
            return false;
        }
        let off_plane = self.reach - self.psi_max;
        let z = |p: &Pose| -> f64 { p.rotation.matrix().column(2).dot(&d).abs() };
        z(a) <= off_plane && z(b) <= off_plane
    }

    /// The stances one step from `st` that the distance allows, as
    /// [`Open::expand`]'s codes (foothold << 1 | moving foot; their edges
    /// are tested when popped); the footholds within a step of either foot
    /// are made first if they were not.
    fn candidates(&mut self, st: Stance, closed: &HashSet<Stance>) -> Vec<u32> {
        let mut out = Vec::new();
        let grow = self.reach + self.robot.collision.foot_height + 1e-6;
        for moving in 0..2 {
            let fixed = self.holds.poses[st[1 - moving]];
            let pivot = fixed.translation.vector;
            self.holds.grow(&pivot, grow);
            for j in self.holds.near(&pivot, self.reach) {
                if j == st[0] || j == st[1] || !self.plausible(&fixed, &self.holds.poses[j]) {
                    continue;
                }
                let mut to = st;
                to[moving] = j;
                let left_out = self.failed.contains(&(st, to))
                    || (self.skip_similar && self.skipped.contains(&(st, to)));
                if !closed.contains(&to) && !left_out {
                    out.push(((j as u32) << 1) | moving as u32);
                }
            }
        }
        out
    }

    /// The open-list key of stance `to` reached in one step from `st`
    /// (g, travel so far).
    fn key(&self, st: Stance, g: usize, travel: u64, to: Stance) -> Key {
        let h = self.heuristic(to);
        let near = self.nearer_distance(to);
        let t = travel + self.travel_um(st, to);
        // Among goal stances the soles in one plane first (the gait of a
        // walk; a change of plane is a harder motion, and from a face just
        // below the other the next steps are harder too), then the
        // shortest motion; among the others the most progress.
        let third = if h == 0 {
            let poses = &self.holds.poses;
            let normal = poses[to[0]].rotation.matrix().column(1).into_owned();
            let apart = poses[to[1]].translation.vector - poses[to[0]].translation.vector;
            let turned = normal.dot(&poses[to[1]].rotation.matrix().column(1)) < 1.0 - 1e-9
                || normal.dot(&apart).abs() > COPLANAR_CM;
            t + if turned { PLANE_CHANGE_UM } else { 0 }
        } else {
            (near * 1e4).round() as u64
        };
        (g + 1 + h, h, third, t, g + 1)
    }

    /// How far (µm) the moving foot's origin goes from stance `st` to `to`.
    fn travel_um(&self, st: Stance, to: Stance) -> u64 {
        let m = usize::from(st[0] == to[0]);
        let poses = &self.holds.poses;
        let d = poses[to[m]].translation.vector - poses[st[m]].translation.vector;
        (d.norm() * 1e4).round() as u64
    }

    /// The pair an entry's edge tests (`None` for the start).
    fn edge_key(p: &Popped) -> Option<(usize, usize)> {
        p.from.map(|from| {
            let moving = usize::from(from[0] == p.to[0]);
            let (i, j) = (p.to[1 - moving], p.to[moving]);
            (i.min(j), i.max(j))
        })
    }

    /// Tests, in parallel, the untested edges of the next [`PREFETCH`]
    /// entries of `open` (popped and put back: the order of the search is
    /// unchanged, the answers only cached before they are asked for).
    fn prefetch(&mut self, open: &mut Open, closed: &HashSet<Stance>) {
        use rayon::prelude::*;
        let mut batch: Vec<Popped> = Vec::with_capacity(PREFETCH);
        while batch.len() < PREFETCH
            && let Some(p) = open.pop(|st, g, t, to| self.key(st, g, t, to))
        {
            batch.push(p);
        }
        let mut keys: Vec<(usize, usize)> = batch
            .iter()
            .filter(|p| !closed.contains(&p.to))
            .filter_map(Self::edge_key)
            .filter(|k| !self.tested.contains_key(k))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        if !keys.is_empty() {
            let pairs: Vec<(usize, usize, u64)> = keys.iter().map(|&k| self.oriented(k)).collect();
            self.see(pairs.iter().map(|p| p.0).collect());
            let this = &*self;
            let answers: Vec<Reach> = pairs.par_iter().map(|&p| this.test(p)).collect();
            self.tested.extend(keys.into_iter().zip(answers));
        }
        for p in batch {
            open.put_back(p);
        }
    }

    /// Lazy A* for the fewest steps from `start`: an edge is tested by the
    /// emptiness test only when the stance it reaches is popped.
    pub(super) fn route(&mut self, start: Stance) -> Option<Vec<Stance>> {
        let mut parent: HashMap<Stance, Stance> = HashMap::new();
        let mut closed: HashSet<Stance> = HashSet::new();
        let h0 = self.heuristic(start);
        let near0 = self.nearer_distance(start);
        let mut open = Open::new(start, (h0, h0, (near0 * 1e4).round() as u64, 0, 0));
        self.depth_cut = false;
        self.exhausted = false;
        loop {
            if open.is_empty() {
                break;
            }
            self.prefetch(&mut open, &closed);
            let Some(p) = open.pop(|st, g, t, to| self.key(st, g, t, to)) else {
                break;
            };
            let st = p.to;
            if closed.contains(&st) {
                continue;
            }
            if let Some(from) = p.from {
                let moving = usize::from(from[0] == st[0]);
                if !self.reachable(st[1 - moving], st[moving]) {
                    continue;
                }
                parent.insert(st, from);
            }
            closed.insert(st);
            self.expanded = closed.len();
            if self
                .pair_budget
                .is_some_and(|b| self.tested.len() - self.budget_from > b)
            {
                self.over_budget = true;
                return None;
            }
            if closed.len() > self.options.max_stances {
                self.exhausted = true;
                return None;
            }
            if self.is_goal(st) {
                let mut path = vec![st];
                while let Some(p) = parent.get(path.last().expect("non-empty")) {
                    path.push(*p);
                }
                path.reverse();
                return Some(path);
            }
            if p.g() >= self.max_steps {
                self.depth_cut = true;
                continue;
            }
            let codes = self.candidates(st, &closed);
            let (g, travel) = (p.g(), p.travel());
            let this = &*self;
            open.expand(st, g, travel, codes, |to| this.key(st, g, travel, to));
        }
        None
    }
}

/// Why the goal is out of reach of every climb, when a necessary condition
/// shows it: no chain of colliding beams from a start foothold's beam to
/// the goal's in which consecutive beams are within `reach` + 2·foot
/// height of each other (two footholds one step apart have their pivots
/// within `reach`, each `foot_height` off its face). Found through the
/// broad phase, beam by beam. `None` when such a chain exists.
pub(super) fn out_of_reach(graph: &Graph) -> Option<String> {
    let beams = &graph.s.beams;
    let gap = graph.reach + 2.0 * graph.robot.collision.foot_height + 1e-6;
    let goal = match &graph.s.goal {
        Goal::Beam(b) => *b,
        Goal::Foothold(_, h) => h.beam,
    };
    let mut seen = vec![false; beams.len()];
    let mut queue: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    for h in &graph.s.start {
        if !seen[h.beam] {
            seen[h.beam] = true;
            queue.push_back(h.beam);
        }
    }
    while let Some(i) = queue.pop_front() {
        if i == goal {
            return None;
        }
        let obb = *beams.obb(i);
        let mut around = obb;
        around.half_extents.add_scalar_mut(gap);
        for j in beams.touching(&around) {
            let j = j as usize;
            if !seen[j] && beams[j].collide && obb.distance(beams.obb(j)) <= gap {
                seen[j] = true;
                queue.push_back(j);
            }
        }
    }
    let joined = seen.iter().filter(|&&v| v).count();
    Some(format!(
        "proven out of reach: no chain of the {} beams joins the start to the goal with consecutive beams within one step's reach (footholds' pivots within 2·ψ_max + t = {:.1} cm, so beams within {gap:.1} cm); the start's chains reach {joined} beams",
        beams.len(),
        graph.reach
    ))
}

/// The distance (cm, ≥ 0) from a foot pivot at `p` to the goal, less the
/// pivot's height over a face (a foot on the goal is at 0).
pub(super) fn goal_distance(robot: &Robot, beams: &BeamSet, goal: &Goal, p: &Pose) -> f64 {
    let x = p.translation.vector;
    let d = match goal {
        Goal::Beam(b) => beams.obb(*b).distance_to_point(&x),
        Goal::Foothold(_, h) => (h.pose(robot, beams).translation.vector - x).norm(),
    };
    (d - robot.collision.foot_height - 1e-6).max(0.0)
}
