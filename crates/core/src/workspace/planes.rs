//! The fast method over a volume or a stack, plane by plane: each plane of
//! nodes (one p_z of a volume, one orientation of a stack of planes) is
//! searched as the plain 2D slice at its p_z and orientation, starting from
//! the witnesses of the plane searched before it, carried over to this
//! plane's orientation (`docs/fast-method.md`, "Volumes and stacks").
//!
//! So plane p holds at least what the continuation of its neighbour
//! plane's witnesses reaches; its seeds are the slice's, and every node it
//! searches gets the slice's Monte-Carlo-matched budget.

use super::fast::fast_branch;
use super::fast_state::{Candidates, Start};
use super::grid::{Axis, Grid};
use super::{Options, Progress, Slice};
use crate::feasibility::BranchSetup;
use crate::feasibility::Witnesses;

/// One plane of a grid, searched as a 2D slice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plane {
    /// Index (in the whole grid) of the plane's first node; its nodes are
    /// the next `grid.len()` indices, in the plane grid's own order.
    pub start: usize,
    /// The plane's own grid: the whole grid's axes with p_z fixed at the
    /// plane's value in a volume, one layer.
    pub grid: Grid,
    /// The orientation layer of the stack the plane belongs to.
    pub layer: usize,
    /// The plane whose witnesses this one starts from (index in the list of
    /// [`planes`]), `None` for the first.
    pub from: Option<usize>,
}

/// The planes of `grid` in the order they are searched: p_z fastest (when
/// all three position axes are free), then the layer. Each starts from the
/// plane below it in p_z, the first plane of a layer from the first plane
/// of the layer before.
pub(crate) fn planes(grid: &Grid) -> Vec<Plane> {
    let [ax, ay, az] = grid.axes;
    let volume = ax.is_free() && ay.is_free() && az.is_free();
    let per_layer = if volume { az.n } else { 1 };
    let plane_len = grid.layer_len() / per_layer;
    let mut out = Vec::with_capacity(per_layer * grid.layers);
    for layer in 0..grid.layers {
        for iz in 0..per_layer {
            let axes = if volume {
                [ax, ay, Axis::fixed(az.value(iz))]
            } else {
                grid.axes
            };
            let index = out.len();
            let from = match (iz, layer) {
                (0, 0) => None,
                (0, _) => Some(index - per_layer),
                _ => Some(index - 1),
            };
            out.push(Plane {
                start: (layer * per_layer + iz) * plane_len,
                grid: Grid::new(axes),
                layer,
                from,
            });
        }
    }
    out
}

/// Whether the fast method searches `grid` plane by plane: a volume or a
/// stack.
pub(crate) fn by_plane(grid: &Grid) -> bool {
    planes(grid).len() > 1
}

/// The fast method over every plane of the slice for the branch of index
/// `b` (`setups`: one per layer). At each node of a plane the candidates,
/// taken where feasible, are: the `initial` witness (the robot alone's,
/// when the slice has a structure); then the witness of the same node of
/// the plane it starts from, carried to this plane's orientation
/// ([`crate::kinematics::Decision::carried`]: leg B's body and the hip kept where they were);
/// across a change of orientation, that witness as it is as well (leg B's
/// joints kept). With `initial`, only the nodes where it has a witness are
/// searched (among obstacles the robot reaches no node it does not reach
/// alone); `geometric`: its witnesses are the same structure's without
/// gravity, tested for statics alone.
pub(crate) fn fast_by_plane(
    setups: &[BranchSetup],
    slice: &Slice,
    b: usize,
    options: &Options,
    (initial, geometric): (Option<&Witnesses>, bool),
    progress: &dyn Progress,
) -> Witnesses {
    let planes = planes(&slice.grid);
    let mut out = Witnesses::new(slice.grid.len());
    for plane in &planes {
        // The robot alone's witnesses (or the same structure's without
        // gravity): the first candidates, and the nodes searched.
        let within = initial.map(|w| Candidates {
            geometric,
            ..Candidates::at(w, plane.start)
        });
        let mut candidates: Vec<Candidates> = within.into_iter().collect();
        let source = plane.from.map(|p| {
            let source = &planes[p];
            let turn = (source.layer != plane.layer).then(|| {
                let from = *slice.layer_rotation(source.layer).matrix();
                (from, *slice.layer_rotation(plane.layer).matrix())
            });
            (source.start, turn)
        });
        if let Some((start, turn)) = source {
            candidates.push(Candidates {
                turn,
                ..Candidates::at(&out, start)
            });
            if turn.is_some() {
                candidates.push(Candidates::at(&out, start));
            }
        }
        let start = Start {
            candidates: &candidates,
            first: plane.start,
            within,
        };
        let found = fast_branch(
            &setups[plane.layer],
            &plane.grid,
            b,
            options,
            &start,
            progress,
        );
        for i in 0..plane.grid.len() {
            if let Some(x) = found.get(i) {
                out.set(plane.start + i, x);
            }
        }
    }
    out
}
