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
    let all = vec!["+ $origin/**".to_string()];
    around(Node::View(
        View::new(ViewKind::Spatial3D, "Plan", "/world", &all).with_eye(route_eye(plan)),
    ))
}

/// `world` (a 3D view) beside the summary and the events, over the
/// actuator lengths and the separation: the layout of a motion without a
/// workspace (a plan between poses, a climb).
pub(crate) fn around(world: Node) -> Node {
    let all = |o: &str| vec![format!("+ {o}/**")];
    let one = |o: &str| vec![format!("+ {o}")];
    let view = |kind, name: &str, origin: &str, contents: Vec<String>| {
        Node::View(View::new(kind, name, origin, &contents))
    };
    let side = Node::Column(
        vec![
            view(
                ViewKind::TextDocument,
                "Summary",
                "/summary",
                one("$origin"),
            ),
            view(ViewKind::TextLog, "Events", "/events", one("$origin")),
        ],
        vec![1.2, 1.0],
    );
    let plots = Node::Row(
        vec![
            view(
                ViewKind::TimeSeries,
                "Actuator lengths (cm)",
                "/plots/actuators",
                all("$origin"),
            ),
            view(
                ViewKind::TimeSeries,
                "Leg separation (cm)",
                "/plots/separation",
                one("$origin"),
            ),
        ],
        vec![1.0, 1.0],
    );
    Node::Column(
        vec![Node::Row(vec![world, side], vec![3.0, 2.0]), plots],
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
    log_scene(rec, beams, summary, true)?;
    log_plan_in(rec, robot, None, plan)
}
