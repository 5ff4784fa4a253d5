//! The structure and the hip in the kernel: which beams a box can reach at
//! all (bounding spheres, decided once per slice or per node), and the box
//! tests of the hip and of the beams for one posture.

use nalgebra::{Matrix3, Vector3};

use crate::collision::Obb;
use crate::robot::Robot;
use crate::structure::{PENETRATION_DEPTH, Structure};

/// The beams of a slice and the radii within which the robot's boxes stay
/// around the feet pivots, whatever the posture.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SlicePieces<'a> {
    beams: &'a [(String, Obb)],
    /// Beams that body A can reach (within `body_reach` of foot A's pivot).
    body_a: u64,
    /// Beams that the hip can reach from foot A's side.
    hip_a: u64,
    /// Radius around a foot pivot that holds its leg's body box (cm).
    body_reach: f64,
    /// Radius around either foot pivot that holds the hip box (cm).
    hip_reach: f64,
    /// Whether the hip box can reach a foot box at all.
    pub(crate) hip_meets_feet: bool,
}

impl<'a> SlicePieces<'a> {
    /// The bounds of `structure` for `robot`, whose legs are never longer
    /// than `psi_max` (cm) nor shorter than `psi_min`.
    pub(crate) fn new(robot: &Robot, structure: &'a Structure, psi_min: f64, psi_max: f64) -> Self {
        let c = &robot.collision;
        let body_half = 0.5 * c.body_width.hypot(c.body_depth);
        let body_reach = psi_max.hypot(body_half);
        // The hip box spans t from hip pivot A (or B), ±h_h/2, ±d_h/2 across.
        let hip_span = robot
            .geometry
            .t
            .hypot(0.5 * c.hip_height.hypot(c.hip_depth));
        let hip_reach = psi_max + hip_span;
        // A foot box lies within this of its pivot.
        let foot_reach =
            Vector3::new(0.5 * robot.geometry.p, c.foot_height, 0.5 * c.foot_depth).norm();
        let origin = Vector3::zeros();
        let within = |r: f64| mask(structure.beams(), |b| b.distance_to_point(&origin) <= r);
        SlicePieces {
            beams: structure.beams(),
            body_a: within(body_reach),
            hip_a: within(hip_reach),
            body_reach,
            hip_reach,
            hip_meets_feet: psi_min - hip_span <= foot_reach,
        }
    }

    /// The beams foot B's box penetrates, and those its body and the hip
    /// can reach, at the node where foot B's pivot is at `position`.
    pub(crate) fn node(&self, position: &Vector3<f64>, foot_b: &Obb) -> NodePieces {
        let near = |r: f64| mask(self.beams, |b| b.distance_to_point(position) <= r);
        NodePieces {
            foot_b_blocked: self
                .beams
                .iter()
                .any(|(_, b)| foot_b.penetrates(b, PENETRATION_DEPTH)),
            body_b: near(self.body_reach),
            hip: near(self.hip_reach) & self.hip_a,
        }
    }

    /// Whether a box penetrates one of the beams of `set`: each beam farther
    /// from the box's centre than its bounding radius is rejected first.
    #[inline]
    fn hits(&self, set: u64, b: &Obb) -> bool {
        let radius = b.bounding_radius();
        bits(set).any(|k| {
            let beam = &self.beams[k].1;
            beam.distance_to_point(&b.centre) <= radius && b.penetrates(beam, PENETRATION_DEPTH)
        })
    }
}

/// What [`SlicePieces::node`] decides once per node.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodePieces {
    /// Foot B's box penetrates a beam: no posture is feasible.
    pub(crate) foot_b_blocked: bool,
    /// Beams that body B can reach.
    body_b: u64,
    /// Beams that the hip can reach.
    hip: u64,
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
        if slice.body_a == 0 && self.body_b == 0 && self.hip == 0 && !slice.hip_meets_feet {
            return false;
        }
        if slice.hits(slice.body_a, body_a) || slice.hits(self.body_b, body_b) {
            return true;
        }
        if self.hip == 0 && !slice.hip_meets_feet {
            return false;
        }
        let hip = hip();
        (slice.hip_meets_feet && feet.iter().any(|f| hip.intersects(f)))
            || slice.hits(self.hip, &hip)
    }
}

/// The beams of `beams` for which `keep` holds, one bit each.
fn mask(beams: &[(String, Obb)], keep: impl Fn(&Obb) -> bool) -> u64 {
    beams
        .iter()
        .enumerate()
        .filter(|(_, (_, b))| keep(b))
        .fold(0, |m, (k, _)| m | 1 << k)
}

/// The indices of the set bits of `m`.
fn bits(mut m: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let k = m.trailing_zeros() as usize;
            m &= m - 1;
            k
        })
    })
}

/// The axes of the hip frame {H} from (cos θA, sin θA) and (cos αA, sin
/// αA): x along the hip link, y along hip axis A, z = x × y
/// (`docs/model.md`, "The hip as a body").
#[inline]
pub(crate) fn hip_axes(theta: [f64; 2], alpha: [f64; 2]) -> Matrix3<f64> {
    let ([ct, st], [ca, sa]) = (theta, alpha);
    Matrix3::new(ct * ca, -sa, st * ca, ct * sa, ca, st * sa, -st, 0.0, ct)
}
