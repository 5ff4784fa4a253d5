//! Per-branch boundaries, internal barriers and connected components
//! (`docs/model.md`, "Workspace by inverse kinematics").

use std::collections::VecDeque;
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
pub fn uncertain(grid: &Grid, barrier: &NodeSet, undecided: &NodeSet) -> NodeSet {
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
/// 2D, 26 in 3D), numbered 1 = largest (ties: lowest first node first).
/// Returns the label of every node (`None`: unreachable; 1 = the largest
/// component) and the sizes, largest first.
pub fn components(grid: &Grid, reachable: &NodeSet) -> (Vec<Option<NonZeroU32>>, Vec<usize>) {
    let mut labels: Vec<Option<NonZeroU32>> = vec![None; grid.len()];
    let mut sizes = Vec::new();
    let mut queue = VecDeque::new();
    for start in reachable.iter() {
        if labels[start].is_some() {
            continue;
        }
        let label = NonZeroU32::new(sizes.len() as u32 + 1);
        labels[start] = label;
        queue.push_back(start);
        let mut size = 0;
        while let Some(i) = queue.pop_front() {
            size += 1;
            grid.for_each_neighbour(i, false, |n| {
                if labels[n].is_none() && reachable.contains(n) {
                    labels[n] = label;
                    queue.push_back(n);
                }
            });
        }
        sizes.push(size);
    }
    // Relabel by decreasing size (stable: equal sizes keep discovery order).
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(sizes[k]));
    let mut new_label = vec![0u32; sizes.len() + 1];
    for (rank, &k) in order.iter().enumerate() {
        new_label[k + 1] = rank as u32 + 1;
    }
    for l in labels.iter_mut() {
        *l = l.and_then(|v| NonZeroU32::new(new_label[v.get() as usize]));
    }
    let sizes = order.iter().map(|&k| sizes[k]).collect();
    (labels, sizes)
}
