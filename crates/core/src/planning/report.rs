//! plan.json (`docs/planning.md`): a plan, its steps and the straight line
//! it is compared with, as serde types (cm, degrees, rotations as the rows
//! of ᴬR_B, postures in `hyrecro fk`'s input fields).

use serde::Serialize;

use super::{Plan, PlanOutcome, PlanStep, Planner, StepKind};
use crate::formats::{BranchRecord, PostureRecord, rotation_rows};
use crate::robot::Robot;
use crate::structure::Structure;
use crate::timing::{JointLimits, Timeline, joints_of};
use crate::trajectory::{Outcome, Trajectory};
use crate::workspace::Workspace;

/// The whole of plan.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// `found` or `no_path`.
    pub status: &'static str,
    /// Why there is no plan (`no_path` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Distance travelled by foot B (cm; `found` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_cm: Option<f64>,
    /// Total turn of foot B, Σ|Δγ| (degrees; `found` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_deg: Option<f64>,
    /// Branch changes executed (`found` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub branch_changes: Option<usize>,
    /// How often the follower blocked and the route was planned again.
    pub replans: usize,
    /// Why it blocked each time, in order.
    pub blocks: Vec<String>,
    /// Every step, the start first (`found` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<Vec<StepRecord>>,
    /// The runs of consecutive steps made by one planner, in order
    /// (`found` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segments: Option<Vec<Segment>>,
    /// The straight line from the start to the goal, for comparison.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub straight_line: Option<StraightLine>,
    /// Gravity in {A} (m/s²) the plan was made under; `null` for none.
    pub gravity: Option<[f64; 3]>,
    /// The motion's duration by the time law (s; `found` only, `null` when
    /// the robot file gives no speeds and accelerations).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<Option<f64>>,
}

/// One step of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// Foot B's position in {A} (cm).
    pub position: [f64; 3],
    /// γ of the orientation (degrees; 0 without a stack).
    pub gamma_deg: f64,
    /// ᴬR_B, rows.
    pub rotation: [[f64; 3]; 3],
    /// The posture's branch.
    pub branch: BranchRecord,
    /// What the step does.
    pub kind: StepKind,
    /// The posture (degrees, cm).
    pub posture: PostureRecord,
    /// Which planner made the step: `grid` or `joint`.
    pub planner: Planner,
    /// Under gravity, the posture's load factor k* (support on foot A);
    /// `null` without gravity.
    pub load_factor: Option<f64>,
    /// The step's arrival time from the start by the time law (s); `null`
    /// when the robot file gives no speeds and accelerations.
    pub t: Option<f64>,
}

/// A run of consecutive steps made by one planner.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// `grid` (the follower along the grid's route) or `joint` (the
    /// joint-space planner).
    pub planner: Planner,
    /// Index of its first step.
    pub first_step: usize,
    /// Index of its last step.
    pub last_step: usize,
}

/// The segments of `steps` (the start step is the follower's: `grid`).
pub fn segments(steps: &[PlanStep]) -> Vec<Segment> {
    let mut out: Vec<Segment> = Vec::new();
    for (k, s) in steps.iter().enumerate() {
        match out.last_mut() {
            Some(g) if g.planner == s.planner => g.last_step = k,
            _ => out.push(Segment {
                planner: s.planner,
                first_step: k,
                last_step: k,
            }),
        }
    }
    out
}

/// The straight-line attempt beside a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StraightLine {
    /// The branch it kept.
    pub branch: BranchRecord,
    /// `reached`, `blocked` or `no_start`.
    pub outcome: &'static str,
    /// The attempt in words.
    pub description: String,
}

impl From<&PlanStep> for StepRecord {
    fn from(s: &PlanStep) -> Self {
        StepRecord {
            position: [s.position.x, s.position.y, s.position.z],
            gamma_deg: s.gamma_deg,
            rotation: rotation_rows(s.rotation.matrix()),
            branch: s.branch.into(),
            kind: s.kind,
            posture: (&s.posture).into(),
            planner: s.planner,
            load_factor: None,
            t: None,
        }
    }
}

impl StraightLine {
    /// The attempt `t` over `ws`, described; on a stack it keeps the
    /// start's layer (it reaches the goal's position, not its orientation),
    /// and says so.
    pub fn new(t: &Trajectory, ws: &Workspace) -> Self {
        let at = if ws.slice.grid.layers > 1 {
            "at the start's orientation: "
        } else {
            ""
        };
        StraightLine {
            branch: t.branch.into(),
            outcome: match &t.outcome {
                Outcome::Reached => "reached",
                Outcome::Blocked { .. } => "blocked",
                Outcome::NoStart { .. } => "no_start",
            },
            description: format!("{at}{}", t.describe(ws)),
        }
    }
}

impl PlanReport {
    /// The report of `plan`, with the straight line beside it if given.
    pub fn new(plan: &Plan, straight: Option<StraightLine>) -> Self {
        let blocks = plan.blocks.iter().map(|b| b.reason.clone()).collect();
        let found = plan.outcome == PlanOutcome::Found;
        PlanReport {
            status: if found { "found" } else { "no_path" },
            reason: match &plan.outcome {
                PlanOutcome::NoPath { reason } => Some(reason.to_string()),
                PlanOutcome::Found => None,
            },
            length_cm: found.then(|| plan.length_cm()),
            rotation_deg: found.then(|| plan.rotation_deg()),
            branch_changes: found.then(|| plan.branch_changes()),
            replans: plan.replans,
            blocks,
            steps: found.then(|| plan.steps.iter().map(StepRecord::from).collect()),
            segments: found.then(|| segments(&plan.steps)),
            straight_line: straight,
            gravity: None,
            duration_s: None,
        }
    }

    /// The report with what needs the robot: each step's time by the time
    /// law and the whole duration, and under the gravity of `structure`
    /// (the plan's obstacles in {A}) that gravity and each step's load
    /// factor.
    pub fn with_robot(mut self, robot: &Robot, plan: &Plan, structure: &Structure) -> Self {
        if let Some(steps) = &mut self.steps {
            let timeline = plan_timeline(robot, plan);
            for (k, record) in steps.iter_mut().enumerate() {
                record.t = timeline.as_ref().map(|tl| tl.times[k]);
            }
            self.duration_s = Some(timeline.map(|tl| tl.duration()));
        }
        let Some(support) = structure.support() else {
            return self;
        };
        let g = support.gravity;
        self.gravity = Some([g.x, g.y, g.z]);
        if let Some(steps) = &mut self.steps {
            for (record, step) in steps.iter_mut().zip(&plan.steps) {
                record.load_factor = Some(support.load_factor(robot, &step.posture).value());
            }
        }
        self
    }

    /// plan.json's text: pretty JSON, keys in alphabetical order.
    pub fn to_json_text(&self) -> String {
        // Through a `Value` (keys sorted), as the file has always been written.
        let value = serde_json::to_value(self).expect("plain values serialise");
        serde_json::to_string_pretty(&value).expect("a JSON value prints")
    }
}

/// The plan's steps timed by the time law (foot A holds throughout), or
/// `None` when the robot file lacks a speed or acceleration.
pub fn plan_timeline(robot: &Robot, plan: &Plan) -> Option<Timeline> {
    let limits = JointLimits::of(robot).ok()?;
    let points: Vec<_> = plan
        .steps
        .iter()
        .map(|s| joints_of(robot, &s.posture))
        .collect();
    Some(Timeline::new(&points, &limits))
}
