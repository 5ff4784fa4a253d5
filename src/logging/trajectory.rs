//! Trajectory attempts (timeline `step`) and barrier inspections
//! (timeline `barrier`).

use rerun::{Color, LineStrips3D, Points3D, RecordingStream, Scalars, TextLog, TextLogLevel};

use super::error::Result;
use super::{colors, log_robot, log_robot_as, shade, vec3};
use crate::collision::Part;
use crate::inspect::{BarrierInspection, ClosedPosture};
use crate::kinematics::ACTUATOR_NAMES;
use crate::robot::Robot;
use crate::trajectory::{Outcome, Trajectory};
use crate::workspace::Workspace;

fn trace_color() -> Color {
    let [r, g, b] = colors::TRACE;
    Color::from_rgb(r, g, b)
}

/// Logs a trajectory attempt on timeline `step`: robot, foot B's trace,
/// actuator lengths and smallest leg separation, and the blocked event.
pub fn log_trajectory(rec: &RecordingStream, robot: &Robot, traj: &Trajectory) -> Result<()> {
    let mut trace: Vec<[f32; 3]> = Vec::new();
    for (k, step) in traj.steps.iter().enumerate() {
        rec.set_time_sequence("step", k as i64);
        let highlight: Vec<Part> = if step.feasible {
            Vec::new()
        } else {
            step.assessment
                .as_ref()
                .map(|a| a.colliding_parts())
                .unwrap_or_default()
        };
        log_step_posture(rec, robot, step, &highlight)?;
        if step.feasible {
            trace.push(vec3(&step.position));
        }
        rec.log(
            "world/trajectory/trace",
            &LineStrips3D::new([trace.clone()])
                .with_colors([trace_color()])
                .with_radii([0.3]),
        )?;
        rec.log(
            "world/trajectory/target",
            &Points3D::new([vec3(&step.position)])
                .with_colors([if step.feasible {
                    trace_color()
                } else {
                    let [r, g, b, _] = colors::COLLISION;
                    Color::from_rgb(r, g, b)
                }])
                .with_radii([0.8]),
        )?;
        if k == 0 {
            let text = format!(
                "start at ({:.1}, {:.1}, {:.1}) cm on {}",
                step.position.x,
                step.position.y,
                step.position.z,
                traj.branch.label()
            );
            rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))?;
        }
    }
    let (level, text) = outcome_text(&traj.outcome);
    if let Some(last) = traj.steps.len().checked_sub(1) {
        rec.set_time_sequence("step", last as i64);
        let step = &traj.steps[last];
        if let (false, Some(q), Some(a)) = (step.feasible, &step.posture, &step.assessment) {
            // The blocked posture stays visible on every step, its colliding boxes red.
            log_robot_as(
                rec,
                "world/trajectory/blocked",
                robot,
                q,
                &a.colliding_parts(),
                true,
            )?;
        }
    }
    rec.log("events", &TextLog::new(text).with_level(level))?;
    rec.reset_time();
    Ok(())
}

/// The event that ends a trajectory: reached, blocked (where, why, the
/// last feasible position) or no start.
fn outcome_text(outcome: &Outcome) -> (&'static str, String) {
    match outcome {
        Outcome::Reached => (TextLogLevel::INFO, "goal reached".to_string()),
        Outcome::Blocked {
            step,
            reason,
            last_feasible,
        } => (
            TextLogLevel::WARN,
            format!(
                "step {step}: {reason}; last feasible position ({:.2}, {:.2}, {:.2}) cm",
                last_feasible.x, last_feasible.y, last_feasible.z
            ),
        ),
        Outcome::NoStart { reason } => (TextLogLevel::ERROR, format!("no start: {reason}")),
        other => (TextLogLevel::WARN, format!("{other:?}")),
    }
}

/// A trajectory step's robot (its colliding boxes `highlight`ed), its
/// actuator lengths and its smallest separation.
fn log_step_posture(
    rec: &RecordingStream,
    robot: &Robot,
    step: &crate::trajectory::Step,
    highlight: &[Part],
) -> Result<()> {
    if let Some(q) = &step.posture {
        log_robot(rec, "world/trajectory/robot", robot, q, highlight)?;
        for (name, seg) in ACTUATOR_NAMES.iter().zip(q.actuator_segments(robot)) {
            rec.log(
                format!("plots/actuators/{name}"),
                &Scalars::single((seg[1] - seg[0]).norm()),
            )?;
        }
    }
    if let Some(a) = &step.assessment {
        rec.log(
            "plots/separation",
            &Scalars::single(a.interference.min_separation),
        )?;
    }
    Ok(())
}

/// Logs barrier inspections on timeline `barrier`, one per step: the
/// closest-to-collision posture with its nearest pair highlighted.
pub fn log_inspections(
    rec: &RecordingStream,
    robot: &Robot,
    inspections: &[BarrierInspection],
) -> Result<()> {
    for (k, ins) in inspections.iter().enumerate() {
        rec.set_time_sequence("barrier", k as i64);
        log_robot(
            rec,
            "world/inspection/robot",
            robot,
            &ins.posture,
            &[ins.report.nearest_pair.0, ins.report.nearest_pair.1],
        )?;
        rec.log(
            "world/inspection/node",
            &Points3D::new([vec3(&ins.position)])
                .with_colors([shade(colors::BARRIER, 1.0)])
                .with_radii([1.0]),
        )?;
        rec.log(
            "plots/inspection_separation",
            &Scalars::single(ins.report.min_separation),
        )?;
        let text = format!(
            "barrier node {} at ({:.2}, {:.2}, {:.2}) cm: nearest pair {} at {:.3} cm",
            ins.node,
            ins.position.x,
            ins.position.y,
            ins.position.z,
            ins.report.nearest_pair.name(),
            ins.report.min_separation
        );
        rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))?;
    }
    rec.reset_time();
    Ok(())
}

/// Logs postures that the structure forbids on timeline `structure`, one
/// per step: the robot alone's posture at a node the structure closes, its
/// boxes inside beams red (paper Fig. 7).
pub fn log_closed(
    rec: &RecordingStream,
    robot: &Robot,
    ws: &Workspace,
    closed: &[ClosedPosture],
) -> Result<()> {
    for (k, c) in closed.iter().enumerate() {
        rec.set_time_sequence("structure", k as i64);
        let parts: Vec<Part> = c.hits.iter().map(|h| h.part).collect();
        log_robot(rec, "world/structure/robot", robot, &c.posture, &parts)?;
        rec.log(
            "world/structure/node",
            &Points3D::new([vec3(&c.position)])
                .with_colors([shade(colors::CLOSED, 1.0)])
                .with_radii([1.0]),
        )?;
        let hits: Vec<String> = c.hits.iter().map(|h| h.label()).collect();
        let text = format!(
            "closed by the structure: node {} at ({:.2}, {:.2}, {:.2}) cm on {}: without the beams it is reachable, but {}",
            c.node,
            c.position.x,
            c.position.y,
            c.position.z,
            ws.branches[c.branch].branch.label(),
            hits.join(", ")
        );
        rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))?;
    }
    rec.reset_time();
    Ok(())
}

/// Logs a trajectory attempt as static data beside a plan (whose robot
/// owns timeline `step`): foot B's trace up to where it blocks, the blocked
/// posture with its colliding boxes red, and the outcome as an event.
pub fn log_attempt_static(rec: &RecordingStream, robot: &Robot, traj: &Trajectory) -> Result<()> {
    let trace: Vec<[f32; 3]> = traj
        .steps
        .iter()
        .filter(|s| s.feasible)
        .map(|s| vec3(&s.position))
        .collect();
    let [r, g, b, _] = colors::COLLISION;
    rec.log_static(
        "world/trajectory/trace",
        &LineStrips3D::new([trace])
            .with_colors([Color::from_rgb(r, g, b)])
            .with_radii([0.25])
            .with_labels([format!("straight line on {}", traj.branch.label())]),
    )?;
    if let Some(step) = traj.steps.last()
        && let (false, Some(q), Some(a)) = (step.feasible, &step.posture, &step.assessment)
    {
        log_robot_as(
            rec,
            "world/trajectory/blocked",
            robot,
            q,
            &a.colliding_parts(),
            true,
        )?;
    }
    let text = match &traj.outcome {
        Outcome::Reached => format!("straight line on {}: goal reached", traj.branch.label()),
        Outcome::Blocked {
            reason,
            last_feasible,
            ..
        } => format!(
            "straight line on {}: {reason}; last feasible position ({:.2}, {:.2}, {:.2}) cm",
            traj.branch.label(),
            last_feasible.x,
            last_feasible.y,
            last_feasible.z
        ),
        Outcome::NoStart { reason } => format!("straight line: no start: {reason}"),
        other => format!("straight line: {other:?}"),
    };
    rec.log_static(
        "events/straight_line",
        &TextLog::new(text).with_level(TextLogLevel::WARN),
    )?;
    Ok(())
}
