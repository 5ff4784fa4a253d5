//! The IK manifold of a slice or of one layer of a stack, as a space to
//! plan in: foot B stays on the slice (its fixed coordinates and its
//! orientation) and on one branch; a configuration is foot B's position in
//! the slice's box and the branch's decision variables (φ1B, αB, ψB; αB
//! the orientation's own in case 1), its posture the closed-form IK there.
//! A configuration is valid when that posture is feasible (the kernel of
//! the follower: limits, interference, the structure's beams), and two
//! consecutive checked configurations of an edge are continuous when their
//! postures are within the continuity bound in **every** joint — near
//! p_z = ±t a small move of foot B turns θA fast, and such an edge is cut
//! finer or refused.

use std::f64::consts::PI;

use nalgebra::{Rotation3, Vector3};
use rand::Rng;
use rand::rngs::SmallRng;

use super::ContinuityBound;
use super::rrt::{Space, edge_pieces};
use crate::feasibility::kernel::BranchSetup;
use crate::kinematics::{Branch, Decision, Posture, wrap_angle};
use crate::robot::Robot;
use crate::structure::Structure;

/// Tolerance on a posture distance (in bounds) before it counts as a jump.
const JUMP_TOLERANCE: f64 = 1e-9;

/// A configuration of a [`PlaneSpace`]: where foot B is and the decision
/// variables of the posture there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanePoint {
    /// Foot B's position in {A} (cm), within the slice's box.
    pub position: Vector3<f64>,
    /// The decision variables (rad, cm; αB the orientation's own in case 1).
    pub decision: Decision,
}

/// The IK manifold of one orientation and branch over a box of foot B's
/// positions (a slice: some coordinates fixed), with the follower's step
/// and continuity bound as the unit of distance.
pub struct PlaneSpace<'a> {
    setup: BranchSetup<'a>,
    /// Foot B's box: per axis of {A}, [min, max] (cm; min = max fixed).
    bounds: [[f64; 2]; 3],
    /// Foot B's largest step (cm): one continuity step of position.
    step: f64,
    bound: ContinuityBound,
    fixed_alpha_b: Option<f64>,
}

impl<'a> PlaneSpace<'a> {
    /// The manifold of `rotation` (ᴬR_B) on `branch` over the box `bounds`
    /// (per axis of {A}, [min, max] in cm), among `structure`'s beams; one
    /// continuity step is `step` cm of foot B or `bound` of the decision.
    pub fn new(
        robot: &'a Robot,
        structure: &'a Structure,
        rotation: &Rotation3<f64>,
        branch: Branch,
        bounds: [[f64; 2]; 3],
        step: f64,
        bound: ContinuityBound,
    ) -> Self {
        let setup = BranchSetup::new(robot, rotation.matrix(), branch, structure);
        let fixed_alpha_b = setup.node(&Vector3::zeros()).fixed_alpha_b();
        PlaneSpace {
            setup,
            bounds,
            step,
            bound,
            fixed_alpha_b,
        }
    }

    /// The feasible posture at `c`, if any.
    pub fn posture(&self, c: &PlanePoint) -> Option<Posture> {
        self.setup
            .node(&c.position)
            .evaluate(&self.normalise(c.decision))
    }

    /// `d` with αB the orientation's own in case 1.
    pub fn normalise(&self, d: Decision) -> Decision {
        Decision {
            alpha_b: self.fixed_alpha_b.unwrap_or(d.alpha_b),
            ..d
        }
    }

    /// The continuity bound of one step.
    pub fn bound(&self) -> ContinuityBound {
        self.bound
    }

    /// Whether `p` lies in the box (1e-9 cm of slack).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|k| p[k] >= self.bounds[k][0] - 1e-9 && p[k] <= self.bounds[k][1] + 1e-9)
    }
}

impl Space for PlaneSpace<'_> {
    type Config = PlanePoint;

    /// A position uniform in the box, φ1B and αB uniform in (−π, π], ψB
    /// uniform in the leg's length range.
    fn sample(&self, rng: &mut SmallRng) -> PlanePoint {
        let mut position = Vector3::zeros();
        for k in 0..3 {
            let [lo, hi] = self.bounds[k];
            position[k] = if hi > lo {
                rng.random_range(lo..=hi)
            } else {
                lo
            };
        }
        let psi = self.setup.psi_range();
        let decision = Decision {
            phi1_b: rng.random_range(-PI..PI),
            psi_b: rng.random_range(psi.lo..=psi.hi),
            alpha_b: rng.random_range(-PI..PI),
        };
        PlanePoint {
            position,
            decision: self.normalise(decision),
        }
    }

    /// max(|Δp| / step, the decision distance in bounds).
    fn distance(&self, a: &PlanePoint, b: &PlanePoint) -> f64 {
        let dp = (b.position - a.position).norm() / self.step;
        dp.max(self.bound.decision_distance(&a.decision, &b.decision))
    }

    /// Linear in position and ψB, the angles the shorter way round.
    fn interpolate(&self, a: &PlanePoint, b: &PlanePoint, f: f64) -> PlanePoint {
        let (da, db) = (&a.decision, &b.decision);
        PlanePoint {
            position: a.position + (b.position - a.position) * f,
            decision: Decision {
                phi1_b: wrap_angle(da.phi1_b + f * wrap_angle(db.phi1_b - da.phi1_b)),
                psi_b: da.psi_b + f * (db.psi_b - da.psi_b),
                alpha_b: wrap_angle(da.alpha_b + f * wrap_angle(db.alpha_b - da.alpha_b)),
            },
        }
    }

    fn is_valid(&self, q: &PlanePoint) -> bool {
        self.contains(&q.position) && self.posture(q).is_some()
    }

    /// Cut finer where the postures of the ends are further apart (in
    /// every joint) than the configurations themselves.
    fn pieces(&self, a: &PlanePoint, b: &PlanePoint, resolution: f64) -> usize {
        let joints = match (self.posture(a), self.posture(b)) {
            (Some(qa), Some(qb)) => self.bound.posture_distance(&qa, &qb),
            _ => 0.0,
        };
        edge_pieces(self.distance(a, b).max(joints), resolution)
    }

    /// The postures within the bound in every joint.
    fn continuous(&self, a: &PlanePoint, b: &PlanePoint) -> bool {
        match (self.posture(a), self.posture(b)) {
            (Some(qa), Some(qb)) => self.bound.posture_distance(&qa, &qb) <= 1.0 + JUMP_TOLERANCE,
            _ => false,
        }
    }
}
