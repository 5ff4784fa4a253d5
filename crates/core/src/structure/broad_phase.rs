//! The structure's broad phase: a bounding volume hierarchy (parry's
//! [`Bvh`]) over the beams' axis-aligned bounding boxes, so that a query
//! around a point or a box of the robot visits the few beams near it, not
//! every beam of a bridge. Every answer is exact: the tree only proposes
//! candidates, each confirmed by the same test a linear scan applies
//! (`crates/core/src/tests/broad_phase.rs` compares the two on random structures).

use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};

use crate::collision::Obb;

/// At most this many boxes are scanned one by one instead of through a
/// tree: a stance's structure holds the few beams near its fixed foot, and
/// a traversal of a small tree costs more than the scan.
const LINEAR_LEAVES: usize = 16;

/// A BVH over a list of boxes (beams), indexed as the list (a plain scan
/// of their bounding boxes for at most [`LINEAR_LEAVES`]).
#[derive(Clone, Default)]
pub(crate) struct BeamTree {
    bvh: Option<Bvh>,
    /// The boxes' bounding boxes, kept for a small list.
    small: Vec<Aabb>,
    len: usize,
}

impl std::fmt::Debug for BeamTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "BeamTree({} boxes)", self.len)
    }
}

/// The axis-aligned bounding box of `b` (cm, in `b`'s frame).
fn aabb_of(b: &Obb) -> Aabb {
    let half = b.axes.abs() * b.half_extents;
    Aabb::new(Point3::from(b.centre - half), Point3::from(b.centre + half))
}

/// The distance (cm) from `p` to the axis-aligned box `a` (0 inside).
fn aabb_distance(a: &Aabb, p: &Vector3<f64>) -> f64 {
    let below = a.mins.coords - p;
    let above = p - a.maxs.coords;
    below.sup(&above).map(|v| v.max(0.0)).norm()
}

impl BeamTree {
    /// The tree of `boxes` (leaf k is `boxes[k]`).
    pub(crate) fn new<'a>(boxes: impl IntoIterator<Item = &'a Obb>) -> Self {
        let leaves: Vec<Aabb> = boxes.into_iter().map(aabb_of).collect();
        let len = leaves.len();
        if len <= LINEAR_LEAVES {
            return BeamTree {
                bvh: None,
                small: leaves,
                len,
            };
        }
        BeamTree {
            bvh: Some(Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves)),
            small: Vec::new(),
            len,
        }
    }

    /// Pushes onto `out`, in ascending order, the indices k of the boxes
    /// with `keep(k)` among those whose bounding box lies within `radius`
    /// (cm) of `point`: a superset of the boxes within `radius` of it,
    /// confirmed by `keep`.
    pub(crate) fn near_into(
        &self,
        point: &Vector3<f64>,
        radius: f64,
        keep: impl Fn(usize) -> bool,
        out: &mut impl Extend<u32>,
    ) {
        let Some(bvh) = &self.bvh else {
            let near = |k: &usize| aabb_distance(&self.small[*k], point) <= radius && keep(*k);
            out.extend((0..self.len).filter(near).map(|k| k as u32));
            return;
        };
        let mut found: smallvec::SmallVec<[u32; 16]> = bvh
            .leaves(|n| aabb_distance(&n.aabb(), point) <= radius)
            .filter(|&k| keep(k as usize))
            .collect();
        found.sort_unstable();
        out.extend(found);
    }

    /// The indices, ascending, of the boxes whose bounding box meets that
    /// of `b`: a superset of the boxes `b` meets.
    pub(crate) fn touching(&self, b: &Obb) -> smallvec::SmallVec<[u32; 16]> {
        let a = aabb_of(b);
        let Some(bvh) = &self.bvh else {
            let meets = |k: &usize| self.small[*k].intersects(&a);
            return (0..self.len).filter(meets).map(|k| k as u32).collect();
        };
        let mut found: smallvec::SmallVec<[u32; 16]> = bvh.intersect_aabb(&a).collect();
        found.sort_unstable();
        found
    }
}
