//! The graph a plan is searched on: states (node, branch) — the node with its
//! layer — linked to the neighbours of the components' connectivity within
//! a branch, and to the other branch at each branch change.
//!
//! Edge cost, into state t: (|Δp| in cm + `gamma_cost_per_deg`·|Δγ|)·(1 +
//! `clearance_weight`·(m − d_t)/m) where d_t < m is t's distance in steps to
//! the nearest boundary or barrier node of its branch, m =
//! `clearance_nodes`; a branch change costs `branch_change_cost` cm. The
//! heuristic |p − p_goal| + `gamma_cost_per_deg`·|γ − γ_goal| never exceeds
//! the cost left, so A* returns a shortest path.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet, VecDeque};

use nalgebra::Vector3;

use super::PlanOptions;
use crate::workspace::Workspace;

/// A state of the graph: branch index `b` (into [`Workspace::branches`])
/// and grid node `i`, packed as b·N + i.
pub(crate) type State = usize;

/// The planning graph over a workspace.
pub(crate) struct StateGraph<'a> {
    pub ws: &'a Workspace,
    options: PlanOptions,
    /// Per branch, per node: steps to the nearest boundary or barrier node,
    /// capped at the margin.
    clearance: Vec<Vec<u8>>,
    /// Branch changes by state: the other branch's state and the index in
    /// [`Workspace::branch_changes`].
    changes: HashMap<State, Vec<(State, usize)>>,
    /// Edges the follower found closed, both directions.
    removed: HashSet<(State, State)>,
    /// States the follower could not enter: closed to every edge.
    closed: HashSet<State>,
}

/// A heap entry ordered by estimated total cost, then state (deterministic).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    state: State,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the smallest f first.
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.state.cmp(&self.state))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Where a search goes: a set of goal states and the goal pose for the
/// heuristic (`gamma_deg` `None`: any orientation).
pub(crate) struct Goal {
    pub states: HashSet<State>,
    pub position: Vector3<f64>,
    pub gamma_deg: Option<f64>,
}

impl<'a> StateGraph<'a> {
    /// The graph of `ws`, with the clearance of every branch.
    pub(crate) fn new(ws: &'a Workspace, options: &PlanOptions) -> Self {
        let n = ws.slice.grid.len();
        let clearance = ws
            .branches
            .iter()
            .map(|b| clearance(ws, b, options.clearance_nodes))
            .collect();
        let mut changes: HashMap<State, Vec<(State, usize)>> = HashMap::new();
        for (k, c) in ws.branch_changes.iter().enumerate() {
            let [a, b] = c.branches.map(|b| b * n + c.node);
            changes.entry(a).or_default().push((b, k));
            changes.entry(b).or_default().push((a, k));
        }
        StateGraph {
            ws,
            options: *options,
            clearance,
            changes,
            removed: HashSet::new(),
            closed: HashSet::new(),
        }
    }

    /// Nodes per branch.
    pub(crate) fn nodes(&self) -> usize {
        self.ws.slice.grid.len()
    }

    /// The state of node `i` on branch `b`.
    pub(crate) fn state(&self, b: usize, i: usize) -> State {
        b * self.nodes() + i
    }

    /// (branch, node) of a state.
    pub(crate) fn split(&self, s: State) -> (usize, usize) {
        (s / self.nodes(), s % self.nodes())
    }

    /// Whether the state's node is reachable on its branch.
    pub(crate) fn is_open(&self, s: State) -> bool {
        let (b, i) = self.split(s);
        self.ws.branches[b].reachable.contains(i)
    }

    /// Closes the edge between `a` and `b` (both directions).
    pub(crate) fn remove_edge(&mut self, a: State, b: State) {
        self.removed.insert((a, b));
        self.removed.insert((b, a));
    }

    /// Closes state `s` to every edge into it.
    pub(crate) fn close_state(&mut self, s: State) {
        self.closed.insert(s);
    }

    /// The branch change behind the edge `a` → `b`, if it is one.
    pub(crate) fn change_between(&self, a: State, b: State) -> Option<usize> {
        self.changes
            .get(&a)?
            .iter()
            .find(|(t, _)| *t == b)
            .map(|(_, k)| *k)
    }

    /// γ of a state's layer (degrees).
    fn gamma(&self, i: usize) -> f64 {
        let grid = &self.ws.slice.grid;
        self.ws.slice.gamma_deg(grid.layer(i))
    }

    /// The cost of moving between the poses of nodes `i` and `j` without the
    /// clearance factor: cm plus the cost of turning.
    fn motion_cost(&self, i: usize, j: usize) -> f64 {
        let grid = &self.ws.slice.grid;
        let dp = (grid.position(i) - grid.position(j)).norm();
        let dg = self
            .ws
            .slice
            .gamma_change(self.gamma(i), self.gamma(j))
            .abs();
        dp + self.options.gamma_cost_per_deg * dg
    }

    /// The clearance factor of entering state `s` (≥ 1).
    fn clearance_factor(&self, s: State) -> f64 {
        let (b, i) = self.split(s);
        let m = self.options.clearance_nodes;
        if m == 0 {
            return 1.0;
        }
        let d = usize::from(self.clearance[b][i]).min(m);
        1.0 + self.options.clearance_weight * (m - d) as f64 / m as f64
    }

    /// Calls `f(t, cost)` on every open edge out of state `s`.
    fn for_each_edge(&self, s: State, mut f: impl FnMut(State, f64)) {
        let (b, i) = self.split(s);
        let reachable = &self.ws.branches[b].reachable;
        let grid = &self.ws.slice.grid;
        grid.for_each_neighbour(i, false, |j| {
            let t = self.state(b, j);
            if reachable.contains(j) && !self.closed.contains(&t) && !self.removed.contains(&(s, t))
            {
                f(t, self.motion_cost(i, j) * self.clearance_factor(t));
            }
        });
        if let Some(list) = self.changes.get(&s) {
            for &(t, _) in list {
                if !self.closed.contains(&t) && !self.removed.contains(&(s, t)) {
                    f(t, self.options.branch_change_cost);
                }
            }
        }
    }

    /// A lower bound of the cost from state `s` to the goal.
    fn heuristic(&self, s: State, goal: &Goal) -> f64 {
        let (_, i) = self.split(s);
        let dp = (self.ws.slice.grid.position(i) - goal.position).norm();
        let dg = goal
            .gamma_deg
            .map_or(0.0, |g| self.ws.slice.gamma_change(self.gamma(i), g).abs());
        dp + self.options.gamma_cost_per_deg * dg
    }

    /// The cheapest path from any of `starts` to a goal state, with its cost:
    /// A* with the heuristic, or Dijkstra without (`astar` false; the
    /// same cost, for checking).
    pub(crate) fn shortest(
        &self,
        starts: &[State],
        goal: &Goal,
        astar: bool,
    ) -> Option<(Vec<State>, f64)> {
        let mut g: HashMap<State, f64> = HashMap::new();
        let mut parent: HashMap<State, State> = HashMap::new();
        let mut heap = BinaryHeap::new();
        let h = |s: State| if astar { self.heuristic(s, goal) } else { 0.0 };
        for &s in starts {
            if self.is_open(s) {
                g.insert(s, 0.0);
                heap.push(Entry { f: h(s), state: s });
            }
        }
        let mut closed: HashSet<State> = HashSet::new();
        while let Some(Entry { state: s, .. }) = heap.pop() {
            if !closed.insert(s) {
                continue;
            }
            if goal.states.contains(&s) {
                let cost = g[&s];
                let mut path = vec![s];
                let mut cur = s;
                while let Some(&p) = parent.get(&cur) {
                    path.push(p);
                    cur = p;
                }
                path.reverse();
                return Some((path, cost));
            }
            let gs = g[&s];
            self.for_each_edge(s, |t, c| {
                if closed.contains(&t) {
                    return;
                }
                let gt = gs + c;
                if g.get(&t).is_none_or(|&old| gt < old) {
                    g.insert(t, gt);
                    parent.insert(t, s);
                    heap.push(Entry {
                        f: gt + h(t),
                        state: t,
                    });
                }
            });
        }
        None
    }
}

/// Steps from every reachable node of branch `b` to its nearest boundary or
/// barrier node (breadth-first, the components' connectivity), capped at
/// `margin`.
fn clearance(ws: &Workspace, b: &crate::workspace::BranchWorkspace, margin: usize) -> Vec<u8> {
    let grid = &ws.slice.grid;
    let cap = margin.min(u8::MAX as usize) as u8;
    let mut d = vec![cap; grid.len()];
    if cap == 0 {
        return d;
    }
    let mut queue = VecDeque::new();
    for i in b.boundary.iter().chain(b.barrier.iter()) {
        if d[i] != 0 {
            d[i] = 0;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        let next = d[i] + 1;
        if next >= cap {
            continue;
        }
        grid.for_each_neighbour(i, false, |j| {
            if b.reachable.contains(j) && d[j] > next {
                d[j] = next;
                queue.push_back(j);
            }
        });
    }
    d
}

#[cfg(test)]
mod tests {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::robot::Robot;
    use crate::scene::Scene;
    use crate::workspace::Sweep;

    fn small(scene: Scene, n: [usize; 3]) -> Workspace {
        let mut slice = scene.slice.clone();
        for (axis, n) in slice.grid.axes.iter_mut().zip(n) {
            if axis.is_free() {
                axis.n = n;
            }
        }
        crate::workspace::compute(&Robot::default(), &slice, &scene.options()).unwrap()
    }

    /// A* and Dijkstra find routes of the same cost (or none) between
    /// random states: a plane, a wrapping stack, and a volume whose
    /// branches meet at p_z = ±t.
    #[test]
    fn astar_costs_equal_dijkstras_on_small_grids() {
        let e1 = Scene::example(1).unwrap();
        let mut stack = e1.clone();
        stack.slice = stack.slice.with_sweep(Some(
            Sweep::new(nalgebra::Vector3::z(), -180.0, 180.0, 12, "sweep").unwrap(),
        ));
        let lift = Scene::from_toml_str(
            include_str!("../../../../assets/scenes/example1_lift.toml"),
            "example1_lift.toml",
        )
        .unwrap();
        let cases = [
            small(e1, [31, 21, 1]),
            small(stack, [21, 15, 1]),
            small(lift, [21, 15, 7]),
        ];
        let options = PlanOptions::default();
        let mut rng = SmallRng::seed_from_u64(11);
        for ws in &cases {
            let graph = StateGraph::new(ws, &options);
            let open: Vec<State> = (0..ws.branches.len() * graph.nodes())
                .filter(|&s| graph.is_open(s))
                .collect();
            let mut found = 0;
            for _ in 0..40 {
                let s = open[rng.random_range(0..open.len())];
                let t = open[rng.random_range(0..open.len())];
                let (_, j) = graph.split(t);
                let goal = Goal {
                    states: [t].into_iter().collect(),
                    position: ws.slice.grid.position(j),
                    gamma_deg: Some(ws.slice.gamma_deg(ws.slice.grid.layer(j))),
                };
                let a = graph.shortest(&[s], &goal, true);
                let d = graph.shortest(&[s], &goal, false);
                match (a, d) {
                    (Some((pa, ca)), Some((pd, cd))) => {
                        assert!(
                            (ca - cd).abs() <= 1e-9 * ca.max(1.0),
                            "A* {ca} vs Dijkstra {cd}"
                        );
                        assert_eq!((pa[0], *pa.last().unwrap()), (s, t));
                        assert_eq!((pd[0], *pd.last().unwrap()), (s, t));
                        found += 1;
                    }
                    (None, None) => {}
                    (a, d) => panic!("A* {:?} vs Dijkstra {:?}", a.map(|x| x.1), d.map(|x| x.1)),
                }
            }
            assert!(found > 0);
        }
    }
}
