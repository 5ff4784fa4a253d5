//! Leg interference (paper Section 4.1): each leg is the union of a foot box
//! and a body box (which encloses the central body and the actuators); the
//! legs interfere when a box of leg A intersects a box of leg B. Touching
//! counts as interference. Boxes are in frame {A}, sizes in cm.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::details::{distance_cuboid_cuboid, intersection_test_cuboid_cuboid};
use parry3d_f64::shape::Cuboid;

use crate::kinematics::{Pose, Posture, forward};
use crate::robot::Robot;

/// The four collision boxes of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// Foot A's box (fixed to the climbed surface).
    FootA,
    /// Leg A's body box, from foot A's pivot to hip pivot A.
    BodyA,
    /// Foot B's box (the moving foot).
    FootB,
    /// Leg B's body box.
    BodyB,
}

impl Part {
    /// Snake-case name used in outputs and entity paths (`foot_a`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Part::FootA => "foot_a",
            Part::BodyA => "body_a",
            Part::FootB => "foot_b",
            Part::BodyB => "body_b",
        }
    }
}

/// An inter-leg pair of boxes: (part of leg A, part of leg B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Pair(pub Part, pub Part);

impl Pair {
    /// The four pairs tested, in the order of `MODEL.md`.
    pub const ALL: [Pair; 4] = [
        Pair(Part::FootA, Part::FootB),
        Pair(Part::FootA, Part::BodyB),
        Pair(Part::BodyA, Part::FootB),
        Pair(Part::BodyA, Part::BodyB),
    ];

    /// Name such as `body_a/foot_b`.
    pub fn name(&self) -> String {
        format!("{}/{}", self.0.name(), self.1.name())
    }
}

/// Boxes closer than this (cm) count as touching, i.e. interfering.
pub const TOUCH_TOLERANCE: f64 = 1e-9;

/// An oriented box in frame {A}: pose of its centre and half-extents (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Centre and axes of the box in {A}.
    pub pose: Isometry3<f64>,
    /// Half-extents along the box's own axes (cm).
    pub half_extents: Vector3<f64>,
}

impl OrientedBox {
    /// Radius of the sphere about the centre that encloses the box (cm).
    pub fn bounding_radius(&self) -> f64 {
        self.half_extents.norm()
    }

    /// Whether the two boxes intersect or touch (parry's full SAT test, with
    /// a bounding-sphere rejection first). Touching is decided with a margin
    /// of [`TOUCH_TOLERANCE`]: boxes closer than that count as touching, so a
    /// posture exactly at contact is classified the same way whether its
    /// boxes come from the node pose or from the forward kinematics.
    pub fn intersects(&self, other: &OrientedBox) -> bool {
        let gap = (self.pose.translation.vector - other.pose.translation.vector).norm();
        if gap > self.bounding_radius() + other.bounding_radius() + 2.0 * TOUCH_TOLERANCE {
            return false;
        }
        let pos12 = self.pose.inv_mul(&other.pose);
        intersection_test_cuboid_cuboid(
            &pos12,
            &Cuboid::new(self.half_extents.add_scalar(TOUCH_TOLERANCE)),
            &Cuboid::new(other.half_extents),
        )
    }

    /// Euclidean distance between the boxes (cm), 0 when they intersect.
    pub fn distance(&self, other: &OrientedBox) -> f64 {
        let pos12 = self.pose.inv_mul(&other.pose);
        distance_cuboid_cuboid(
            &pos12,
            &Cuboid::new(self.half_extents),
            &Cuboid::new(other.half_extents),
        )
        .max(0.0)
    }
}

/// The four collision boxes of a posture, in frame {A}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotBoxes {
    /// Foot A's box.
    pub foot_a: OrientedBox,
    /// Leg A's body box.
    pub body_a: OrientedBox,
    /// Foot B's box.
    pub foot_b: OrientedBox,
    /// Leg B's body box.
    pub body_b: OrientedBox,
}

fn z_rotation(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

impl RobotBoxes {
    /// Boxes of posture `q`, computing foot B's pose by forward kinematics.
    pub fn new(robot: &Robot, q: &Posture) -> Self {
        let pose = forward(robot, q);
        RobotBoxes::with_foot_b(robot, &to_isometry(&pose), q)
    }

    /// Boxes of posture `q` whose foot B pose `foot_b` is already known (the
    /// node pose in the workspace engine).
    pub fn with_foot_b(robot: &Robot, foot_b: &Isometry3<f64>, q: &Posture) -> Self {
        let c = &robot.collision;
        let foot_half = Vector3::new(
            0.5 * robot.geometry.p,
            0.5 * c.foot_height,
            0.5 * c.foot_depth,
        );
        let foot_offset = Translation3::new(0.0, -0.5 * c.foot_height, 0.0);
        let body = |frame: Isometry3<f64>, psi: f64| OrientedBox {
            pose: frame * Translation3::new(0.0, 0.5 * psi, 0.0),
            half_extents: Vector3::new(0.5 * c.body_width, 0.5 * psi, 0.5 * c.body_depth),
        };
        let foot = |frame: Isometry3<f64>| OrientedBox {
            pose: frame * foot_offset,
            half_extents: foot_half,
        };
        let body_a_frame = Isometry3::from_parts(Translation3::identity(), z_rotation(q.phi1_a));
        let body_b_frame = foot_b * z_rotation(q.phi1_b);
        RobotBoxes {
            foot_a: foot(Isometry3::identity()),
            body_a: body(body_a_frame, q.psi_a),
            foot_b: foot(*foot_b),
            body_b: body(body_b_frame, q.psi_b),
        }
    }

    /// The box of a part.
    pub fn part(&self, part: Part) -> &OrientedBox {
        match part {
            Part::FootA => &self.foot_a,
            Part::BodyA => &self.body_a,
            Part::FootB => &self.foot_b,
            Part::BodyB => &self.body_b,
        }
    }

    /// True when any inter-leg pair intersects (stops at the first).
    pub fn legs_interfere(&self) -> bool {
        Pair::ALL
            .iter()
            .any(|pair| self.part(pair.0).intersects(self.part(pair.1)))
    }

    /// Full report: intersecting pairs, separation of every pair, nearest pair.
    pub fn report(&self) -> InterferenceReport {
        let mut separations = [0.0; 4];
        let mut intersecting = Vec::new();
        for (i, pair) in Pair::ALL.iter().enumerate() {
            let (a, b) = (self.part(pair.0), self.part(pair.1));
            if a.intersects(b) {
                intersecting.push(*pair);
            } else {
                separations[i] = a.distance(b);
            }
        }
        let nearest = (0..4)
            .min_by(|&i, &j| separations[i].total_cmp(&separations[j]))
            .expect("four pairs");
        InterferenceReport {
            min_separation: if intersecting.is_empty() {
                separations[nearest]
            } else {
                0.0
            },
            nearest_pair: intersecting.first().copied().unwrap_or(Pair::ALL[nearest]),
            intersecting,
            separations,
        }
    }
}

/// Result of the interference test of one posture.
#[derive(Debug, Clone, PartialEq)]
pub struct InterferenceReport {
    /// Pairs whose boxes intersect or touch, in the order of [`Pair::ALL`].
    pub intersecting: Vec<Pair>,
    /// Separation distance of each pair of [`Pair::ALL`] (cm), 0 when intersecting.
    pub separations: [f64; 4],
    /// Smallest separation over the four pairs (cm), 0 when any intersects.
    pub min_separation: f64,
    /// The first intersecting pair, or the pair at the smallest separation.
    pub nearest_pair: Pair,
}

impl InterferenceReport {
    /// True when the legs interfere.
    pub fn interferes(&self) -> bool {
        !self.intersecting.is_empty()
    }
}

/// Converts a rotation-matrix pose into parry's quaternion isometry.
pub fn to_isometry(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        pose.translation,
        UnitQuaternion::from_rotation_matrix(&pose.rotation),
    )
}
