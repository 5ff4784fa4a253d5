//! The stance graph of a climb (`search.rs`): footholds, their poses
//! and distances to the goal, the lazy A* over stances, the emptiness
//! tests of foothold pairs (cached, in parallel), and the proof that a
//! goal is out of reach when no chain of plausible footholds gets there.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

use super::face::Foothold;
use super::file::{ClimbStructure, Foot, Goal};
use super::search::ClimbOptions;
use super::stance::{Reach, certify_reach, foothold_reach};
use crate::kinematics::Pose;
use crate::robot::Robot;

/// A stance: the footholds (indices) of the physical feet A and B.
pub(super) type Stance = [usize; 2];

/// Entries whose edges are tested together, in parallel.
const PREFETCH: usize = 32;

/// The search's state: the footholds, their poses and distances to the
/// goal, the tested pairs, the edges whose motion failed.
pub(super) struct Graph<'a> {
    pub(super) robot: &'a Robot,
    pub(super) s: &'a ClimbStructure,
    pub(super) holds: Vec<Foothold>,
    pub(super) poses: Vec<Pose>,
    /// Each foothold's pivot's distance to the goal, less the pivot's
    /// height over a face (cm, ≥ 0).
    pub(super) to_goal: Vec<f64>,
    pub(super) reach: f64,
    /// The longest leg, ψ_max (cm).
    pub(super) psi_max: f64,
    pub(super) options: &'a ClimbOptions,
    /// The tested pairs (lower index first) and what the test found.
    pub(super) tested: HashMap<(usize, usize), Reach>,
    pub(super) failed: HashSet<(Stance, Stance)>,
    /// Whether the last search stopped at [`ClimbOptions::max_stances`].
    pub(super) exhausted: bool,
    /// Whether the last search left a stance unexpanded at
    /// [`ClimbOptions::max_steps`].
    pub(super) depth_cut: bool,
    /// Stances the last search expanded.
    pub(super) expanded: usize,
}

/// An entry of the open list: f = g + h, then h (deeper first among
/// equals), then the moving feet's travel so far (µm: the shorter motion
/// first among routes of as many steps), g, the stance and the one it is
/// reached from.
type Entry = Reverse<(usize, usize, u64, usize, Stance, Option<Stance>)>;

impl Graph<'_> {
    /// Whether foothold `j` is reachable by the moving foot while the other
    /// holds on `i`: the emptiness test at their relative pose, cached for
    /// the unordered pair (the role swap makes it symmetric).
    fn reachable(&mut self, i: usize, j: usize) -> bool {
        let key = (i.min(j), i.max(j));
        if let Some(&r) = self.tested.get(&key) {
            return r == Reach::Reachable;
        }
        let r = self.test(key);
        self.tested.insert(key, r);
        r == Reach::Reachable
    }

    /// The emptiness test of the pair `key` (the lower index fixed),
    /// seeded by the pair.
    fn test(&self, key: (usize, usize)) -> Reach {
        let (a, b) = (&self.poses[key.0], &self.poses[key.1]);
        let seed = self.options.pair_seed(key.0, key.1);
        foothold_reach(self.robot, &self.s.beams, a, b, self.options.samples, seed)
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
        let this = &*self;
        let answers: Vec<((usize, usize), Reach)> = todo
            .into_par_iter()
            .map(|k| {
                let (a, b) = (&this.poses[k.0], &this.poses[k.1]);
                (k, certify_reach(this.robot, &this.s.beams, a, b, &options))
            })
            .collect();
        let found = answers.iter().filter(|a| a.1 == Reach::Reachable).count();
        self.tested.extend(answers);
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
    pub(super) fn plausible(&self, a: &Pose, b: &Pose) -> bool {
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

    /// How far (µm) the moving foot's origin goes from stance `st` to `to`.
    fn travel_um(&self, st: Stance, to: Stance) -> u64 {
        let m = usize::from(st[0] == to[0]);
        let d = self.poses[to[m]].translation.vector - self.poses[st[m]].translation.vector;
        (d.norm() * 1e4).round() as u64
    }

    /// The pair an entry's edge tests (`None` for the start).
    fn edge_key(entry: &Entry) -> Option<(usize, usize)> {
        let Reverse((_, _, _, _, st, from)) = entry;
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
            .filter(|e| !closed.contains(&e.0.4))
            .filter_map(|e| untested(self, e))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let this = &*self;
        let answers: Vec<Reach> = keys.par_iter().map(|&k| this.test(k)).collect();
        self.tested.extend(keys.into_iter().zip(answers));
        open.extend(batch);
    }

    /// Lazy A* for the fewest steps from `start`: an edge is tested by the
    /// emptiness test only when the stance it reaches is popped.
    pub(super) fn route(&mut self, start: Stance) -> Option<Vec<Stance>> {
        let mut parent: HashMap<Stance, Stance> = HashMap::new();
        let mut closed: HashSet<Stance> = HashSet::new();
        let h0 = self.heuristic(start);
        let mut open: BinaryHeap<Entry> = BinaryHeap::from([Reverse((h0, h0, 0, 0, start, None))]);
        self.depth_cut = false;
        loop {
            self.prefetch(&mut open, &closed);
            let Some(Reverse((_, _, travel, g, st, from))) = open.pop() else {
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
            self.expanded = closed.len();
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
            if g >= self.options.max_steps {
                self.depth_cut = true;
                continue;
            }
            for to in self.candidates(st) {
                if !closed.contains(&to) {
                    let h = self.heuristic(to);
                    let t = travel + self.travel_um(st, to);
                    open.push(Reverse((g + 1 + h, h, t, g + 1, to, Some(st))));
                }
            }
        }
        None
    }
}

/// Why the goal is out of reach of every climb, when a necessary condition
/// shows it: no chain of footholds from a start foothold to one on the goal
/// in which consecutive footholds pass [`Graph::plausible`] (every step
/// moves a foot to a foothold plausible from the other's). `None` when
/// such a chain exists.
pub(super) fn out_of_reach(graph: &Graph) -> Option<String> {
    let n = graph.holds.len();
    let mut seen = vec![false; n];
    let mut queue: std::collections::VecDeque<usize> = [0, 1].into_iter().collect();
    seen[0] = true;
    seen[1] = true;
    while let Some(i) = queue.pop_front() {
        let on_goal = match &graph.s.goal {
            Goal::Beam(b) => graph.holds[i].beam == *b,
            Goal::Foothold(_, h) => graph.holds[i] == *h,
        };
        if on_goal {
            return None;
        }
        for (j, (seen_j, pose)) in seen.iter_mut().zip(&graph.poses).enumerate() {
            if !*seen_j && graph.plausible(&graph.poses[i], pose) {
                *seen_j = true;
                queue.push_back(j);
            }
        }
    }
    let joined = seen.iter().filter(|&&v| v).count();
    Some(format!(
        "proven out of reach: no chain of the {n} footholds joins the start to the goal with consecutive footholds within one step's reach (pivots within 2·ψ_max + t = {:.1} cm, each within ψ_max + t of the other leg's plane); the start's chains reach {joined} footholds",
        graph.reach
    ))
}

/// The distance (cm, ≥ 0) from a foot pivot at `p` to the goal, less the
/// pivot's height over a face (a foot on the goal is at 0).
pub(super) fn goal_distance(robot: &Robot, s: &ClimbStructure, p: &Pose) -> f64 {
    let x = p.translation.vector;
    let d = match &s.goal {
        Goal::Beam(b) => s.beams[*b].obb().distance_to_point(&x),
        Goal::Foothold(_, h) => (h.pose(robot, &s.beams).translation.vector - x).norm(),
    };
    (d - robot.collision.foot_height - 1e-6).max(0.0)
}
