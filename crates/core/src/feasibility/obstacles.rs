//! The structure and the hip in the kernel: which beams a box can reach at
//! all (bounding spheres, decided once per slice or per node), and the box
//! tests of the hip and of the beams for one posture.

use nalgebra::{Matrix3, Vector3};
use smallvec::SmallVec;

use crate::collision::Obb;
use crate::robot::Robot;
use crate::structure::{PENETRATION_DEPTH, Structure};

/// A short list of beam indices (ascending): the beams a box can reach.
/// Inline up to 8, so that a node near a few beams allocates nothing.
pub(crate) type BeamList = SmallVec<[u32; 8]>;

/// The beams of a slice and the radii within which the robot's boxes stay
/// around the feet pivots, whatever the posture.
#[derive(Debug, Clone)]
pub(crate) struct SlicePieces<'a> {
    structure: &'a Structure,
    /// Beams that body A can reach (within `body_reach` of foot A's pivot).
    body_a: Vec<u32>,
    /// Beams that the hip can reach from foot A's side.
    hip_a: Vec<u32>,
    /// Radius around a foot pivot that holds its leg's body box (cm).
    body_reach: f64,
    /// Radius around either foot pivot that holds the hip box (cm).
    hip_reach: f64,
    /// Radius around a foot pivot that holds the foot's box (cm).
    foot_reach: f64,
    /// Whether the hip box can reach a foot box at all.
    pub(crate) hip_meets_feet: bool,
}

/// The radii (cm) around a foot pivot that hold its leg's body box and the
/// hip box, for legs never longer than `psi_max`, and the hip's span from
/// a hip pivot.
fn reaches(robot: &Robot, psi_max: f64) -> (f64, f64, f64) {
    let c = &robot.collision;
    let body_half = 0.5 * c.body_width.hypot(c.body_depth);
    // The hip box spans t from hip pivot A (or B), ±h_h/2, ±d_h/2 across.
    let hip_span = robot
        .geometry
        .t
        .hypot(0.5 * c.hip_height.hypot(c.hip_depth));
    (psi_max.hypot(body_half), psi_max + hip_span, hip_span)
}

/// A radius (cm) around foot A's pivot that holds every box of the robot,
/// whatever the posture, for legs never longer than `psi_max`: the beams
/// farther than this from the fixed foot can never be met.
pub(crate) fn robot_reach(robot: &Robot, psi_max: f64) -> f64 {
    let (body_reach, hip_reach, _) = reaches(robot, psi_max);
    let foot = foot_reach(robot);
    // Foot B's pivot is at most ψ_max + t + ψ_max from foot A's; its own
    // boxes stay within the largest of these of it.
    let pivot_b = 2.0 * psi_max + robot.geometry.t;
    (pivot_b + foot.max(body_reach)).max(hip_reach)
}

/// The radius (cm) around a foot's pivot that holds the foot's box.
fn foot_reach(robot: &Robot) -> f64 {
    let c = &robot.collision;
    Vector3::new(0.5 * robot.geometry.p, c.foot_height, 0.5 * c.foot_depth).norm()
}

impl<'a> SlicePieces<'a> {
    /// The bounds of `structure` for `robot`, whose legs are never longer
    /// than `psi_max` (cm) nor shorter than `psi_min`.
    pub(crate) fn new(robot: &Robot, structure: &'a Structure, psi_min: f64, psi_max: f64) -> Self {
        let (body_reach, hip_reach, hip_span) = reaches(robot, psi_max);
        let foot_reach = foot_reach(robot);
        let origin = Vector3::zeros();
        SlicePieces {
            structure,
            body_a: structure.near(&origin, body_reach),
            hip_a: structure.near(&origin, hip_reach),
            body_reach,
            hip_reach,
            foot_reach,
            hip_meets_feet: psi_min - hip_span <= foot_reach,
        }
    }

    /// The beams foot B's box penetrates, and those its body and the hip
    /// can reach, at the node where foot B's pivot is at `position`.
    pub(crate) fn node(&self, position: &Vector3<f64>, foot_b: &Obb) -> NodePieces {
        let s = self.structure;
        if s.is_empty() {
            return NodePieces::default();
        }
        // One query of the tree at the largest radius; each list is the
        // beams within its own radius (foot B's box lies within
        // `foot_reach` of its pivot, so the beams it can penetrate too).
        let radius = self.hip_reach.max(self.body_reach).max(self.foot_reach);
        let mut near = BeamList::new();
        s.near_into(position, radius, &mut near);
        let beams = s.beams();
        let (mut body_b, mut hip) = (BeamList::new(), BeamList::new());
        let mut foot_b_blocked = false;
        for &k in &near {
            let beam = &beams[k as usize].1;
            let d = beam.distance_to_point(position);
            if d <= self.body_reach {
                body_b.push(k);
            }
            if d <= self.hip_reach && self.hip_a.binary_search(&k).is_ok() {
                hip.push(k);
            }
            foot_b_blocked = foot_b_blocked
                || (d <= self.foot_reach && foot_b.penetrates(beam, PENETRATION_DEPTH));
        }
        NodePieces {
            foot_b_blocked,
            body_b,
            hip,
        }
    }

    /// The beams (ascending) that any box of the robot can meet while foot
    /// B's pivot lies in the axis-aligned box `corners` (cm, {A}; lower and
    /// upper corner): those leg A's body and the hip reach from foot A, and
    /// those within reach of foot B's box and body anywhere in the block.
    pub(crate) fn near_block(&self, corners: [&Vector3<f64>; 2]) -> Vec<u32> {
        let s = self.structure;
        if s.is_empty() {
            return Vec::new();
        }
        let centre = 0.5 * (corners[0] + corners[1]);
        let half_diagonal = 0.5 * (corners[1] - corners[0]).norm();
        let mut out: Vec<u32> = self.body_a.iter().chain(&self.hip_a).copied().collect();
        let radius = self.body_reach.max(self.foot_reach) + half_diagonal;
        s.near_into(&centre, radius, &mut out);
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Whether a box penetrates one of the beams of `set`: each beam farther
    /// from the box's centre than its bounding radius is rejected first.
    #[inline]
    fn hits(&self, set: &[u32], b: &Obb) -> bool {
        let radius = b.bounding_radius();
        let beams = self.structure.beams();
        set.iter().any(|&k| {
            let beam = &beams[k as usize].1;
            beam.distance_to_point(&b.centre) <= radius && b.penetrates(beam, PENETRATION_DEPTH)
        })
    }
}

/// What [`SlicePieces::node`] decides once per node.
#[derive(Debug, Clone, Default)]
pub(crate) struct NodePieces {
    /// Foot B's box penetrates a beam: no posture is feasible.
    pub(crate) foot_b_blocked: bool,
    /// Beams that body B can reach.
    body_b: BeamList,
    /// Beams that the hip can reach.
    hip: BeamList,
}

impl NodePieces {
    /// Whether the hip box (built by `hip` only when needed) meets a foot,
    /// or a box of the robot penetrates a beam, for bodies `body_a`,
    /// `body_b`.
    #[inline]
    pub(crate) fn robot_hits(
        &self,
        slice: &SlicePieces,
        feet: [&Obb; 2],
        body_a: &Obb,
        body_b: &Obb,
        hip: impl FnOnce() -> Obb,
    ) -> bool {
        if slice.body_a.is_empty()
            && self.body_b.is_empty()
            && self.hip.is_empty()
            && !slice.hip_meets_feet
        {
            return false;
        }
        if slice.hits(&slice.body_a, body_a) || slice.hits(&self.body_b, body_b) {
            return true;
        }
        if self.hip.is_empty() && !slice.hip_meets_feet {
            return false;
        }
        let hip = hip();
        (slice.hip_meets_feet && feet.iter().any(|f| hip.intersects(f)))
            || slice.hits(&self.hip, &hip)
    }
}

/// The axes of the hip frame {H} from (cos θA, sin θA) and (cos αA, sin
/// αA): x along the hip link, y along hip axis A, z = x × y
/// (`docs/model.md`, "The hip as a body").
#[inline]
pub(crate) fn hip_axes(theta: [f64; 2], alpha: [f64; 2]) -> Matrix3<f64> {
    let ([ct, st], [ca, sa]) = (theta, alpha);
    Matrix3::new(ct * ca, -sa, st * ca, ct * sa, ca, st * sa, -st, 0.0, ct)
}
