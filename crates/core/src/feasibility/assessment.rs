//! Full assessment of a posture: limits, joint coordinates, interference
//! with itself and with the structure.

use crate::collision::{InterferenceReport, Part, RobotBoxes};
use crate::kinematics::Posture;
use crate::leg::{LegJoints, LimitViolation};
use crate::robot::Robot;
use crate::statics::LoadFactor;
use crate::structure::{BeamHit, Structure};

/// The ten joint coordinates of the robot (paper's q): eight actuator
/// lengths (cm) and the two hip angles (rad), with each body at the middle
/// of its feasible sliding range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCoordinates {
    /// Actuators of leg A.
    pub leg_a: LegJoints,
    /// Actuators of leg B.
    pub leg_b: LegJoints,
    /// θA (rad).
    pub theta_a: f64,
    /// θB (rad).
    pub theta_b: f64,
}

/// What [`assess`] found about a posture.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// `Ok` when both legs are within limits, else the first leg and limit.
    pub limits: Result<(), LimitViolation>,
    /// Joint coordinates, when the limits hold.
    pub joints: Option<JointCoordinates>,
    /// Interference of the robot with itself (always computed, also
    /// outside the limits).
    pub interference: InterferenceReport,
    /// The robot's boxes that penetrate a beam of the structure.
    pub structure: Vec<BeamHit>,
    /// The load factor under the structure's gravity (support on foot A)
    /// and whether the posture holds (k* ≥ the safety factor, and with
    /// `Structure::both_feet` on foot B too); `None` without gravity.
    pub statics: Option<(LoadFactor, bool)>,
}

impl Assessment {
    /// True when the posture is feasible: limits hold, the robot does not
    /// interfere with itself nor penetrate the structure, and under gravity
    /// it holds with the safety factor.
    pub fn is_feasible(&self) -> bool {
        self.limits.is_ok()
            && !self.interference.interferes()
            && self.structure.is_empty()
            && self.statics.is_none_or(|(_, holds)| holds)
    }

    /// The robot's boxes in a colliding pair or in a beam, each once.
    pub fn colliding_parts(&self) -> Vec<Part> {
        let pairs = self
            .interference
            .intersecting
            .iter()
            .flat_map(|p| [p.0, p.1]);
        let mut parts: Vec<Part> = Vec::new();
        for p in pairs.chain(self.structure.iter().map(|h| h.part)) {
            if !parts.contains(&p) {
                parts.push(p);
            }
        }
        parts
    }

    /// The colliding boxes' names, self pairs first (`body_a/body_b`), then
    /// boxes in beams (`hip/beam 2`).
    pub fn collisions(&self) -> Vec<String> {
        let pairs = self.interference.intersecting.iter().map(|p| p.name());
        pairs
            .chain(self.structure.iter().map(BeamHit::label))
            .collect()
    }

    /// Human-readable reason for the limit failure, naming the leg.
    pub(crate) fn limit_reason(&self) -> Option<String> {
        self.limits.err().map(|v| v.to_string())
    }
}

/// Assesses posture `q` of `robot` alone.
pub fn assess(robot: &Robot, q: &Posture) -> Assessment {
    assess_in(robot, q, &Structure::none())
}

/// Assesses posture `q` of `robot` on `structure`.
pub fn assess_in(robot: &Robot, q: &Posture, structure: &Structure) -> Assessment {
    let limits = q.check_limits(robot);
    let joints = match (q.leg_a().joints(robot), q.leg_b().joints(robot)) {
        (Some(leg_a), Some(leg_b)) if limits.is_ok() => Some(JointCoordinates {
            leg_a,
            leg_b,
            theta_a: q.theta_a,
            theta_b: q.theta_b,
        }),
        _ => None,
    };
    let boxes = RobotBoxes::new(robot, q);
    Assessment {
        limits,
        joints,
        interference: boxes.report(),
        structure: structure.hits(&boxes),
        // Holding: k* ≥ s, and with both feet on faces on foot B too.
        statics: structure
            .support()
            .map(|s| (s.load_factor(robot, q), structure.holds(robot, q))),
    }
}
