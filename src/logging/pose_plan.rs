//! A plan between two poses of foot B (no workspace): the structure, foot
//! B's trace in 3D with its joint-space segments, the robot on timeline
//! `step`, and a layout of its own (the 3D view first, the summary and the
//! events beside it, the actuators and the separation under it).

use rerun::RecordingStream;

use super::blueprint::{self, Node, TimeSettings, View, ViewKind};
use super::error::Result;
use super::layout::route_eye;
use super::plan::log_plan_in;
use super::workspace::log_scene;
use crate::planning::Plan;
use crate::robot::Robot;
use crate::structure::Beam;

/// The layout: the 3D view of the plan beside the summary and the events,
/// over the actuator lengths and the separation.
fn layout(plan: &Plan) -> Node {
    let all = |o: &str| vec![format!("+ {o}/**")];
    let world =
        View::new(ViewKind::Spatial3D, "Plan", "/world", &all("$origin")).with_eye(route_eye(plan));
    let summary = View::new(
        ViewKind::TextDocument,
        "Summary",
        "/summary",
        &["+ $origin".to_string()],
    );
    let events = View::new(
        ViewKind::TextLog,
        "Events",
        "/events",
        &["+ $origin".to_string()],
    );
    let actuators = View::new(
        ViewKind::TimeSeries,
        "Actuator lengths (cm)",
        "/plots/actuators",
        &all("$origin"),
    );
    let separation = View::new(
        ViewKind::TimeSeries,
        "Leg separation (cm)",
        "/plots/separation",
        &["+ $origin".to_string()],
    );
    let side = Node::Column(
        vec![Node::View(summary), Node::View(events)],
        vec![1.2, 1.0],
    );
    let plots = Node::Row(
        vec![Node::View(actuators), Node::View(separation)],
        vec![1.0, 1.0],
    );
    Node::Column(
        vec![
            Node::Row(vec![Node::View(world), side], vec![3.0, 2.0]),
            plots,
        ],
        vec![2.5, 1.0],
    )
}

/// Logs a pose-to-pose plan among `beams` with `summary` (Markdown) as its
/// summary document; the time panel opens on `step`.
pub fn log_pose_plan(
    rec: &RecordingStream,
    beams: &[Beam],
    robot: &Robot,
    plan: &Plan,
    summary: &str,
) -> Result<()> {
    let time = TimeSettings {
        timeline: (!plan.steps.is_empty()).then(|| "step".to_string()),
        follow: false,
    };
    blueprint::send(rec, &layout(plan), &time)?;
    log_scene(rec, beams, summary)?;
    log_plan_in(rec, robot, None, plan)
}
