//! The first constraint a decision point fails at a pose, in the order of
//! the kernel: leg B's angles and length, the hip's reach, leg A, the
//! robot's own pairs, the beams (`hyrecro node`'s legend, and why a pose
//! has no posture).

use crate::collision::{Pair, Part, RobotBoxes};
use crate::kinematics::{Branch, BranchIk, Decision, InverseKinematics, Pose, Posture, wrap_angle};
use crate::leg::{Leg, LegLimit};
use crate::robot::Robot;
use crate::statics::TERM_NAMES;
use crate::structure::Structure;

/// The first constraint a decision point fails, checked in this order:
/// leg B's angles, leg B's length, the hip's reach, leg A's angles and
/// length, the robot's own pairs, the beams, statics under gravity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Constraint {
    /// Every constraint holds: the point is in R_σ.
    Feasible,
    /// |φ1B| or |φ2B| exceeds φ_max.
    LegBAngles,
    /// ψB is outside h + I(φ1B) ⊕ I(φ2B).
    LegBLength,
    /// |sin θA| > 1: the hip cannot span the height difference.
    HipReach,
    /// |φ1A| or |φ2A| exceeds φ_max.
    LegAAngles,
    /// ψA is outside h + I(φ1A) ⊕ I(φ2A).
    LegALength,
    /// A pair of the robot's own boxes meets (index into [`Pair::ALL`]).
    Collision(usize),
    /// A box of the robot is in a beam (index into the structure's beams).
    Beam(Part, usize),
    /// Under gravity the load factor is below the safety factor; the
    /// binding term (index into [`TERM_NAMES`]).
    Statics(usize),
    /// With both feet on faces, the load factor with foot B as the support
    /// is below the safety factor; the binding term (in the swapped labels).
    StaticsOnFootB(usize),
}

impl Constraint {
    /// A short label for legends.
    pub fn label(&self, structure: &Structure) -> String {
        match self {
            Constraint::Feasible => "feasible (R_σ)".into(),
            Constraint::LegBAngles => "leg B: a joint beyond φ_max".into(),
            Constraint::LegBLength => "leg B: ψB outside its actuators' range".into(),
            Constraint::HipReach => "hip: |sin θA| > 1".into(),
            Constraint::LegAAngles => "leg A: a joint beyond φ_max".into(),
            Constraint::LegALength => "leg A: ψA outside its actuators' range".into(),
            Constraint::Collision(k) => format!("collision {}", Pair::ALL[*k].name()),
            Constraint::Beam(part, k) => format!(
                "{} in {}",
                part.name(),
                structure.beams().get(*k).map_or("a beam", |b| b.0.as_str())
            ),
            Constraint::Statics(k) => {
                format!("statics: {} below the safety factor", TERM_NAMES[*k])
            }
            Constraint::StaticsOnFootB(k) => format!(
                "statics on foot B: {} below the safety factor",
                TERM_NAMES[*k]
            ),
        }
    }

    /// A path segment for entities (`feasible`, `leg_b_angles`, …).
    pub fn path(&self) -> String {
        match self {
            Constraint::Feasible => "feasible".into(),
            Constraint::LegBAngles => "leg_b_angles".into(),
            Constraint::LegBLength => "leg_b_length".into(),
            Constraint::HipReach => "hip_reach".into(),
            Constraint::LegAAngles => "leg_a_angles".into(),
            Constraint::LegALength => "leg_a_length".into(),
            Constraint::Collision(k) => {
                format!("collision_{}", Pair::ALL[*k].name().replace('/', "_"))
            }
            Constraint::Beam(part, k) => format!("beam{k}_{}", part.name()),
            Constraint::Statics(k) => format!("statics_{}", TERM_NAMES[*k]),
            Constraint::StaticsOnFootB(k) => format!("statics_on_foot_b_{}", TERM_NAMES[*k]),
        }
    }
}

/// The first constraint that `dv` fails on `branch` at `pose`, with the
/// reference path (the closed-form IK, the legs' limits, the boxes).
pub(crate) fn first_failure(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    branch: Branch,
    dv: &Decision,
) -> Constraint {
    let ik = InverseKinematics::new(robot, pose).branch(branch);
    first_failure_of(robot, structure, pose, &ik, dv)
}

/// [`first_failure`] with the branch's IK at `pose` already set up.
pub(crate) fn first_failure_of(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    ik: &BranchIk,
    dv: &Decision,
) -> Constraint {
    let alpha_b = ik.fixed_alpha_b().unwrap_or(dv.alpha_b);
    let phi_max = robot.phi_max();
    if wrap_angle(dv.phi1_b).abs() > phi_max || wrap_angle(alpha_b - dv.phi1_b).abs() > phi_max {
        return Constraint::LegBAngles;
    }
    let Ok(q) = ik.solve(dv) else {
        // Leg B's length is decided before the hip, as in the kernel.
        return leg_b_or_hip(robot, dv, alpha_b);
    };
    if let Err(limit) = q.leg_b().check_limits(robot) {
        return leg_constraint(Leg::B, limit);
    }
    if let Err(limit) = q.leg_a().check_limits(robot) {
        return leg_constraint(Leg::A, limit);
    }
    boxes_constraint(robot, structure, pose, &q)
}

fn leg_b_or_hip(robot: &Robot, dv: &Decision, alpha_b: f64) -> Constraint {
    let leg = crate::leg::LegCoords {
        phi1: wrap_angle(dv.phi1_b),
        phi2: wrap_angle(alpha_b - dv.phi1_b),
        psi: dv.psi_b,
    };
    match leg.check_limits(robot) {
        Ok(()) => Constraint::HipReach,
        Err(limit) => leg_constraint(Leg::B, limit),
    }
}

fn leg_constraint(leg: Leg, limit: LegLimit) -> Constraint {
    let angles = matches!(limit, LegLimit::Phi1 | LegLimit::Phi2);
    match (leg, angles) {
        (Leg::B, true) => Constraint::LegBAngles,
        (Leg::B, false) => Constraint::LegBLength,
        (Leg::A, true) => Constraint::LegAAngles,
        (Leg::A, false) => Constraint::LegALength,
    }
}

fn boxes_constraint(robot: &Robot, structure: &Structure, pose: &Pose, q: &Posture) -> Constraint {
    let boxes = RobotBoxes::with_foot_b(robot, pose, q);
    if let Some(k) = Pair::ALL
        .iter()
        .position(|p| boxes.part(p.0).intersects(boxes.part(p.1)))
    {
        return Constraint::Collision(k);
    }
    for part in Part::ALL {
        if let Some(k) = structure.penetrated_by(boxes.part(part)) {
            return Constraint::Beam(part, k);
        }
    }
    if let Some(support) = structure.support() {
        let k = support.load_factor(robot, q);
        if k.value() < support.params.safety_factor {
            return Constraint::Statics(k.binding());
        }
        if structure.both_feet() {
            return statics_on_foot_b(robot, support, pose, q);
        }
    }
    Constraint::Feasible
}

/// [`Constraint::StaticsOnFootB`] when posture `q` at `pose` (foot B in
/// {A}) does not hold with foot B as the support, else feasible.
pub(crate) fn statics_on_foot_b(
    robot: &Robot,
    support: &crate::statics::Support,
    pose: &Pose,
    q: &Posture,
) -> Constraint {
    let k = support
        .on_foot_b(pose.rotation.matrix())
        .load_factor(robot, &q.swapped());
    if k.value() < support.params.safety_factor {
        Constraint::StaticsOnFootB(k.binding())
    } else {
        Constraint::Feasible
    }
}
