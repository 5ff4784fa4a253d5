//! Per-branch boundaries, internal barriers and connected components
//! (`docs/model.md`, "Workspace by inverse kinematics").

use std::num::NonZeroU32;

use crate::workspace::bitset::NodeSet;
use crate::workspace::grid::Grid;

/// Boundary nodes of one branch: reachable nodes with an in-grid face
/// neighbour (4 in 2D, 6 in 3D) that the branch does not reach. Neighbours
/// outside the grid are ignored, so the box edge is not a boundary.
pub fn boundary(grid: &Grid, reachable: &NodeSet) -> NodeSet {
    NodeSet::from_fn_par(grid.len(), |i| {
        let mut open = false;
        if reachable.contains(i) {
            grid.for_each_neighbour(i, true, |n| open |= !reachable.contains(n));
        }
        open
    })
}

/// Internal barriers of one branch: its boundary nodes whose every face
/// neighbour is reachable by some branch (`union`). The other boundary
/// nodes lie on the external boundary.
pub fn barrier(grid: &Grid, boundary: &NodeSet, union: &NodeSet) -> NodeSet {
    NodeSet::from_fn_par(grid.len(), |i| {
        let mut enclosed = boundary.contains(i);
        if enclosed {
            grid.for_each_neighbour(i, true, |n| enclosed &= union.contains(n));
        }
        enclosed
    })
}

/// The barrier nodes with a face neighbour in `undecided` (the certified
/// method's nodes neither proved unreachable nor found reachable): where
/// the barrier may be a gap in the proof rather than a wall.
pub(crate) fn uncertain(grid: &Grid, barrier: &NodeSet, undecided: &NodeSet) -> NodeSet {
    if undecided.count() == 0 {
        return NodeSet::new(grid.len());
    }
    NodeSet::from_fn_par(grid.len(), |i| {
        let mut next_to = false;
        if barrier.contains(i) {
            grid.for_each_neighbour(i, true, |n| next_to |= undecided.contains(n));
        }
        next_to
    })
}

/// Connected components of a branch's reachable nodes (8-connectivity in
/// 2D, 26 in 3D, and ±1 layer in a stack, as [`Grid::for_each_neighbour`]),
/// numbered 1 = largest (ties: the component with the lowest node first).
/// Returns the label of every node (`None`: unreachable; 1 = the largest
/// component) and the sizes, largest first.
///
/// Labelled by runs: the maximal runs of reachable nodes along p_x are
/// joined (union–find) with the runs of the neighbouring rows that touch
/// them, diagonally included (x ranges within one step) — one union per
/// pair of touching runs instead of a visit of every node's neighbours.
pub fn components(grid: &Grid, reachable: &NodeSet) -> (Vec<Option<NonZeroU32>>, Vec<usize>) {
    let nx = grid.dims()[0];
    let runs = Runs::of(reachable, nx, grid.len() / nx);
    let mut sets = UnionFind::new(runs.len());
    for row in 0..runs.first.len() - 1 {
        grid.for_each_neighbour_row(row, |other| {
            if other > row {
                runs.touching(row, other, |a, b| sets.union(a, b));
            }
        });
    }
    // Components in the order of their lowest node (runs are in node order).
    let mut id = vec![u32::MAX; runs.len()];
    let mut sizes: Vec<usize> = Vec::new();
    for r in 0..runs.len() {
        let root = sets.find(r);
        if id[root] == u32::MAX {
            id[root] = sizes.len() as u32;
            sizes.push(0);
        }
        id[r] = id[root];
        sizes[id[r] as usize] += runs.nodes[r].len();
    }
    // Relabel by decreasing size (stable: equal sizes keep discovery order).
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(sizes[k]));
    let mut rank = vec![0u32; sizes.len()];
    for (r, &k) in order.iter().enumerate() {
        rank[k] = r as u32 + 1;
    }
    let mut labels: Vec<Option<NonZeroU32>> = vec![None; grid.len()];
    for (r, nodes) in runs.nodes.iter().enumerate() {
        let label = NonZeroU32::new(rank[id[r] as usize]);
        labels[nodes.clone()].fill(label);
    }
    let sizes = order.iter().map(|&k| sizes[k]).collect();
    (labels, sizes)
}

/// The maximal runs of a node set along p_x, row by row.
struct Runs {
    /// Node indices of each run, in node order.
    nodes: Vec<std::ops::Range<usize>>,
    /// Index of the first run of each row, and the run count at the end.
    first: Vec<usize>,
    /// Nodes per row.
    nx: usize,
}

impl Runs {
    fn of(set: &NodeSet, nx: usize, rows: usize) -> Runs {
        let mut nodes: Vec<std::ops::Range<usize>> = Vec::new();
        let mut first = vec![0; rows + 1];
        let mut row = 0;
        for i in set.iter() {
            let r = i / nx;
            while row < r {
                row += 1;
                first[row] = nodes.len();
            }
            match nodes.last_mut() {
                Some(last) if last.end == i && i % nx != 0 => last.end += 1,
                _ => nodes.push(i..i + 1),
            }
        }
        while row < rows {
            row += 1;
            first[row] = nodes.len();
        }
        Runs { nodes, first, nx }
    }

    fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Calls `f` on every pair (a run of row `a`, a run of row `b`) whose
    /// p_x ranges are within one step of each other.
    fn touching(&self, a: usize, b: usize, mut f: impl FnMut(usize, usize)) {
        let x = |r: usize, row: usize| {
            let n = &self.nodes[r];
            (n.start - row * self.nx, n.end - 1 - row * self.nx)
        };
        let (mut i, mut j) = (self.first[a], self.first[b]);
        while i < self.first[a + 1] && j < self.first[b + 1] {
            let ((a0, a1), (b0, b1)) = (x(i, a), x(j, b));
            if b0 <= a1 + 1 && a0 <= b1 + 1 {
                f(i, j);
            }
            if a1 < b1 { i += 1 } else { j += 1 }
        }
    }
}

/// Disjoint sets over 0..n with path halving and union by size.
struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}
