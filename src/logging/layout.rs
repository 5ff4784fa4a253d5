//! Which views a run's recording opens with, built from what the run holds:
//! no view without content, no plot without a timeline to plot on.

use super::Run;
use super::blueprint::{Eye, Node, TimeSettings, View, ViewKind};
use super::slice2d::{AXIS_NAMES, Plane, origin};

/// Paths as the views' entity filters write them.
fn filter(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

/// The camera of the 3D views: looking at the slice's box from its normal
/// (a 2D slice), or obliquely (a 3D slice), from far enough to see the box
/// and the robot on it; y up, as frame {A}.
pub(crate) fn slice_eye(run: &Run) -> Eye {
    let grid = &run.workspace.slice.grid;
    let plane = Plane::of(grid);
    let centre = grid.axes.map(|a| 0.5 * (a.min + a.max));
    let span = grid
        .axes
        .iter()
        .map(|a| a.max - a.min)
        .fold(0.0, f64::max)
        .max(60.0);
    let mut centre = centre;
    if plane.layer.is_none() {
        // The robot stands above foot A: look a little higher than the box.
        centre[plane.v] += 0.15 * span;
    }
    let mut position = centre;
    if plane.layer.is_some() {
        position[0] += 0.9 * span;
        position[1] += 0.6 * span;
        position[2] += 1.1 * span;
    } else {
        let n = plane.normal();
        position[n] += 1.0 * span;
        // A little from above, so the boxes of the robot read as boxes.
        position[plane.v] += 0.2 * span;
    }
    let up = if plane.normal() == 1 {
        [0.0, 0.0, -1.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    Eye {
        position: position.map(|v| v as f32),
        target: centre.map(|v| v as f32),
        up,
    }
}

/// A tab of 3D content, with its timeline.
struct Spatial {
    node: Node,
    timeline: Option<&'static str>,
}

/// The 3D views of the run, the first on the timeline opened first.
fn spatial_views(run: &Run) -> Vec<Spatial> {
    let eye = slice_eye(run);
    let mut out: Vec<Spatial> = [
        stack_view(run),
        run.plan
            .filter(|p| !p.steps.is_empty())
            .map(|plan| plan_view(run, plan)),
        trajectory_view(run, eye),
        closed_view(run),
        inspection_view(run, eye),
    ]
    .into_iter()
    .flatten()
    .collect();
    out.extend(decision_views(run, eye));
    if run.forward.is_some() {
        out.push(Spatial {
            node: spatial_view(
                "Forward kinematics (paper Fig. 1a) and the IK workspace",
                &workspace_and("+ /world/forward/**"),
                eye,
            ),
            timeline: None,
        });
    }
    if out.is_empty()
        || out
            .iter()
            .all(|s| s.timeline.is_some() && run.trajectory.is_none() && run.plan.is_none())
    {
        out.insert(
            0,
            Spatial {
                node: spatial_view("Workspace", &workspace_and(""), eye),
                timeline: None,
            },
        );
    }
    out
}

/// A 3D view of `/world` showing `contents`, seen from `eye`.
fn spatial_view(name: &str, contents: &[&str], eye: Eye) -> Node {
    Node::View(View::new(ViewKind::Spatial3D, name, "/world", &filter(contents)).with_eye(eye))
}

/// A time-series view of `paths` under `/plots`.
fn plot(name: &str, paths: &[&str]) -> Node {
    Node::View(View::new(
        ViewKind::TimeSeries,
        name,
        "/plots",
        &paths.iter().map(|p| format!("+ {p}")).collect::<Vec<_>>(),
    ))
}

/// The scene and the workspace, and `extra` (or the scene's root).
fn workspace_and(extra: &'static str) -> Vec<&'static str> {
    vec![
        "+ /world/scene/**",
        "+ /world/workspace/**",
        "+ /world",
        if extra.is_empty() {
            "+ /world/scene"
        } else {
            extra
        },
    ]
}

/// The orientation stack in its own space, seen obliquely (a stack only).
fn stack_view(run: &Run) -> Option<Spatial> {
    let (space, _) = super::workspace::stack_space(run.workspace)?;
    let centre = space.axes.map(|a| (0.5 * (a.min + a.max)) as f32);
    let span = space.axes.iter().map(|a| a.max - a.min).fold(0.0, f64::max) as f32;
    let eye = Eye {
        position: [
            centre[0] + 0.9 * span,
            centre[1] + 0.7 * span,
            centre[2] + 1.1 * span,
        ],
        target: centre,
        up: [0.0, 1.0, 0.0],
    };
    let axes = Plane::of(&run.workspace.slice.grid);
    Some(Spatial {
        node: Node::View(
            View::new(
                ViewKind::Spatial3D,
                format!(
                    "Stack: {}, {} (cm) and γ along {} ({} cm per degree)",
                    AXIS_NAMES[axes.u],
                    AXIS_NAMES[axes.v],
                    AXIS_NAMES[axes.normal()],
                    super::workspace::STACK_CM_PER_DEG
                ),
                "/stack",
                &filter(&["+ $origin/**"]),
            )
            .with_eye(eye),
        ),
        timeline: None,
    })
}

/// The plan executed beside its actuator lengths and separations.
fn plan_view(run: &Run, plan: &crate::planning::Plan) -> Spatial {
    // A volume's surfaces would hide the route: the route, the robot
    // and the structure, with the 2D views for the workspace.
    let three_d = run.workspace.slice.grid.axes.iter().all(|a| a.is_free());
    let mut contents = if three_d {
        vec!["+ /world", "+ /world/scene/**", "+ /world/plan/**"]
    } else {
        workspace_and("+ /world/plan/**")
    };
    contents.push("+ /world/trajectory/**");
    let robot = Node::View(
        View::new(
            ViewKind::Spatial3D,
            "The plan, executed (the straight line in red)",
            "/world",
            &filter(&contents),
        )
        .with_eye(route_eye(plan)),
    );
    let mut plots = vec![
        plot("Actuator lengths (cm)", &["/plots/actuators/**"]),
        plot(
            "Smallest separation of the robot's boxes (cm)",
            &["/plots/separation"],
        ),
    ];
    if run.workspace.slice.grid.layers > 1 {
        plots.push(plot("γ (degrees)", &["/plots/gamma"]));
    }
    let n = plots.len();
    Spatial {
        node: Node::NamedRow(
            format!(
                "Plan: {} steps, {} branch change(s) (timeline: step)",
                plan.steps.len(),
                plan.branch_changes()
            ),
            vec![robot, Node::Column(plots, vec![1.0; n])],
            vec![2.2, 1.0],
        ),
        timeline: Some("step"),
    }
}

/// The robot on the trajectory beside its plots (without a plan).
fn trajectory_view(run: &Run, eye: Eye) -> Option<Spatial> {
    if run.trajectory.is_none() || run.plan.is_some_and(|p| !p.steps.is_empty()) {
        return None;
    }
    let robot = spatial_view(
        "Robot on the trajectory",
        &workspace_and("+ /world/trajectory/**"),
        eye,
    );
    let plots = Node::Column(
        vec![
            plot("Actuator lengths (cm)", &["/plots/actuators/**"]),
            plot(
                "Smallest separation of the robot's boxes (cm)",
                &["/plots/separation"],
            ),
        ],
        vec![1.0, 1.0],
    );
    Some(Spatial {
        node: Node::NamedRow(
            "Trajectory (timeline: step)".into(),
            vec![robot, plots],
            vec![2.2, 1.0],
        ),
        timeline: Some("step"),
    })
}

/// What the structure closes, seen close on the postures.
fn closed_view(run: &Run) -> Option<Spatial> {
    if run.closed.is_empty() {
        return None;
    }
    let mut contents = vec!["+ /world", "+ /world/scene/**", "+ /world/structure/**"];
    let paths: Vec<String> = run
        .workspace
        .branches
        .iter()
        .map(|b| format!("+ /world/workspace/{}/closed_by_structure", b.branch.path()))
        .collect();
    contents.extend(paths.iter().map(String::as_str));
    // Close on the postures: between foot A and the first one's foot B.
    let p = run.closed[0].position;
    let target = [0.5 * p.x, 0.5 * p.y + 15.0, 0.5 * p.z];
    let distance = p.norm().max(80.0);
    let eye = Eye {
        position: [
            target[0] + 0.3 * distance,
            target[1] + 0.35 * distance,
            target[2] + distance,
        ]
        .map(|v| v as f32),
        target: target.map(|v| v as f32),
        up: [0.0, 1.0, 0.0],
    };
    Some(Spatial {
        node: Node::View(
            View::new(
                ViewKind::Spatial3D,
                "Closed by the structure (timeline: structure)",
                "/world",
                &filter(&contents),
            )
            .with_eye(eye),
        ),
        timeline: Some("structure"),
    })
}

/// The closest-to-collision postures at barrier nodes beside their
/// separations.
fn inspection_view(run: &Run, eye: Eye) -> Option<Spatial> {
    if run.inspections.is_empty() {
        return None;
    }
    let robot = spatial_view(
        "Closest-to-collision postures at barrier nodes",
        &workspace_and("+ /world/inspection/**"),
        eye,
    );
    Some(Spatial {
        node: Node::NamedRow(
            "Barrier inspection (timeline: barrier)".into(),
            vec![
                robot,
                plot(
                    "Smallest separation (cm)",
                    &["/plots/inspection_separation"],
                ),
            ],
            vec![2.2, 1.0],
        ),
        timeline: Some("barrier"),
    })
}

/// Per pose and branch of the decision spaces: R_σ beside its feasible
/// postures.
fn decision_views(run: &Run, eye: Eye) -> Vec<Spatial> {
    let mut out = Vec::new();
    for (k, pose) in run.decisions.iter().enumerate() {
        for space in &pose.spaces {
            let origin = super::decision::origin(k, space);
            let cloud = View::new(
                ViewKind::Spatial3D,
                format!(
                    "R_σ on {} (points outside leg B's angle box hidden)",
                    space.branch.label()
                ),
                &origin,
                &[
                    "+ $origin/**".to_string(),
                    "- $origin/leg_b_angles".to_string(),
                ],
            )
            .with_eye(super::decision::eye(space.parallel));
            let robot = View::new(
                ViewKind::Spatial3D,
                "Its feasible postures (timeline: solution; none where R_σ is empty)",
                "/world",
                &filter(&["+ /world", "+ /world/scene/**"])
                    .into_iter()
                    .chain([format!("+ /world/solution/{k}/{}/**", space.branch.path())])
                    .collect::<Vec<_>>(),
            )
            .with_eye(eye);
            let right = Node::Column(
                vec![
                    Node::View(robot),
                    plot("Smallest separation (cm)", &["/plots/solution_separation"]),
                ],
                vec![2.0, 1.0],
            );
            out.push(Spatial {
                node: Node::NamedRow(
                    format!("R_σ at {} (timeline: solution)", pose.title),
                    vec![Node::View(cloud), right],
                    vec![1.2, 1.0],
                ),
                timeline: Some("solution"),
            });
        }
    }
    out
}

/// A camera on a plan's route: obliquely from the front, far enough to see
/// the route's box and the robot over it.
pub(crate) fn route_eye(plan: &crate::planning::Plan) -> Eye {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for s in &plan.steps {
        for k in 0..3 {
            lo[k] = lo[k].min(s.position[k]);
            hi[k] = hi[k].max(s.position[k]);
        }
    }
    let mut target = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    // The robot stands above foot A, at the origin.
    target[1] = 0.5 * target[1] + 10.0;
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(60.0, f64::max);
    Eye {
        position: [
            target[0] + 0.35 * span,
            target[1] + 0.45 * span,
            target[2] + 1.1 * span,
        ]
        .map(|v| v as f32),
        target: target.map(|v| v as f32),
        up: [0.0, 1.0, 0.0],
    }
}

/// The timelines of a run besides `layer`, in the order they are preferred.
pub(crate) fn timelines(run: &Run) -> Vec<&'static str> {
    let mut out = Vec::new();
    if run.trajectory.is_some() || run.plan.is_some_and(|p| !p.steps.is_empty()) {
        out.push("step");
    }
    if !run.closed.is_empty() {
        out.push("structure");
    }
    if !run.inspections.is_empty() {
        out.push("barrier");
    }
    if !run.decisions.is_empty() {
        out.push("solution");
    }
    out
}

/// The layout of a run and how its time panel opens.
pub(crate) fn layout(run: &Run) -> (Node, TimeSettings) {
    let ws = run.workspace;
    let plane = Plane::of(&ws.slice.grid);
    // One 2D view per branch, side by side: the paper's figures.
    let slices: Vec<Node> = ws
        .branches
        .iter()
        .map(|b| {
            Node::View(
                View::new(
                    ViewKind::Spatial2D,
                    format!("{} · {}", b.branch.label(), plane.caption()),
                    &origin(b.branch),
                    &filter(&["+ $origin/**"]),
                )
                .with_bounds(plane.bounds(&ws.slice.grid)),
            )
        })
        .collect();
    let spatial = spatial_views(run);
    // A 3D slice opens on its surfaces and its layers; a 2D slice on the
    // first timed content (a trajectory first).
    // A stack opens on its space unless a plan moves through it.
    let stack = ws.slice.grid.layers > 1;
    let moving =
        (run.trajectory.is_some() && !stack) || run.plan.is_some_and(|p| !p.steps.is_empty());
    let (active, first_timeline) = if plane.layer.is_some() && !moving {
        (0, Some("layer"))
    } else {
        match spatial.iter().position(|s| s.timeline.is_some()) {
            Some(k) => (k, spatial[k].timeline),
            None => (0, None),
        }
    };
    let tabs = Node::Tabs(spatial.into_iter().map(|s| s.node).collect(), active);
    let mut side: Vec<(Node, f32)> = Vec::new();
    side.push((
        Node::View(View::new(
            ViewKind::TextDocument,
            "Summary",
            "/summary",
            &filter(&["+ $origin"]),
        )),
        1.6,
    ));
    let has_events = plane.layer.is_some()
        || run.trajectory.is_some()
        || run.plan.is_some()
        || !run.inspections.is_empty()
        || !run.closed.is_empty()
        || !run.decisions.is_empty();
    if has_events {
        side.push((
            Node::View(View::new(
                ViewKind::TextLog,
                "Events",
                "/events",
                &filter(&["+ $origin"]),
            )),
            1.0,
        ));
    }
    let (side, shares): (Vec<Node>, Vec<f32>) = side.into_iter().unzip();
    let lower = Node::Row(vec![tabs, Node::Column(side, shares)], vec![3.0, 2.0]);
    let n = slices.len();
    let root = Node::Column(vec![Node::Row(slices, vec![1.0; n]), lower], vec![1.0, 1.1]);
    (
        root,
        TimeSettings {
            timeline: first_timeline.map(str::to_string),
            follow: first_timeline == Some("step"),
        },
    )
}
