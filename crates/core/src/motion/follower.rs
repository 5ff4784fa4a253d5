//! The follower (`docs/model.md`, "Trajectories at constant orientation"):
//! foot B moves through a sequence of poses; at each, on the same branch,
//! the feasible posture nearest the previous one in the max-norm over (φ1B
//! and αB against the angle bound, ψB against the length bound) is taken,
//! and the step continues the motion when that distance is at most 1. A
//! constant-orientation trajectory is the follower at a fixed orientation;
//! a plan's moves turn foot B as they go.

use nalgebra::{Rotation3, Vector3};
use rand::rngs::SmallRng;

use super::{ContinuityBound, nearest_feasible};
use crate::feasibility::BranchSetup;
use crate::interval::Interval;
use crate::kinematics::{Branch, Decision, Posture, wrap_angle};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::structure::Structure;

/// How much larger than the bound the box is where the start posture is
/// sought around its seed (a grid node's witness, up to half a cell away).
pub const SETTLE_SCALE: f64 = 4.0;

/// Tolerance on a jump's distance (in bounds) before it counts as a jump.
const JUMP_TOLERANCE: f64 = 1e-9;

/// One posture of a followed motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowedStep {
    /// Foot B's position in {A} (cm).
    pub position: Vector3<f64>,
    /// Foot B's orientation ᴬR_B.
    pub rotation: Rotation3<f64>,
    /// The decision variables of the posture (αB the orientation's own in
    /// case 1).
    pub decision: Decision,
    /// The posture.
    pub posture: Posture,
    /// Distance from the previous posture's decision in bounds (≤ 1).
    pub jump: f64,
}

/// Why the follower stopped at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum StepBlock {
    /// No feasible posture on the branch within the bound of the previous
    /// one.
    NoPosture,
    /// The nearest feasible posture is further than the bound: the pose's
    /// orientation moved αB (case 1) by more than it allows.
    Jump(f64),
}

/// The follower over one robot and structure, with its own seeded random
/// stream (the local search draws from it, in a fixed order).
pub struct Follower<'a> {
    robot: &'a Robot,
    structure: &'a Structure,
    /// The continuity bound of one step.
    pub bound: ContinuityBound,
    samples_per_shell: usize,
    psi_range: Interval,
    rng: SmallRng,
    /// The setup of the last orientation and branch used.
    setup: Option<(Rotation3<f64>, Branch, BranchSetup<'a>)>,
}

impl<'a> Follower<'a> {
    /// A follower of `robot` among `structure`'s beams, keeping `bound`,
    /// drawing `samples_per_shell` candidates per search shell from `rng`.
    pub(crate) fn new(
        robot: &'a Robot,
        structure: &'a Structure,
        bound: ContinuityBound,
        samples_per_shell: usize,
        rng: SmallRng,
    ) -> Self {
        Follower {
            robot,
            structure,
            bound,
            samples_per_shell,
            psi_range: leg_length_range(robot),
            rng,
            setup: None,
        }
    }

    /// The random stream (what explains a block draws from it next).
    pub(crate) fn rng(&mut self) -> &mut SmallRng {
        &mut self.rng
    }

    /// The kernel's setup of `rotation` on `branch`, among the follower's
    /// beams.
    pub(crate) fn setup_for(&self, rotation: &Rotation3<f64>, branch: Branch) -> BranchSetup<'a> {
        BranchSetup::with_psi_range(
            self.robot,
            rotation.matrix(),
            branch,
            self.structure,
            self.psi_range,
        )
    }

    /// Makes the kept setup that of `rotation` on `branch` (kept while they
    /// stay the same).
    fn setup(&mut self, rotation: &Rotation3<f64>, branch: Branch) {
        let stale = self
            .setup
            .as_ref()
            .is_none_or(|(r, b, _)| r != rotation || *b != branch);
        if stale {
            self.setup = Some((*rotation, branch, self.setup_for(rotation, branch)));
        }
    }

    /// The feasible posture nearest `seed` at the pose within `scale` times
    /// the bound (the start of a motion: [`SETTLE_SCALE`]).
    pub(crate) fn settle(
        &mut self,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        branch: Branch,
        seed: &Decision,
        scale: f64,
    ) -> Option<(Decision, Posture)> {
        let (angle, psi) = (scale * self.bound.angle, scale * self.bound.psi);
        let samples = self.samples_per_shell;
        self.setup(rotation, branch);
        let setup = &self.setup.as_ref().expect("set above").2;
        let problem = setup.node(position);
        nearest_feasible(&problem, seed, angle, psi, samples, &mut self.rng)
    }

    /// One step to the pose from the previous decision `prev` on `branch`.
    pub(crate) fn step(
        &mut self,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        branch: Branch,
        prev: &Decision,
    ) -> Result<FollowedStep, StepBlock> {
        let (dv, posture) = self
            .settle(position, rotation, branch, prev, 1.0)
            .ok_or(StepBlock::NoPosture)?;
        let jump = self.bound.decision_distance(&dv, prev);
        if jump > 1.0 + JUMP_TOLERANCE {
            return Err(StepBlock::Jump(jump));
        }
        Ok(FollowedStep {
            position: *position,
            rotation: *rotation,
            decision: dv,
            posture,
            jump,
        })
    }

    /// Follows `poses` (position, orientation) on `branch` from the
    /// decision `from`: every step taken, and where and why it stopped
    /// (the index into `poses`) if it did.
    pub(crate) fn follow(
        &mut self,
        branch: Branch,
        from: &Decision,
        poses: impl IntoIterator<Item = (Vector3<f64>, Rotation3<f64>)>,
    ) -> (Vec<FollowedStep>, Option<(usize, StepBlock)>) {
        let mut steps: Vec<FollowedStep> = Vec::new();
        for (k, (p, r)) in poses.into_iter().enumerate() {
            let prev = steps.last().map_or(*from, |s| s.decision);
            match self.step(&p, &r, branch, &prev) {
                Ok(s) => steps.push(s),
                Err(block) => return (steps, Some((k, block))),
            }
        }
        (steps, None)
    }

    /// A self-motion at a fixed pose (foot B still): the legs move in the
    /// branch's decision space from `from` to `target` (feasible there)
    /// along the straight line, the angles the shorter way round, each
    /// posture within half the bound of its aim and within the bound of the
    /// previous one. `None` where no such posture exists.
    pub(crate) fn self_motion(
        &mut self,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        branch: Branch,
        from: &Decision,
        target: &Decision,
    ) -> Option<Vec<FollowedStep>> {
        let (angle, psi) = (0.5 * self.bound.angle, 0.5 * self.bound.psi);
        let (bound, samples) = (self.bound, self.samples_per_shell);
        self.setup(rotation, branch);
        let setup = &self.setup.as_ref().expect("set above").2;
        let problem = setup.node(position);
        let target = problem.normalise(*target);
        let n = (2.0 * bound.decision_distance(from, &target))
            .ceil()
            .max(1.0) as usize;
        let mut out: Vec<FollowedStep> = Vec::with_capacity(n);
        for k in 1..=n {
            let aim = lerp(from, &target, k as f64 / n as f64);
            let prev = out.last().map_or(*from, |s| s.decision);
            let found = match problem.evaluate(&aim) {
                Some(q) => Some((aim, q)),
                None if k < n => {
                    nearest_feasible(&problem, &aim, angle, psi, samples, &mut self.rng)
                }
                None => None,
            };
            let (decision, posture) = found?;
            let jump = bound.decision_distance(&decision, &prev);
            if jump > 1.0 + JUMP_TOLERANCE {
                return None;
            }
            out.push(FollowedStep {
                position: *position,
                rotation: *rotation,
                decision,
                posture,
                jump,
            });
        }
        Some(out)
    }
}

/// The decision a fraction `f` of the way from `a` to `b`, angles the
/// shorter way round.
fn lerp(a: &Decision, b: &Decision, f: f64) -> Decision {
    Decision {
        phi1_b: a.phi1_b + f * wrap_angle(b.phi1_b - a.phi1_b),
        psi_b: a.psi_b + f * (b.psi_b - a.psi_b),
        alpha_b: a.alpha_b + f * wrap_angle(b.alpha_b - a.alpha_b),
    }
}
