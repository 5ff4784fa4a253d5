//! Executing a plan's edges with the trajectory follower's rule
//! (`docs/model.md`, "Trajectories at constant orientation"), extended to
//! orientation steps and to branch changes:
//!
//! - a *move* from one pose to the next goes in steps of at most `step` cm
//!   and `max_turn_deg` degrees of γ; at each, on the same branch, the
//!   feasible posture nearest the previous one in the max-norm over (φ1B,
//!   αB, ψB) is taken, and the step is continuous when that distance is
//!   within the bound (20·step degrees, 2·step cm);
//! - a *branch change* at a node switches to the other branch at a decision
//!   feasible on both whose postures are within the bound in every joint:
//!   at the current decision if it is one, else after a self-motion (foot B
//!   fixed) in the current branch's decision space to the change's decision,
//!   in steps within the bound.

use nalgebra::Vector3;

use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Decision, Posture};
use crate::motion::{ContinuityBound, Follower, SETTLE_SCALE, StepBlock};
use crate::random::{Stream, rng, seed_for};
use crate::robot::Robot;
use crate::workspace::BranchChange;
use crate::workspace::Workspace;
use crate::workspace::branch_change;

use super::joint::{self, Aim, Connect, Connected};
use super::step::{Blocked, PlanStep, Planner, StepKind};

/// Tolerance on a jump's distance (in bounds) before it counts as a jump.
const JUMP_TOLERANCE: f64 = 1e-9;

/// The follower ([`Follower`]) over a workspace's poses: foot B's pose of
/// a stack given by (position, γ).
pub(crate) struct Executor<'a> {
    robot: &'a Robot,
    ws: &'a Workspace,
    follower: Follower<'a>,
    pub bound: ContinuityBound,
    step: f64,
    max_turn_deg: f64,
    /// Iterations of one joint-space connection (0: none).
    joint_iterations: usize,
    /// The plan's seed, and the connections made so far (each its own
    /// stream).
    seed: u64,
    connections: u64,
}

impl<'a> Executor<'a> {
    pub(crate) fn new(
        robot: &'a Robot,
        ws: &'a Workspace,
        bound: ContinuityBound,
        step: f64,
        max_turn_deg: f64,
        samples_per_shell: usize,
        seed: u64,
    ) -> Self {
        Executor {
            robot,
            ws,
            follower: Follower::new(
                robot,
                &ws.structure,
                bound,
                samples_per_shell,
                rng(seed, 0, Stream::Plan),
            ),
            bound,
            step,
            max_turn_deg,
            joint_iterations: 0,
            seed,
            connections: 0,
        }
    }

    /// Lets the executor connect on the slice's IK manifold
    /// ([`Executor::connect`]) with `iterations` per connection (0: never).
    pub(crate) fn with_joint(mut self, iterations: usize) -> Self {
        self.joint_iterations = iterations;
        self
    }

    /// Joins `from` to a posture at one of `targets` (positions on the
    /// slice with known feasible decisions there) on `from`'s branch and
    /// orientation, in the joint space (`joint.rs`), with `scale` times the
    /// iterations of one connection; `why` is the block it answers,
    /// returned (with what the search did) when it fails too.
    pub(crate) fn connect(
        &mut self,
        from: &PlanStep,
        targets: &[Aim],
        scale: usize,
        why: Blocked,
    ) -> Result<Vec<PlanStep>, Blocked> {
        if self.joint_iterations == 0 {
            return Err(why);
        }
        self.connections += 1;
        let budget = Connect {
            iterations: self.joint_iterations * scale.max(1),
            seed: seed_for(self.seed, self.connections as usize, Stream::JointPlan),
        };
        let (robot, ws) = (self.robot, self.ws);
        let steps = (self.step, self.max_turn_deg);
        match joint::connect(robot, ws, from, targets, steps, self.bound, budget) {
            Connected::Found(steps) => Ok(steps),
            Connected::NoGoal => Err(why),
            Connected::Budget { iterations } => Err(Blocked {
                reason: format!(
                    "{}; the joint-space search on the slice found no way round in {iterations} iterations (its budget)",
                    why.reason
                ),
                ..why
            }),
        }
    }

    fn make_step(
        &self,
        position: Vector3<f64>,
        gamma_deg: f64,
        branch: Branch,
        (decision, posture): (Decision, Posture),
        jump: f64,
        kind: StepKind,
    ) -> PlanStep {
        let gamma_deg = self.ws.slice.normalise_gamma(gamma_deg);
        PlanStep {
            position,
            gamma_deg,
            rotation: self.ws.slice.rotation_at(gamma_deg),
            branch,
            decision,
            posture,
            jump,
            assessment: assess_in(self.robot, &posture, &self.ws.structure),
            kind,
            planner: Planner::Grid,
        }
    }

    /// The start posture at (position, γ) on `branch`, near `seed` (a grid
    /// node's witness up to half a cell away: a box of
    /// [`SETTLE_SCALE`] × the bound).
    pub(crate) fn start(
        &mut self,
        position: Vector3<f64>,
        gamma_deg: f64,
        branch: Branch,
        seed: &Decision,
    ) -> Result<PlanStep, Blocked> {
        let rotation = self.ws.slice.rotation_at(gamma_deg);
        let found = self
            .follower
            .settle(&position, &rotation, branch, seed, SETTLE_SCALE);
        let (dv, q) = found.ok_or_else(|| Blocked {
            reason: format!(
                "no feasible posture on {} at the start near the grid node's witness",
                branch.label()
            ),
            position,
            after_steps: 0,
        })?;
        Ok(self.make_step(position, gamma_deg, branch, (dv, q), 0.0, StepKind::Start))
    }

    /// Steps from `from` to (position, γ) on its branch: at most `step` cm
    /// and `max_turn_deg` degrees of γ apart.
    pub(crate) fn move_to(
        &mut self,
        from: &PlanStep,
        position: Vector3<f64>,
        gamma_deg: f64,
    ) -> Result<Vec<PlanStep>, Blocked> {
        let dp = position - from.position;
        let dg = self.ws.slice.gamma_change(from.gamma_deg, gamma_deg);
        let m = ((dp.norm() / self.step).ceil())
            .max((dg.abs() / self.max_turn_deg).ceil())
            .max(1.0) as usize;
        let aims: Vec<(Vector3<f64>, f64)> = (1..=m)
            .map(|k| {
                let f = k as f64 / m as f64;
                (from.position + dp * f, from.gamma_deg + dg * f)
            })
            .collect();
        let slice = &self.ws.slice;
        let poses = aims.iter().map(|(p, g)| (*p, slice.rotation_at(*g)));
        let (steps, mut block) = self.follower.follow(from.branch, &from.decision, poses);
        let mut out: Vec<PlanStep> = Vec::with_capacity(steps.len());
        for (k, (s, (p, g))) in steps.iter().zip(&aims).enumerate() {
            // The follower bounds the decision; a plan bounds every joint.
            let prev = out.last().map_or(&from.posture, |s: &PlanStep| &s.posture);
            let jump = self.bound.posture_distance(prev, &s.posture);
            if jump > 1.0 + JUMP_TOLERANCE {
                block = Some((k, StepBlock::Jump(jump)));
                break;
            }
            let taken = (s.decision, s.posture);
            out.push(self.make_step(*p, *g, from.branch, taken, jump, StepKind::Move));
        }
        let Some((k, why)) = block else {
            return Ok(out);
        };
        let (p, g) = aims[k];
        let reason = match why {
            StepBlock::NoPosture => format!(
                "no feasible posture on {} within the continuity bound at ({:.2}, {:.2}, {:.2}) cm, γ = {g:.1}°",
                from.branch.label(),
                p.x,
                p.y,
                p.z
            ),
            StepBlock::Jump(j) => format!(
                "the nearest feasible posture on {} at ({:.2}, {:.2}, {:.2}) cm, γ = {g:.1}° is {j:.2}× the continuity bound away in some joint",
                from.branch.label(),
                p.x,
                p.y,
                p.z
            ),
        };
        Err(Blocked {
            reason,
            position: out.last().unwrap_or(from).position,
            after_steps: 0,
        })
    }

    /// Steps from `from` (at the node's pose) through the branch change `c`
    /// to `to_branch`.
    pub(crate) fn change(
        &mut self,
        from: &PlanStep,
        c: &BranchChange,
        to_branch: Branch,
    ) -> Result<Vec<PlanStep>, Blocked> {
        let (p, g) = (from.position, from.gamma_deg);
        let rotation = self.ws.slice.rotation_at(g);
        let setups = [
            self.follower.setup_for(&rotation, from.branch),
            self.follower.setup_for(&rotation, to_branch),
        ];
        let problems = [setups[0].node(&p), setups[1].node(&p)];
        let mut out: Vec<PlanStep> = Vec::new();
        // At the current decision if the branches meet there, else at the
        // change's after a self-motion.
        let target = if branch_change::meet(&problems, &from.decision, &self.bound).is_some() {
            from.decision
        } else {
            let target = problems[0].normalise(c.decision);
            out = match self.self_motion(from, target) {
                Ok(steps) => steps,
                Err(b) => {
                    let other = problems[1].normalise(c.decision);
                    let (steps, changed) =
                        self.change_by_joint(from, to_branch, target, other, b)?;
                    if changed {
                        return Ok(steps);
                    }
                    steps
                }
            };
            target
        };
        let (Some(qa), Some(qb)) = (problems[0].evaluate(&target), problems[1].evaluate(&target))
        else {
            return Err(Blocked {
                reason: format!(
                    "the branch-change posture at ({:.2}, {:.2}, {:.2}) cm is not feasible on both branches",
                    p.x, p.y, p.z
                ),
                position: p,
                after_steps: 0,
            });
        };
        let jump = self.bound.posture_distance(&qa, &qb);
        if jump > 1.0 + 1e-9 {
            return Err(Blocked {
                reason: format!(
                    "the postures of {} and {} differ by {jump:.2}× the continuity bound",
                    from.branch.label(),
                    to_branch.label()
                ),
                position: p,
                after_steps: 0,
            });
        }
        out.push(self.make_step(p, g, to_branch, (target, qb), jump, StepKind::BranchChange));
        Ok(out)
    }

    /// Where the self-motion to the change's decision `target` blocked
    /// (`b`): the joint space, foot B free to move on the slice. Over both
    /// sheets when the planner reaches `to_branch` (the hip flips wherever
    /// the legs allow, the search ends on it at this node at `other`, the
    /// change's decision there: true), else to `target` and back (false).
    fn change_by_joint(
        &mut self,
        from: &PlanStep,
        to_branch: Branch,
        target: Decision,
        other: Decision,
        mut b: Blocked,
    ) -> Result<(Vec<PlanStep>, bool), Blocked> {
        b.reason += &format!(
            " (towards the posture where it meets {})",
            to_branch.label()
        );
        let over_both = joint::reaches_branch(self.ws, from.branch, to_branch);
        let aim = Aim {
            position: from.position,
            gamma_deg: from.gamma_deg,
            decisions: vec![if over_both { other } else { target }],
            draw: over_both,
            sigma2: over_both.then(|| to_branch.sigma2()),
        };
        Ok((self.connect(from, &[aim], 1, b)?, over_both))
    }

    /// Steps of a self-motion at `from`'s pose (foot B fixed) to `target`:
    /// [`Follower::self_motion`].
    pub(crate) fn self_motion(
        &mut self,
        from: &PlanStep,
        target: Decision,
    ) -> Result<Vec<PlanStep>, Blocked> {
        let (p, g) = (from.position, from.gamma_deg);
        let rotation = self.ws.slice.rotation_at(g);
        let moved = self
            .follower
            .self_motion(&p, &rotation, from.branch, &from.decision, &target);
        let blocked = || Blocked {
            reason: format!(
                "no continuous self-motion on {} at ({:.2}, {:.2}, {:.2}) cm",
                from.branch.label(),
                p.x,
                p.y,
                p.z
            ),
            position: p,
            after_steps: 0,
        };
        let steps = moved.ok_or_else(blocked)?;
        let mut out: Vec<PlanStep> = Vec::with_capacity(steps.len());
        for s in &steps {
            let prev = out.last().map_or(&from.posture, |s| &s.posture);
            let jump = self.bound.posture_distance(prev, &s.posture);
            if jump > 1.0 + JUMP_TOLERANCE {
                return Err(blocked());
            }
            let taken = (s.decision, s.posture);
            out.push(self.make_step(p, g, from.branch, taken, jump, StepKind::SelfMotion));
        }
        Ok(out)
    }
}
