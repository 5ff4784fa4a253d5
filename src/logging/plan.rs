//! Planned motions (timeline `step`): the route over the workspace or the
//! stack, the robot moving, its actuators, separation and γ, and the
//! events (start, branch changes, replans, goal).

use rerun::{Color, LineStrips3D, Points3D, RecordingStream, Scalars, TextLog, TextLogLevel};

use super::error::Result;
use super::slice2d::Plane;
use super::workspace::STACK_CM_PER_DEG;
use super::{branch_color, colors, log_robot, shade, vec3};
use crate::kinematics::{ACTUATOR_NAMES, Branch};
use crate::planning::{Plan, PlanOutcome, PlanStep, Planner, StepKind};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// Where a step is in the stack's space `stack/`: the slice's plane, and
/// γ scaled by [`STACK_CM_PER_DEG`] along its normal.
fn in_stack(ws: &Workspace, s: &PlanStep) -> [f32; 3] {
    let n = Plane::of(&ws.slice.grid).normal();
    let mut p = vec3(&s.position);
    p[n] = (s.gamma_deg * STACK_CM_PER_DEG) as f32;
    p
}

/// The steps split into runs on one branch (a branch change starts a run).
fn runs(steps: &[PlanStep]) -> Vec<(Branch, &[PlanStep])> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=steps.len() {
        if k == steps.len() || steps[k].branch != steps[start].branch {
            out.push((steps[start].branch, &steps[start..k]));
            start = k;
        }
    }
    out
}

/// The runs of consecutive joint-space steps, each with the step before
/// it (where it leaves the grid's route).
fn joint_runs(steps: &[PlanStep]) -> Vec<&[PlanStep]> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < steps.len() {
        if steps[k].planner != Planner::Joint {
            k += 1;
            continue;
        }
        let start = k.saturating_sub(1);
        while k < steps.len() && steps[k].planner == Planner::Joint {
            k += 1;
        }
        out.push(&steps[start..k]);
    }
    out
}

/// Logs a step's actuator lengths (`plots/actuators/…`, cm) and the
/// smallest separation of the legs (`plots/separation`, cm) at the
/// current time.
pub(crate) fn log_posture_plots(rec: &RecordingStream, robot: &Robot, s: &PlanStep) -> Result<()> {
    let (lengths, separation) = plot_values(robot, s);
    for (name, length) in ACTUATOR_NAMES.iter().zip(lengths) {
        rec.log(format!("plots/actuators/{name}"), &Scalars::single(length))?;
    }
    rec.log("plots/separation", &Scalars::single(separation))?;
    Ok(())
}

/// What the plots show of a step: its actuator lengths (cm, in
/// `ACTUATOR_NAMES`' order) and the legs' smallest separation (cm).
pub(crate) fn plot_values(robot: &Robot, s: &PlanStep) -> ([f64; 8], f64) {
    let lengths = s
        .posture
        .actuator_segments(robot)
        .map(|seg| (seg[1] - seg[0]).norm());
    (lengths, s.assessment.interference.min_separation)
}

/// Logs the joint-space segments of a plan over its route (static).
fn log_joint_segments(rec: &RecordingStream, plan: &Plan) -> Result<()> {
    let runs = joint_runs(&plan.steps);
    if runs.is_empty() {
        return Ok(());
    }
    rec.log_static(
        "world/plan/joint",
        &LineStrips3D::new(
            runs.iter()
                .map(|r| r.iter().map(|s| vec3(&s.position)).collect::<Vec<_>>()),
        )
        .with_colors([Color::from_rgb(255, 80, 220)])
        .with_radii([0.5])
        .with_labels(
            runs.iter()
                .map(|r| format!("joint-space planner: {} steps", r.len().saturating_sub(1))),
        ),
    )?;
    Ok(())
}

/// Logs a plan: the executed route (static, one colour per branch) in the
/// world and in the stack's space, then the robot on timeline `step`.
pub fn log_plan(rec: &RecordingStream, robot: &Robot, ws: &Workspace, plan: &Plan) -> Result<()> {
    log_plan_in(rec, robot, Some(ws), plan)
}

/// [`log_plan`] over a workspace, or without one (a plan between two
/// poses: foot B's trace in 3D, the joint-space segments, the robot).
pub fn log_plan_in(
    rec: &RecordingStream,
    robot: &Robot,
    ws: Option<&Workspace>,
    plan: &Plan,
) -> Result<()> {
    let stack_ws = ws.filter(|w| w.slice.grid.layers > 1);
    let stack = stack_ws.is_some();
    if !plan.steps.is_empty() {
        log_route(rec, plan, stack_ws)?;
    }
    for b in &plan.blocks {
        rec.set_time_sequence("step", b.after_steps.saturating_sub(1) as i64);
        rec.log(
            "events",
            &TextLog::new(format!("replanned: {}", b.reason)).with_level(TextLogLevel::WARN),
        )?;
    }
    for (k, s) in plan.steps.iter().enumerate() {
        rec.set_time_sequence("step", k as i64);
        log_robot(rec, "world/plan/robot", robot, &s.posture, &[])?;
        log_posture_plots(rec, robot, s)?;
        if stack {
            rec.log("plots/gamma", &Scalars::single(s.gamma_deg))?;
        }
        let [r, g, b] = colors::TRACE;
        rec.log(
            "world/plan/foot_b",
            &Points3D::new([vec3(&s.position)])
                .with_colors([Color::from_rgb(r, g, b)])
                .with_radii([0.8]),
        )?;
        if let Some(ws) = stack_ws {
            rec.log(
                "stack/plan/foot_b",
                &Points3D::new([in_stack(ws, s)])
                    .with_colors([Color::from_rgb(255, 255, 255)])
                    .with_radii([1.0]),
            )?;
        }
        let event = step_event(ws, plan, k);
        if let Some(text) = event {
            rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))?;
        }
    }
    // The outcome at the last step; a plan without steps says why at the
    // first step of the timeline the run opens on.
    rec.set_time_sequence("step", plan.steps.len().saturating_sub(1) as i64);
    let (level, text) = match &plan.outcome {
        PlanOutcome::Found => (TextLogLevel::INFO, plan.describe()),
        _ => (TextLogLevel::WARN, plan.describe()),
    };
    rec.log("events", &TextLog::new(text).with_level(level))?;
    rec.reset_time();
    Ok(())
}

/// The route's static lines, coloured by branch, in the world and (a
/// stack with a plane's γ) in the stack's space, its joint-space segments
/// and its branch changes.
fn log_route(rec: &RecordingStream, plan: &Plan, stack_ws: Option<&Workspace>) -> Result<()> {
    let runs = runs(&plan.steps);
    let strips = |map: &dyn Fn(&PlanStep) -> [f32; 3]| {
        LineStrips3D::new(
            runs.iter()
                .map(|(_, r)| r.iter().map(map).collect::<Vec<_>>()),
        )
        .with_colors(runs.iter().map(|(b, _)| shade(branch_color(*b), 0.8)))
        .with_radii([0.35])
        .with_labels(runs.iter().map(|(b, _)| format!("plan on {}", b.label())))
    };
    rec.log_static("world/plan/route", &strips(&|s| vec3(&s.position)))?;
    log_joint_segments(rec, plan)?;
    if let Some(ws) = stack_ws
        && Plane::of(&ws.slice.grid).middle_of.is_none()
    {
        rec.log_static("stack/plan/route", &strips(&|s| in_stack(ws, s)))?;
    }
    let changes: Vec<&PlanStep> = plan
        .steps
        .iter()
        .filter(|s| s.kind == StepKind::BranchChange)
        .collect();
    if !changes.is_empty() {
        rec.log_static(
            "world/plan/branch_changes",
            &Points3D::new(changes.iter().map(|s| vec3(&s.position)))
                .with_colors([Color::from_rgb(255, 255, 255)])
                .with_radii([1.2])
                .with_labels(
                    changes
                        .iter()
                        .map(|s| format!("branch change to {}", s.branch.label())),
                ),
        )?;
    }
    Ok(())
}

/// The event of step `k` of `plan`, if it starts something: the start, a
/// branch change, leaving or reaching a face, the joint-space planner.
fn step_event(ws: Option<&Workspace>, plan: &Plan, k: usize) -> Option<String> {
    let s = &plan.steps[k];
    match s.kind {
        StepKind::Start => Some(format!(
            "plan starts at ({:.1}, {:.1}, {:.1}) cm{} on {}",
            s.position.x,
            s.position.y,
            s.position.z,
            gamma_words(ws, s),
            s.branch.label()
        )),
        StepKind::BranchChange => Some(format!(
            "branch change to {} at ({:.1}, {:.1}, {:.1}) cm{}: θA = {:.1}°, joints within {:.0}% of the continuity bound",
            s.branch.label(),
            s.position.x,
            s.position.y,
            s.position.z,
            gamma_words(ws, s),
            s.posture.theta_a.to_degrees(),
            100.0 * s.jump
        )),
        StepKind::Retreat if k > 0 && plan.steps[k - 1].kind != StepKind::Retreat => Some(format!(
            "foot B leaves the beam face along its normal ({:.1}, {:.1}, {:.1})",
            s.position.x - plan.steps[k - 1].position.x,
            s.position.y - plan.steps[k - 1].position.y,
            s.position.z - plan.steps[k - 1].position.z
        )),
        StepKind::Approach if k > 0 && plan.steps[k - 1].kind != StepKind::Approach => {
            Some("foot B comes onto the beam face along its normal".to_string())
        }
        _ if k > 0
            && s.planner == Planner::Joint
            && plan.steps[k - 1].planner != Planner::Joint =>
        {
            Some(format!(
                "joint-space planner from ({:.1}, {:.1}, {:.1}) cm on {}",
                s.position.x,
                s.position.y,
                s.position.z,
                s.branch.label()
            ))
        }
        _ => None,
    }
}

fn gamma_words(ws: Option<&Workspace>, s: &PlanStep) -> String {
    if ws.is_some_and(|w| w.slice.sweep.is_some()) {
        format!(", γ = {:.1}°", s.gamma_deg)
    } else {
        String::new()
    }
}
