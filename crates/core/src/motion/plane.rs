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
//!
//! With [`PlaneSpace::with_both_sheets`] a configuration also carries σ2:
//! the two branches of one σ1 are the two sheets of one manifold, glued
//! where cos θA = 0 (`fold.rs`), and a motion may cross from one to the
//! other wherever the legs allow it, not only at the grid's branch
//! changes.

use std::f64::consts::PI;

use nalgebra::{Rotation3, Vector3};
use rand::Rng;
use rand::rngs::SmallRng;

use super::ContinuityBound;
use super::space::{Space, edge_pieces};
use crate::feasibility::BranchSetup;
use crate::feasibility::posture_is_feasible;
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::robot::Robot;
use crate::structure::Structure;

#[path = "fold.rs"]
mod fold;

/// Tolerance on a posture distance (in bounds) before it counts as a jump.
const JUMP_TOLERANCE: f64 = 1e-9;

/// A configuration of a [`PlaneSpace`]: where foot B is, its turn, and
/// the decision variables of the posture there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanePoint {
    /// Foot B's position in {A} (cm), within the slice's box.
    pub position: Vector3<f64>,
    /// γ of the orientation (degrees; the fixed orientation's without a
    /// [`Turn`]).
    pub gamma_deg: f64,
    /// The decision variables (rad, cm; αB the orientation's own in case 1).
    pub decision: Decision,
    /// σ2 of the posture (±1): the space's branch's unless the space spans
    /// both sheets (`PlaneSpace::with_both_sheets`).
    pub sigma2: i8,
}

/// How foot B may turn in a [`PlaneSpace`] over an orientation stack:
/// R(γ) = Rot(axis, γ)·R_0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// The axis in {A}.
    pub axis: nalgebra::Unit<Vector3<f64>>,
    /// R_0, the orientation at γ = 0.
    pub base: Rotation3<f64>,
    /// [from, to] of γ (degrees); `None`: a full turn (the shorter way round).
    pub range: Option<[f64; 2]>,
    /// γ of one continuity step (degrees).
    pub step_deg: f64,
}

impl Turn {
    /// R(γ) (γ in degrees).
    pub(crate) fn rotation(&self, gamma_deg: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&self.axis, gamma_deg.to_radians()) * self.base
    }

    /// The change of γ from `a` to `b` (degrees), the shorter way round
    /// over a full turn.
    fn change(&self, a: f64, b: f64) -> f64 {
        match self.range {
            Some(_) => b - a,
            None => (b - a + 180.0).rem_euclid(360.0) - 180.0,
        }
    }
}

/// The IK manifold of one orientation and branch over a box of foot B's
/// positions (a slice: some coordinates fixed), with the follower's step
/// and continuity bound as the unit of distance.
pub struct PlaneSpace<'a> {
    setup: BranchSetup<'a>,
    /// The other sheet's setup (σ2 of the other sign) when the space spans
    /// both.
    other: Option<BranchSetup<'a>>,
    /// Foot B's box: per axis of {A}, [min, max] (cm; min = max fixed).
    bounds: [[f64; 2]; 3],
    /// Foot B's largest step (cm): one continuity step of position.
    step: f64,
    bound: ContinuityBound,
    fixed_alpha_b: Option<f64>,
    /// γ of the fixed orientation, and the turn when foot B may turn.
    gamma_deg: f64,
    turn: Option<Turn>,
    robot: &'a Robot,
    structure: &'a Structure,
    branch: Branch,
    rotation: Rotation3<f64>,
}

impl<'a> PlaneSpace<'a> {
    /// The manifold of `rotation` (ᴬR_B) on `branch` over the box `bounds`
    /// (per axis of {A}, [min, max] in cm), among `structure`'s beams; one
    /// continuity step is `step` cm of foot B or `bound` of the decision.
    pub(crate) fn new(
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
            other: None,
            bounds,
            step,
            bound,
            fixed_alpha_b,
            gamma_deg: 0.0,
            turn: None,
            robot,
            structure,
            branch,
            rotation: *rotation,
        }
    }

    /// The same space where foot B may also turn by `turn` (the fixed
    /// orientation given to [`PlaneSpace::new`] is R(`gamma_deg`)): a
    /// configuration's orientation is R(γ), its posture the closed-form IK
    /// there, valid by the posture test of the feasibility layer.
    pub(crate) fn with_turn(mut self, gamma_deg: f64, turn: Turn) -> Self {
        self.gamma_deg = gamma_deg;
        self.turn = Some(turn);
        self
    }

    /// The same space over both branches of the branch's σ1 (σ2 = ±1), as
    /// the two sheets of one manifold: a configuration's σ2 is its own,
    /// and a straight edge between the sheets passes through the fold
    /// (cos θA = 0, where the two branches' postures coincide).
    pub(crate) fn with_both_sheets(mut self) -> Self {
        let other = self.branch.with_sigma2(-self.branch.sigma2());
        self.other = Some(BranchSetup::new(
            self.robot,
            self.rotation.matrix(),
            other,
            self.structure,
        ));
        self
    }

    /// The branch of `c`: the space's σ1 and `c`'s σ2.
    pub(crate) fn branch_of(&self, c: &PlanePoint) -> Branch {
        self.branch.with_sigma2(c.sigma2)
    }

    /// A configuration at `position`, γ and `decision` on the space's own
    /// branch.
    pub(crate) fn point(
        &self,
        position: Vector3<f64>,
        gamma_deg: f64,
        decision: Decision,
    ) -> PlanePoint {
        PlanePoint {
            position,
            gamma_deg,
            decision: self.normalise(decision),
            sigma2: self.branch.sigma2(),
        }
    }

    /// The orientation of `c`.
    pub(crate) fn rotation(&self, c: &PlanePoint) -> Rotation3<f64> {
        match &self.turn {
            Some(t) => t.rotation(c.gamma_deg),
            None => self.rotation,
        }
    }

    /// The feasible posture at `c`, if any.
    pub(crate) fn posture(&self, c: &PlanePoint) -> Option<Posture> {
        let branch = self.branch_of(c);
        // The other sheet is part of the space only when it spans both.
        if branch != self.branch && self.other.is_none() {
            return None;
        }
        let Some(turn) = &self.turn else {
            let setup = match &self.other {
                Some(other) if branch != self.branch => other,
                _ => &self.setup,
            };
            return setup
                .node(&c.position)
                .evaluate(&self.normalise(c.decision));
        };
        let pose = Pose::from_parts(c.position.into(), turn.rotation(c.gamma_deg));
        let ik = InverseKinematics::new(self.robot, &pose);
        let branch = ik.branches().iter().find(|b| **b == branch)?;
        let branch_ik = ik.branch(*branch);
        let d = Decision {
            alpha_b: branch_ik.fixed_alpha_b().unwrap_or(c.decision.alpha_b),
            ..c.decision
        };
        let q = branch_ik.solve(&d).ok()?;
        posture_is_feasible(self.robot, self.structure, &q).then_some(q)
    }

    /// `d` with αB the orientation's own in case 1 (of the fixed
    /// orientation; with a turn the posture takes R(γ)'s, and the step's
    /// decision is its posture's).
    pub(crate) fn normalise(&self, d: Decision) -> Decision {
        if self.turn.is_some() {
            return d;
        }
        Decision {
            alpha_b: self.fixed_alpha_b.unwrap_or(d.alpha_b),
            ..d
        }
    }

    /// The continuity bound of one step.
    pub(crate) fn bound(&self) -> ContinuityBound {
        self.bound
    }

    /// Whether `p` lies in the box (1e-9 cm of slack).
    pub(crate) fn contains(&self, p: &Vector3<f64>) -> bool {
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
        let gamma_deg = match &self.turn {
            None => self.gamma_deg,
            Some(Turn {
                range: Some([lo, hi]),
                ..
            }) => rng.random_range(*lo..=*hi),
            Some(_) => rng.random_range(-180.0..180.0),
        };
        let sigma2 = match self.other {
            Some(_) if rng.random_bool(0.5) => -self.branch.sigma2(),
            _ => self.branch.sigma2(),
        };
        PlanePoint {
            position,
            gamma_deg,
            decision: self.normalise(decision),
            sigma2,
        }
    }

    /// max(|Δp| / step, the decision distance in bounds); between the
    /// sheets, θA's change through the fold in place of ψB's alone.
    fn distance(&self, a: &PlanePoint, b: &PlanePoint) -> f64 {
        let dp = (b.position - a.position).norm() / self.step;
        let dg = self.turn.map_or(0.0, |t| {
            t.change(a.gamma_deg, b.gamma_deg).abs() / t.step_deg
        });
        let dd = self.bound.decision_distance(&a.decision, &b.decision);
        let dd = if a.sigma2 == b.sigma2 {
            dd
        } else {
            dd.max(self.theta_and_change(a, b).1.abs() / self.bound.angle)
        };
        dp.max(dg).max(dd)
    }

    /// Linear in position and ψB, the angles the shorter way round;
    /// between the sheets linear in θA through the fold instead of ψB.
    fn interpolate(&self, a: &PlanePoint, b: &PlanePoint, f: f64) -> PlanePoint {
        if a.sigma2 != b.sigma2 {
            return self.across(a, b, f);
        }
        let mut c = self.straight(a, b, f);
        c.decision.psi_b = a.decision.psi_b + f * (b.decision.psi_b - a.decision.psi_b);
        c
    }

    fn is_valid(&self, q: &PlanePoint) -> bool {
        let turn_ok = match &self.turn {
            Some(Turn {
                range: Some([lo, hi]),
                ..
            }) => q.gamma_deg >= lo - 1e-9 && q.gamma_deg <= hi + 1e-9,
            _ => true,
        };
        turn_ok && self.contains(&q.position) && self.posture(q).is_some()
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

    /// The postures within the bound in every joint; between the sheets,
    /// through a valid fold configuration within the bound of both.
    fn continuous(&self, a: &PlanePoint, b: &PlanePoint) -> bool {
        let close = |qa: &Posture, qb: &Posture| {
            self.bound.posture_distance(qa, qb) <= 1.0 + JUMP_TOLERANCE
        };
        match (self.posture(a), self.posture(b)) {
            (Some(qa), Some(qb)) if a.sigma2 == b.sigma2 => close(&qa, &qb),
            (Some(qa), Some(qb)) => self.fold(a, b).is_some_and(|(_, [qfa, qfb])| {
                close(&qa, &qfa) && close(&qfa, &qfb) && close(&qfb, &qb)
            }),
            _ => false,
        }
    }
}
