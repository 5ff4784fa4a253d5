//! Full assessment of a posture: limits, joint coordinates, interference.

use crate::collision::{InterferenceReport, RobotBoxes};
use crate::kinematics::Posture;
use crate::leg::{LegJoints, LimitViolation};
use crate::robot::Robot;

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
    /// Interference of the legs (always computed, also outside the limits).
    pub interference: InterferenceReport,
}

impl Assessment {
    /// True when the posture is feasible: limits hold and the legs do not interfere.
    pub fn is_feasible(&self) -> bool {
        self.limits.is_ok() && !self.interference.interferes()
    }

    /// Human-readable reason for the limit failure, naming the leg.
    pub fn limit_reason(&self) -> Option<String> {
        self.limits.err().map(|v| v.to_string())
    }
}

/// Assesses posture `q` of `robot`.
pub fn assess(robot: &Robot, q: &Posture) -> Assessment {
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
    Assessment {
        limits,
        joints,
        interference: RobotBoxes::new(robot, q).report(),
    }
}
