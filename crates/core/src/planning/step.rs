//! The steps of an executed plan: what each does ([`StepKind`]), which
//! planner made it ([`Planner`]), the posture and pose ([`PlanStep`]), and
//! why an edge could not be executed ([`Blocked`]).

use nalgebra::{Rotation3, Vector3};

use crate::feasibility::Assessment;
use crate::kinematics::{Branch, Decision, Posture};

/// What a step of a plan does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StepKind {
    /// The start posture.
    Start,
    /// Foot B moves (position and/or orientation).
    Move,
    /// Foot B stays; the legs move in the branch's decision space towards a
    /// branch change.
    SelfMotion,
    /// The robot passes to the other branch at the same pose.
    BranchChange,
    /// Foot B leaves the beam face it starts on, along the face's normal.
    Retreat,
    /// Foot B comes onto the beam face it ends on, along the face's normal.
    Approach,
}

/// Which planner made a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Planner {
    /// The follower along the grid's route.
    Grid,
    /// RRT-Connect in the joint space: on the slice's IK manifold where
    /// the follower blocked, or in the stance's posture space between two
    /// poses no slice holds.
    Joint,
}

/// One step of an executed plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanStep {
    /// Position of foot B in {A} (cm).
    pub position: Vector3<f64>,
    /// γ of the orientation (degrees; 0 without a stack).
    pub gamma_deg: f64,
    /// Orientation ᴬR_B of foot B.
    pub rotation: Rotation3<f64>,
    /// The branch of the posture.
    pub branch: Branch,
    /// Its decision variables.
    pub decision: Decision,
    /// The posture.
    pub posture: Posture,
    /// Distance from the previous step's posture as a fraction of the
    /// continuity bound, over every joint (≤ 1; 0 at the start).
    pub jump: f64,
    /// Limits, joints, interference and structure of the posture.
    pub assessment: Assessment,
    /// What the step does.
    pub kind: StepKind,
    /// Which planner made it.
    pub planner: Planner,
}

/// Why an edge could not be executed.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocked {
    /// What blocked, for a person.
    pub reason: String,
    /// Where foot B was (cm).
    pub position: Vector3<f64>,
    /// Steps the plan had executed when it blocked (the step of the
    /// recording's `step` timeline where the robot was).
    pub after_steps: usize,
}
