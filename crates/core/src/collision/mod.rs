//! The robot's collision bodies (paper Section 4.1, and Fig. 7 for the hip):
//! each leg is the union of a foot box and a body box (which encloses the
//! central body and the actuators), and the hip link is a box between the
//! two hip axes. The robot interferes with itself when a box of leg A meets
//! a box of leg B, or the hip meets a foot; touching counts. Boxes are in
//! frame {A}, sizes in cm. Obstacles are in [`crate::structure`].

mod obb;

use nalgebra::{Matrix3, Vector3};

pub use self::obb::{Obb, TOUCH_TOLERANCE};
pub(crate) use self::obb::{z_rotation, z_rotation_sc};
use crate::kinematics::{LinkFrames, Pose, Posture, forward};
use crate::robot::Robot;

/// The five collision boxes of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// Foot A's box (fixed to the climbed surface).
    FootA,
    /// Leg A's body box, from foot A's pivot to hip pivot A.
    BodyA,
    /// Foot B's box (the moving foot).
    FootB,
    /// Leg B's body box.
    BodyB,
    /// The hip link's box, from hip axis A to hip axis B.
    Hip,
}

impl Part {
    /// The five parts, in this order.
    pub const ALL: [Part; 5] = [
        Part::FootA,
        Part::BodyA,
        Part::FootB,
        Part::BodyB,
        Part::Hip,
    ];

    /// Snake-case name used in outputs and entity paths (`foot_a`, …, `hip`).
    pub fn name(&self) -> &'static str {
        match self {
            Part::FootA => "foot_a",
            Part::BodyA => "body_a",
            Part::FootB => "foot_b",
            Part::BodyB => "body_b",
            Part::Hip => "hip",
        }
    }
}

/// A pair of the robot's own boxes that is tested for interference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Pair(pub Part, pub Part);

impl Pair {
    /// The six pairs tested, in the order of `docs/model.md`: the four
    /// inter-leg pairs, then the hip with each foot. The others cannot
    /// meet or always touch: the boxes of one leg join at its foot pivot,
    /// and the bodies join the hip box at the hip axes.
    pub const ALL: [Pair; 6] = [
        Pair(Part::FootA, Part::FootB),
        Pair(Part::FootA, Part::BodyB),
        Pair(Part::BodyA, Part::FootB),
        Pair(Part::BodyA, Part::BodyB),
        Pair(Part::FootA, Part::Hip),
        Pair(Part::Hip, Part::FootB),
    ];

    /// Name such as `body_a/foot_b`.
    pub fn name(&self) -> String {
        format!("{}/{}", self.0.name(), self.1.name())
    }
}

/// The five collision boxes of a posture, in frame {A}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotBoxes {
    /// Foot A's box.
    pub foot_a: Obb,
    /// Leg A's body box.
    pub body_a: Obb,
    /// Foot B's box.
    pub foot_b: Obb,
    /// Leg B's body box.
    pub body_b: Obb,
    /// The hip box.
    pub hip: Obb,
}

impl RobotBoxes {
    /// Boxes of posture `q`, computing foot B's pose by forward kinematics.
    pub fn new(robot: &Robot, q: &Posture) -> Self {
        RobotBoxes::with_foot_b(robot, &forward(robot, q), q)
    }

    /// Boxes of posture `q` whose foot B pose `foot_b` is already known (the
    /// node pose in the workspace engine).
    pub(crate) fn with_foot_b(robot: &Robot, foot_b: &Pose, q: &Posture) -> Self {
        let origin = Vector3::zeros();
        let b_origin = foot_b.translation.vector;
        let b_axes = foot_b.rotation.matrix();
        RobotBoxes {
            foot_a: Obb::foot(robot, &origin, &Matrix3::identity()),
            body_a: Obb::body(robot, &origin, &z_rotation(q.phi1_a), q.psi_a),
            foot_b: Obb::foot(robot, &b_origin, b_axes),
            body_b: Obb::body(robot, &b_origin, &(b_axes * z_rotation(q.phi1_b)), q.psi_b),
            hip: hip_box(robot, q),
        }
    }

    /// The box of a part.
    pub fn part(&self, part: Part) -> &Obb {
        match part {
            Part::FootA => &self.foot_a,
            Part::BodyA => &self.body_a,
            Part::FootB => &self.foot_b,
            Part::BodyB => &self.body_b,
            Part::Hip => &self.hip,
        }
    }

    /// True when any pair of [`Pair::ALL`] intersects (stops at the first):
    /// the robot interferes with itself.
    pub fn interferes(&self) -> bool {
        Pair::ALL
            .iter()
            .any(|pair| self.part(pair.0).intersects(self.part(pair.1)))
    }

    /// Full report: intersecting pairs, separation of every pair, nearest pair.
    pub(crate) fn report(&self) -> InterferenceReport {
        let mut separations = [0.0; Pair::ALL.len()];
        let mut intersecting = Vec::new();
        for (i, pair) in Pair::ALL.iter().enumerate() {
            let (a, b) = (self.part(pair.0), self.part(pair.1));
            if a.intersects(b) {
                intersecting.push(*pair);
            } else {
                separations[i] = a.distance(b);
            }
        }
        let nearest = (0..Pair::ALL.len())
            .min_by(|&i, &j| separations[i].total_cmp(&separations[j]))
            .expect("six pairs");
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

/// The hip box of posture `q`: hip frame {H} = {A}·Rz(φ1A)·Ty(ψA)·Rz(φ2A)·Ry(θA).
fn hip_box(robot: &Robot, q: &Posture) -> Obb {
    let frames = LinkFrames::new(robot, q);
    let (s, c) = q.theta_a.sin_cos();
    let tilt = Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c);
    Obb::hip(
        robot,
        &frames.distal_a.translation.vector,
        &(frames.distal_a.rotation.matrix() * tilt),
    )
}

/// Result of the interference test of one posture.
#[derive(Debug, Clone, PartialEq)]
pub struct InterferenceReport {
    /// Pairs whose boxes intersect or touch, in the order of [`Pair::ALL`].
    pub intersecting: Vec<Pair>,
    /// Separation distance of each pair of [`Pair::ALL`] (cm), 0 when intersecting.
    pub separations: [f64; Pair::ALL.len()],
    /// Smallest separation over the pairs (cm), 0 when any intersects.
    pub min_separation: f64,
    /// The first intersecting pair, or the pair at the smallest separation.
    pub nearest_pair: Pair,
}

impl InterferenceReport {
    /// True when the robot interferes with itself.
    pub fn interferes(&self) -> bool {
        !self.intersecting.is_empty()
    }
}
