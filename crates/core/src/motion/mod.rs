//! Continuous motion of the robot (`docs/model.md`, "Trajectories at
//! constant orientation"), on the feasibility layer: the continuity bound
//! between consecutive postures, the feasible posture nearest a previous
//! one, and the one follower that moves foot B along a sequence of poses.
//! Trajectories, branch changes, planning and the certified method's
//! witnesses sit on it (`docs/architecture.md`).
//!
//! Planning in the joint space of one stance (foot A fixed): a generic
//! bidirectional RRT-Connect (`rrt_connect` over a [`Space`], with
//! shortcutting and densification), the stance's configuration space of
//! postures ([`StanceSpace`]), the postures of a pose of foot B on every
//! branch ([`pose_postures`], a goal set) and the planner from a start to
//! a goal pose ([`plan_postures`]); the IK manifold of a slice's
//! orientation and branch ([`PlaneSpace`]), where foot B stays on the
//! slice.
//!
//! Lengths in cm, angles in radians (the bounds per cm of path in degrees).

#[cfg(test)]
mod fold_tests;
mod follower;
mod goal;
mod joint_plan;
#[cfg(test)]
mod joint_plan_tests;
mod nearest;
mod plane;
#[cfg(test)]
mod plane_tests;
mod rrt;
#[cfg(test)]
mod rrt_tests;
mod shortcut;
mod space;
mod stance;
#[cfg(test)]
mod stance_tests;

use nalgebra::Vector3;

use crate::kinematics::{Decision, Posture, wrap_angle};
pub use follower::{FollowedStep, Follower, SETTLE_SCALE, StepBlock};
pub use goal::{NoPosture, PosePosture, PoseSetError, PoseSetOptions, pose_postures};
pub use joint_plan::{
    DEFAULT_SWEEP, JointOutcome, JointPath, JointPlan, JointPlanOptions, JointStep, NoJointPath,
    Start, plan_postures,
};
pub(crate) use joint_plan::{check_pose, plan_between};
pub(crate) use nearest::{nearest_accepted, nearest_feasible};
pub use plane::{PlanePoint, PlaneSpace, Turn};
pub(crate) use rrt::rrt_connect;
#[cfg(test)]
pub(crate) use rrt::straight_motion_is_valid;
pub use rrt::{Budget, Connection, RrtOptions, Search, SearchFailure, SearchStats};
pub use space::Space;
pub use stance::StanceSpace;

/// The default step s of foot B along a path (cm): `docs/model.md`,
/// "Trajectories at constant orientation".
pub const DEFAULT_STEP: f64 = 0.5;

/// How the follower searches: continuity bounds per cm of path, budgets and
/// the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct FollowerOptions {
    /// Largest change of φ1B and αB per cm of path (degrees per cm).
    pub angle_per_cm: f64,
    /// Largest change of ψB per cm of path (cm per cm).
    pub psi_per_cm: f64,
    /// Candidates drawn per search shell around the previous posture.
    pub samples_per_shell: usize,
    /// Seed of the local search.
    pub seed: u64,
}

impl Default for FollowerOptions {
    /// The bounds of `docs/model.md` (20° and 2 cm per cm of path), 400
    /// candidates per shell, seed 1.
    fn default() -> Self {
        FollowerOptions {
            angle_per_cm: 20.0,
            psi_per_cm: 2.0,
            samples_per_shell: 400,
            seed: 1,
        }
    }
}

/// The points of a polyline at most `step` apart, ends included.
pub(crate) fn discretise(waypoints: &[Vector3<f64>], step: f64) -> Vec<Vector3<f64>> {
    let mut points = vec![waypoints[0]];
    for pair in waypoints.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let n = ((b - a).norm() / step).ceil().max(1.0) as usize;
        points.extend((1..=n).map(|k| a + (b - a) * (k as f64 / n as f64)));
    }
    points
}

/// The continuity bound of one step of a motion (`docs/model.md`,
/// "Trajectories at constant orientation"): the largest change of an angle
/// (rad) and of a length (cm) between consecutive postures. Distances
/// measured against it are max-norms with every coordinate divided by its
/// bound, so a step is continuous when its distance is at most 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuityBound {
    /// Largest change of φ1B, αB (and, between two branches' postures, of
    /// every revolute and hip angle) per step (rad).
    pub angle: f64,
    /// Largest change of ψB (and of ψA) per step (cm).
    pub psi: f64,
}

impl ContinuityBound {
    /// The bound of a step of `step` cm: `options.angle_per_cm · step` and
    /// `options.psi_per_cm · step` (10° and 1 cm for the default 0.5 cm).
    pub fn of_step(options: &FollowerOptions, step: f64) -> Self {
        ContinuityBound {
            angle: (options.angle_per_cm * step).to_radians(),
            psi: options.psi_per_cm * step,
        }
    }

    /// The bound of the default step ([`DEFAULT_STEP`]) with the default
    /// options.
    pub(crate) fn default_step() -> Self {
        Self::of_step(&FollowerOptions::default(), DEFAULT_STEP)
    }

    /// The scaled max-norm distance between two decisions over (φ1B, αB,
    /// ψB), the angles wrapped.
    pub(crate) fn decision_distance(&self, a: &Decision, b: &Decision) -> f64 {
        scaled_distance(a, b, self.angle, self.psi)
    }

    /// The scaled max-norm distance between two postures over every joint:
    /// φ1A, φ2A, θA, φ1B, φ2B, θB (wrapped) against the angle bound, ψA,
    /// ψB against the length bound. What a branch change must keep within
    /// 1: the two branches' postures at the same pose are then the same
    /// posture up to one step.
    pub fn posture_distance(&self, a: &Posture, b: &Posture) -> f64 {
        let angles = [
            a.phi1_a - b.phi1_a,
            a.phi2_a - b.phi2_a,
            a.theta_a - b.theta_a,
            a.phi1_b - b.phi1_b,
            a.phi2_b - b.phi2_b,
            a.theta_b - b.theta_b,
        ];
        let angle = angles
            .iter()
            .map(|d| wrap_angle(*d).abs())
            .fold(0.0, f64::max);
        let psi = (a.psi_a - b.psi_a).abs().max((a.psi_b - b.psi_b).abs());
        (angle / self.angle).max(psi / self.psi)
    }
}

/// Max-norm distance between decisions, each coordinate divided by its bound.
pub(crate) fn scaled_distance(a: &Decision, b: &Decision, angle: f64, psi: f64) -> f64 {
    let da = wrap_angle(a.phi1_b - b.phi1_b).abs() / angle;
    let dal = wrap_angle(a.alpha_b - b.alpha_b).abs() / angle;
    let dp = (a.psi_b - b.psi_b).abs() / psi;
    da.max(dal).max(dp)
}
