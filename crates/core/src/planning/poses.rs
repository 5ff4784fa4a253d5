//! Plans between two poses of foot B that no slice or stack holds (e.g.
//! from the face of one beam to the face of another, with the rotation
//! between them): RRT-Connect in the stance's posture space
//! ([`plan_between`]), the planner choosing the branch and the posture
//! family. Where foot B starts or ends flush on a beam face, the first and
//! last [`PosePlanOptions::approach_cm`] of its motion go along the face's
//! normal (a retreat and an approach at constant orientation, by the
//! follower, every joint within the bound), as magnets and grippers need.

use nalgebra::{Rotation3, Vector3};

use super::step::{PlanStep, Planner, StepKind};
use super::{Plan, PlanOutcome};
use crate::collision::Obb;
use crate::error::{Error, Result};
use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Case, Pose, Posture, forward};
use crate::motion::{
    Follower, JointOutcome, JointPlan, JointPlanOptions, NoJointPath, PoseSetError, StanceSpace,
    Start, check_pose, plan_between, pose_postures,
};
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::structure::Structure;

/// Tolerance on a jump's distance (in bounds) before it counts as a jump.
const JUMP_TOLERANCE: f64 = 1e-9;

/// Candidates of the search from each follower shell.
const SAMPLES_PER_SHELL: usize = 200;

/// How a pose-to-pose plan is made.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PosePlanOptions {
    /// The joint-space search: seed, budget, continuity bound, sweep bound.
    pub joint: JointPlanOptions,
    /// How far (cm) foot B leaves a beam face along its normal before the
    /// free motion, and comes back to one after it (0: no approach or
    /// retreat).
    pub approach_cm: f64,
    /// Largest step of foot B on the approach and retreat (cm).
    pub step: f64,
}

impl Default for PosePlanOptions {
    /// The joint planner's defaults, 1 cm approach and retreat in steps of
    /// 0.25 cm.
    fn default() -> Self {
        PosePlanOptions {
            joint: JointPlanOptions::default(),
            approach_cm: 1.0,
            step: 0.25,
        }
    }
}

impl PosePlanOptions {
    /// Checks every option; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        self.joint.validate()?;
        if !(self.approach_cm.is_finite() && self.approach_cm >= 0.0) {
            return Err(Error::invalid(
                "approach_cm",
                format!("{} cm: a length ≥ 0", self.approach_cm),
            ));
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(Error::invalid(
                "step",
                format!("{} cm: a positive length", self.step),
            ));
        }
        Ok(())
    }
}

/// A pose-to-pose plan and the joint-space search behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct PosePlan {
    /// The steps (approach and retreat: [`StepKind::Retreat`],
    /// [`StepKind::Approach`]; the rest [`Planner::Joint`] moves).
    pub plan: Plan,
    /// The search (`None` when it did not run: no retreat or approach).
    pub search: Option<JointPlan>,
}

/// The face normal foot B stands flush on at `pose`, if any.
pub(crate) fn footing_normal(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
) -> Option<Vector3<f64>> {
    let foot = Obb::foot(robot, &pose.translation.vector, pose.rotation.matrix());
    structure.footing(&foot).map(|f| f.normal)
}

/// The far end of a retreat or approach line, as the joint search's end.
fn end_of(line: &[Posture]) -> Start {
    Start::Postures(line.last().copied().into_iter().collect())
}

/// A plan step at posture `q` (pose by forward kinematics).
fn step_of(
    robot: &Robot,
    structure: &Structure,
    q: &Posture,
    jump: f64,
    kind: StepKind,
) -> PlanStep {
    let pose = forward(robot, q);
    let case = Case::of_rotation(pose.rotation.matrix());
    PlanStep {
        position: pose.translation.vector,
        gamma_deg: 0.0,
        rotation: pose.rotation,
        branch: Branch::of_posture(q, case),
        decision: q.decision(),
        posture: *q,
        jump,
        assessment: assess_in(robot, q, structure),
        kind,
        planner: Planner::Joint,
    }
}

/// Foot B along the straight line from `q`'s pose by `offset` (cm, {A}) at
/// constant orientation, on `q`'s branch: the postures after `q`, each
/// within the bound of the previous one in every joint; `None` where the
/// follower blocks.
fn along_line(
    robot: &Robot,
    structure: &Structure,
    q: &Posture,
    offset: Vector3<f64>,
    options: &PosePlanOptions,
) -> Option<Vec<Posture>> {
    let pose = forward(robot, q);
    let rotation: Rotation3<f64> = pose.rotation;
    let case = Case::of_rotation(rotation.matrix());
    let branch = Branch::of_posture(q, case);
    let bound = options.joint.bound;
    let n = (offset.norm() / options.step).ceil().max(1.0) as usize;
    let stream = rng(options.joint.seed, 1, Stream::Plan);
    let mut follower = Follower::new(robot, structure, bound, SAMPLES_PER_SHELL, stream);
    let p0 = pose.translation.vector;
    let poses = (1..=n).map(|k| (p0 + offset * (k as f64 / n as f64), rotation));
    let (steps, block) = follower.follow(branch, &q.decision(), poses);
    if block.is_some() {
        return None;
    }
    let mut prev = *q;
    let mut out = Vec::with_capacity(steps.len());
    for s in steps {
        if bound.posture_distance(&prev, &s.posture) > 1.0 + JUMP_TOLERANCE {
            return None;
        }
        prev = s.posture;
        out.push(s.posture);
    }
    Some(out)
}

/// The postures of `pose` and, for each in turn, the line by `offset`:
/// the first that gets through, as (posture at the pose, the line's
/// postures); the inner `Err` says why none did. `Err` when the pose has
/// no feasible posture (the error names `field` and the furthest
/// constraint reached).
fn leave(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    offset: Vector3<f64>,
    options: &PosePlanOptions,
    (role, field): (&'static str, &str),
) -> Result<std::result::Result<(Posture, Vec<Posture>), String>> {
    let space = StanceSpace::new(robot, structure, options.joint.bound);
    let seed = options.joint.seed.wrapping_add(u64::from(role == "start"));
    let set = match pose_postures(&space, pose, &options.joint.pose_set, seed, role) {
        Ok(set) => set,
        Err(PoseSetError::NoPosture(e)) => return Err(Error::invalid(field, e.to_string())),
        Err(PoseSetError::Options(e)) => return Err(e),
    };
    let kept = set.len();
    Ok(set
        .into_iter()
        .find_map(|p| {
            along_line(robot, structure, &p.posture, offset, options).map(|l| (p.posture, l))
        })
        .ok_or_else(|| {
            format!(
                "foot B cannot move {:.2} cm along the face normal from the {role} pose at constant orientation (tried {kept} postures there)",
                offset.norm()
            )
        }))
}

/// Plans foot B from pose `from` to pose `to` (in {A}) among `structure`'s
/// beams, foot A fixed (see the module docs). `Err` for invalid options
/// a pose that is not one, or a pose without a feasible posture on any
/// branch (the error names the field, `from` or `to`, and the furthest
/// constraint reached); a blocked approach or retreat and an exhausted
/// budget are [`PlanOutcome::NoPath`] with the reason.
pub fn plan_poses(
    robot: &Robot,
    structure: &Structure,
    from: &Pose,
    to: &Pose,
    options: &PosePlanOptions,
) -> Result<PosePlan> {
    plan_from(robot, structure, &Start::Pose(*from), to, options)
}

/// [`plan_poses`] from a start pose or from given postures (the first is
/// the robot's: the one a retreat starts from; each must be feasible).
pub(crate) fn plan_from(
    robot: &Robot,
    structure: &Structure,
    start_at: &Start,
    to: &Pose,
    options: &PosePlanOptions,
) -> Result<PosePlan> {
    options.validate()?;
    let from = &start_pose(robot, start_at)?;
    check_pose(to, "to")?;
    let mut plan = Plan {
        outcome: PlanOutcome::Found,
        steps: Vec::new(),
        route: Vec::new(),
        replans: 0,
        blocks: Vec::new(),
    };
    let no_path = |mut plan: Plan, reason: String| {
        plan.outcome = PlanOutcome::NoPath {
            reason: super::NoPlan::Poses(reason),
        };
        Ok(PosePlan { plan, search: None })
    };
    let d = options.approach_cm;
    let offset = |p: &Pose| {
        footing_normal(robot, structure, p)
            .filter(|_| d > 0.0)
            .map(|n| n * d)
    };
    // The retreat: the start's posture and the line away from the face.
    let (start, retreat) = match offset(from) {
        Some(o) => match retreat_line(robot, structure, start_at, from, o, options)? {
            Ok((q, line)) => (end_of(&line), Some((q, line))),
            Err(why) => return no_path(plan, why),
        },
        None => (start_at.clone(), None),
    };
    // The approach, found backwards: from the goal away from its face.
    let (goal, approach) = match offset(to) {
        Some(o) => match leave(robot, structure, to, o, options, ("goal", "to"))? {
            Ok((q, line)) => (end_of(&line), Some((q, line))),
            Err(why) => return no_path(plan, why),
        },
        None => (Start::Pose(*to), None),
    };
    let search = plan_between(robot, structure, &start, &goal, &options.joint)?;
    let path = match &search.outcome {
        JointOutcome::Found(p) => p,
        JointOutcome::NotFound(NoJointPath::NoStartPosture(e)) => {
            return Err(Error::invalid("from", e.to_string()));
        }
        JointOutcome::NotFound(NoJointPath::NoGoalPosture(e)) => {
            return Err(Error::invalid("to", e.to_string()));
        }
        JointOutcome::NotFound(why) => {
            let reason = super::NoPlan::Poses(why.to_string());
            plan.outcome = PlanOutcome::NoPath { reason };
            return Ok(PosePlan {
                plan,
                search: Some(search),
            });
        }
    };
    let middle: Vec<&Posture> = path.steps.iter().map(|s| &s.posture).collect();
    let stitched = Stitched {
        retreat: retreat.as_ref(),
        middle: &middle,
        approach: approach.as_ref(),
    };
    plan.steps = stitched.steps(robot, structure, options);
    Ok(PosePlan {
        plan,
        search: Some(search),
    })
}

/// Foot B's pose at the start: the given pose (checked), or the first
/// given posture's.
fn start_pose(robot: &Robot, start_at: &Start) -> Result<Pose> {
    match start_at {
        Start::Pose(p) => {
            check_pose(p, "from")?;
            Ok(*p)
        }
        Start::Postures(list) => match list.first() {
            Some(q) => Ok(forward(robot, q)),
            None => Err(Error::invalid("from", "no posture given")),
        },
    }
}

/// The retreat from the start's face by `offset` (cm): from the first
/// given posture along the line, or from the start pose's postures
/// ([`leave`]); the inner `Err` says why there is none.
fn retreat_line(
    robot: &Robot,
    structure: &Structure,
    start_at: &Start,
    from: &Pose,
    offset: Vector3<f64>,
    options: &PosePlanOptions,
) -> Result<std::result::Result<(Posture, Vec<Posture>), String>> {
    let Start::Postures(list) = start_at else {
        return leave(robot, structure, from, offset, options, ("start", "from"));
    };
    Ok(
        match along_line(robot, structure, &list[0], offset, options) {
            Some(line) => Ok((list[0], line)),
            None => Err(format!(
                "foot B cannot move {:.2} cm along the face normal from the given start posture at constant orientation",
                offset.norm()
            )),
        },
    )
}

/// A pose plan's postures in order: the retreat (its start posture and
/// line), the joint-space path (its first posture is the retreat's end
/// when there is one), the approach (its line backwards to the goal's
/// posture).
struct Stitched<'a> {
    retreat: Option<&'a (Posture, Vec<Posture>)>,
    middle: &'a [&'a Posture],
    approach: Option<&'a (Posture, Vec<Posture>)>,
}

impl Stitched<'_> {
    /// The plan's steps, each with its jump from the one before and its
    /// kind (start, retreat, move, approach).
    fn steps(
        &self,
        robot: &Robot,
        structure: &Structure,
        options: &PosePlanOptions,
    ) -> Vec<PlanStep> {
        let mut postures: Vec<(&Posture, StepKind)> = Vec::new();
        if let Some((q, line)) = self.retreat {
            postures.push((q, StepKind::Start));
            postures.extend(line.iter().map(|p| (p, StepKind::Retreat)));
        }
        for (k, q) in self.middle.iter().enumerate() {
            match (k, self.retreat.is_some()) {
                (0, true) => {}
                (0, false) => postures.push((q, StepKind::Start)),
                _ => postures.push((q, StepKind::Move)),
            }
        }
        if let Some((q, line)) = self.approach {
            let back = line.iter().rev().skip(1).chain(std::iter::once(q));
            postures.extend(back.map(|p| (p, StepKind::Approach)));
        }
        let bound = options.joint.bound;
        let mut steps: Vec<PlanStep> = Vec::with_capacity(postures.len());
        for (q, kind) in postures {
            let jump = steps
                .last()
                .map_or(0.0, |s| bound.posture_distance(&s.posture, q));
            steps.push(step_of(robot, structure, q, jump, kind));
        }
        steps
    }
}
