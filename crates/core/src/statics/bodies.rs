//! The robot's five lumped masses and the joint axes they hang from, in the
//! supporting foot's frame {A} (m): the centres are those of the collision
//! boxes (`docs/model.md`, "Interference" and "Hip box").

use nalgebra::Vector3;

use super::params::{M_PER_CM, StaticsParams};
use crate::kinematics::{LinkFrames, Posture};
use crate::robot::Robot;

// The lumped bodies, in this order everywhere in the module: foot A (0),
// body A, the hip, body B, foot B.
/// Body (central body, actuators, mechanisms) of leg A.
pub(crate) const BODY_A: usize = 1;
/// The hip.
pub(crate) const HIP: usize = 2;
/// Body of leg B.
pub(crate) const BODY_B: usize = 3;
/// Foot B.
pub(crate) const FOOT_B: usize = 4;

/// A posture's lumped masses with the points and axes of its joints, in
/// {A} of the supporting foot (m, unit vectors).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bodies {
    /// Each body's centre (m): foot A, body A, hip, body B, foot B.
    pub centres: [Vector3<f64>; 5],
    /// Each body's weight m_b·g (N) under the gravity it was built with.
    pub weights: [Vector3<f64>; 5],
    /// The posture's chain with its points in m (the joints' pivots and
    /// axes).
    pub joints: Chain,
}

/// What statics needs of a posture's chain, in {A} (cm, unit vectors):
/// the pivots, the joints' axes and the legs' lengths. Made from a
/// [`Posture`] by its link frames (`Chain::of_posture`), or by the
/// workspace kernel from the numbers it already has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// Hip pivot A (cm).
    pub hip_a: Vector3<f64>,
    /// Hip pivot B (cm).
    pub hip_b: Vector3<f64>,
    /// Foot B's pivot (cm).
    pub pivot_b: Vector3<f64>,
    /// Leg A's body axis d(φ1A).
    pub axis_a: Vector3<f64>,
    /// Leg B's body axis R·d(φ1B), from foot B's pivot towards hip pivot B.
    pub axis_b: Vector3<f64>,
    /// The hip axes' common direction, y of {DA}: d(αA).
    pub hip_axis: Vector3<f64>,
    /// Foot B's z axis R·e_z, the axis of φ1B and φ2B.
    pub z_b: Vector3<f64>,
    /// Foot B's y axis R·e_y, its sole's normal.
    pub y_b: Vector3<f64>,
    /// ψA, ψB (cm).
    pub psi: [f64; 2],
}

impl Chain {
    /// The chain of posture `q` by its link frames.
    pub(crate) fn of_posture(robot: &Robot, q: &Posture) -> Chain {
        let frames = LinkFrames::new(robot, q);
        let foot_b = frames.foot_b.rotation;
        Chain {
            hip_a: frames.distal_a.translation.vector,
            hip_b: frames.distal_b.translation.vector,
            pivot_b: frames.body_b.translation.vector,
            axis_a: frames.body_a.rotation * Vector3::y(),
            axis_b: frames.body_b.rotation * Vector3::y(),
            hip_axis: frames.distal_a.rotation * Vector3::y(),
            z_b: foot_b * Vector3::z(),
            y_b: foot_b * Vector3::y(),
            psi: [q.psi_a, q.psi_b],
        }
    }
}

impl Bodies {
    /// The bodies of `chain` under gravity `g` (m/s², in {A}).
    pub(crate) fn new(
        robot: &Robot,
        params: &StaticsParams,
        chain: &Chain,
        g: &Vector3<f64>,
    ) -> Bodies {
        let joints = Chain {
            hip_a: chain.hip_a * M_PER_CM,
            hip_b: chain.hip_b * M_PER_CM,
            pivot_b: chain.pivot_b * M_PER_CM,
            psi: chain.psi.map(|psi| psi * M_PER_CM),
            ..*chain
        };
        let half_foot = 0.5 * robot.collision.foot_height * M_PER_CM;
        let centres = [
            Vector3::new(0.0, -half_foot, 0.0),
            joints.axis_a * (0.5 * joints.psi[0]),
            0.5 * (joints.hip_a + joints.hip_b),
            0.5 * (joints.pivot_b + joints.hip_b),
            joints.pivot_b - joints.y_b * half_foot,
        ];
        let masses = [
            params.foot_kg,
            params.body_kg,
            params.hip_kg,
            params.body_kg,
            params.foot_kg,
        ];
        Bodies {
            centres,
            weights: masses.map(|m| m * g),
            joints,
        }
    }

    /// The moment about `point` (m) of the weights of `bodies` (N·m).
    pub(crate) fn moment(&self, point: &Vector3<f64>, bodies: &[usize]) -> Vector3<f64> {
        bodies
            .iter()
            .map(|&b| (self.centres[b] - point).cross(&self.weights[b]))
            .sum()
    }

    /// The total weight of `bodies` (N).
    pub(crate) fn weight(&self, bodies: &[usize]) -> Vector3<f64> {
        bodies.iter().map(|&b| self.weights[b]).sum()
    }
}
