//! The paper's figures: one 2D view per branch in the slice's own
//! coordinates (e.g. p_x right, p_y up, cm). A 3D slice shows one layer of
//! its third axis at a time, on the timeline `layer`.
//!
//! Entities: `slice/<branch>/plane/{reachable,boundary,barrier,
//! closed_by_structure,foot_a,axes,trace,foot_b}`. The 2D views of Rerun
//! 0.36 draw y downwards; `slice/<branch>/plane` carries a transform that
//! mirrors y, so that the second axis points up and hovering shows the
//! slice's own coordinates.

use rerun::{
    AnnotationContext, Boxes2D, Color, LineStrips2D, Points2D, RecordingStream, Transform3D,
};

use super::clouds::clouds;
use super::error::Result;
use super::ticks::axes_lines;
use super::{branch_color, colors, load_colours, shade};
use crate::kinematics::Branch;
use crate::planning::Plan;
use crate::robot::Robot;
use crate::trajectory::Trajectory;
use crate::workspace::Grid;
use crate::workspace::Workspace;

/// Names of the position coordinates, as the axes are labelled.
pub(crate) const AXIS_NAMES: [&str; 3] = ["p_x", "p_y", "p_z"];

/// The plane of the 2D views: the axes shown right (`u`) and up (`v`), and
/// for a 3D slice the axis stepped through on the `layer` timeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Plane {
    pub u: usize,
    pub v: usize,
    /// The axis stepped through on `layer`: a position axis (0–2), or
    /// [`STACK`] for the layers of an orientation stack.
    pub layer: Option<usize>,
    /// A stack of volumes: the third position axis, shown at its middle node.
    pub middle_of: Option<usize>,
}

/// [`Plane::layer`] of an orientation stack.
pub(crate) const STACK: usize = 3;

impl Plane {
    /// The plane of `grid`: its first two free axes (x then y, or the free
    /// ones of a slice at fixed x or y); the layers are a stack's, or a
    /// third free axis.
    pub fn of(grid: &Grid) -> Plane {
        let free: Vec<usize> = (0..3).filter(|&k| grid.axes[k].is_free()).collect();
        let (u, v, third) = match free.as_slice() {
            [u, v, third] => (*u, *v, Some(*third)),
            [u, v] => (*u, *v, None),
            [u] => (*u, (*u + 1) % 3, None),
            _ => (0, 1, None),
        };
        if grid.layers > 1 {
            Plane {
                u,
                v,
                layer: Some(STACK),
                middle_of: third,
            }
        } else {
            Plane {
                u,
                v,
                layer: third,
                middle_of: None,
            }
        }
    }

    /// Whether node `i` is shown in layer `layer` of the 2D views.
    pub fn shows(&self, grid: &Grid, i: usize, layer: usize) -> bool {
        let c = grid.coords(i);
        let middle = self.middle_of.is_none_or(|k| c[k] == grid.axes[k].n / 2);
        match self.layer {
            None => true,
            Some(STACK) => grid.layer(i) == layer && middle,
            Some(k) => c[k] == layer,
        }
    }

    /// The number of layers of the 2D views (1: none).
    pub fn layers(&self, grid: &Grid) -> usize {
        match self.layer {
            None => 1,
            Some(STACK) => grid.layers,
            Some(k) => grid.axes[k].n,
        }
    }

    /// The axis normal to the plane (the fixed axis of a 2D slice).
    pub fn normal(&self) -> usize {
        3 - self.u - self.v
    }

    pub fn project(&self, p: &nalgebra::Vector3<f64>) -> [f32; 2] {
        [p[self.u] as f32, p[self.v] as f32]
    }

    /// The visible rectangle of the slice's box, with a margin for the
    /// axis labels: [u_min, u_max, v_min, v_max] in the view's (mirrored)
    /// coordinates.
    pub fn bounds(&self, grid: &Grid) -> [f64; 4] {
        let (a, b) = (grid.axes[self.u], grid.axes[self.v]);
        let margin = 0.12 * (a.max - a.min).max(b.max - b.min);
        [
            a.min - margin,
            a.max + margin,
            -b.max - 0.6 * margin,
            -b.min + margin,
        ]
    }

    /// A label for the view: "p_x → right, p_y ↑ (cm)".
    pub fn caption(&self) -> String {
        format!("{} →, {} ↑ (cm)", AXIS_NAMES[self.u], AXIS_NAMES[self.v])
    }
}

/// The origin of a branch's 2D view.
pub(crate) fn origin(branch: Branch) -> String {
    format!("slice/{}", branch.path())
}

fn plane_path(branch: Branch) -> String {
    format!("{}/plane", origin(branch))
}

/// The static parts of every branch's view: the mirror, the legend of
/// components, the box with ticks, and foot A.
fn log_frame(rec: &RecordingStream, robot: &Robot, ws: &Workspace, plane: Plane) -> Result<()> {
    let grid = &ws.slice.grid;
    let (a, b) = (grid.axes[plane.u], grid.axes[plane.v]);
    for bw in &ws.branches {
        let base = plane_path(bw.branch);
        rec.log_static(base.as_str(), &Transform3D::from_scale([1.0, -1.0, 1.0]))?;
        let color = branch_color(bw.branch);
        rec.log_static(
            base.as_str(),
            &AnnotationContext::new(
                bw.component_sizes
                    .iter()
                    .enumerate()
                    .take(1000)
                    .map(|(k, size)| {
                        let c = shade(color, 1.0 - 0.08 * (k.min(5) as f32));
                        let label =
                            format!("{} component {} ({size} nodes)", bw.branch.label(), k + 1);
                        (k as u16 + 1, label, c.0)
                    })
                    .collect::<Vec<_>>()
                    .iter()
                    .map(|(id, label, c)| (*id, label.as_str(), *c)),
            ),
        )?;
        let (corners, ticks, labels) = axes_lines(a, b, [AXIS_NAMES[plane.u], AXIS_NAMES[plane.v]]);
        let grey = Color::from_rgb(150, 150, 150);
        rec.log_static(
            format!("{base}/axes"),
            &LineStrips2D::new(
                std::iter::once(corners.to_vec()).chain(ticks.iter().map(|t| t.to_vec())),
            )
            .with_colors([grey])
            .with_radii([0.0015 * (a.max - a.min) as f32]),
        )?;
        rec.log_static(
            format!("{base}/axes/labels"),
            &Points2D::new(labels.iter().map(|l| l.0))
                .with_labels(labels.iter().map(|l| l.1.clone()))
                .with_colors([grey])
                .with_radii([0.0]),
        )?;
        // Foot A: its box seen in the plane.
        let foot = crate::collision::Obb::foot(
            robot,
            &nalgebra::Vector3::zeros(),
            &nalgebra::Matrix3::identity(),
        );
        let [r, g, bl, _] = colors::LEG_A;
        rec.log_static(
            format!("{base}/foot_a"),
            &Boxes2D::from_centers_and_half_sizes(
                [plane.project(&foot.centre)],
                [[
                    foot.half_extents[plane.u] as f32,
                    foot.half_extents[plane.v] as f32,
                ]],
            )
            .with_colors([Color::from_rgb(r, g, bl)])
            .with_labels(["foot A"]),
        )?;
    }
    Ok(())
}

/// Logs the 2D views' content: per branch the reachable nodes (class id =
/// component), the external boundary, the barriers and the nodes closed by
/// the structure; static for a 2D slice, one layer per step of the `layer`
/// timeline for a 3D slice.
///
/// For a 3D slice the middle layer is logged once more at time 0 of each of
/// `timelines`, so that the 2D views show it on those timelines too.
pub(crate) fn log_slices(
    rec: &RecordingStream,
    robot: &Robot,
    ws: &Workspace,
    timelines: &[&'static str],
) -> Result<()> {
    let grid = &ws.slice.grid;
    let plane = Plane::of(grid);
    log_frame(rec, robot, ws, plane)?;
    let spacing = (0..3)
        .filter(|&k| k == plane.u || k == plane.v)
        .map(|k| grid.axes[k].spacing())
        .fold(f64::INFINITY, f64::min) as f32;
    let radius = 0.45 * spacing;
    let layers = plane.layers(grid);
    let middle = layers / 2;
    let passes = (0..layers)
        .map(|layer| (layer, true))
        .chain(plane.layer.map(|_| (middle, false)));
    for (layer, on_layer_timeline) in passes {
        if !on_layer_timeline {
            rec.reset_time();
            for t in timelines {
                rec.set_time_sequence(*t, 0);
            }
        } else if let Some(k) = plane.layer {
            rec.set_time_sequence("layer", layer as i64);
            let text = if k == STACK {
                format!("layer {layer}: γ = {:.2}°", ws.slice.gamma_deg(layer))
            } else {
                format!(
                    "layer {layer}: {} = {:.2} cm",
                    AXIS_NAMES[k],
                    grid.axes[k].value(layer)
                )
            };
            rec.log("events", &rerun::TextLog::new(text))?;
        }
        for bw in &ws.branches {
            log_branch_layer(rec, ws, plane, bw, layer, radius)?;
        }
    }
    if plane.layer.is_some() {
        rec.reset_time();
    }
    Ok(())
}

/// Branch `bw`'s nodes in `layer` of the 2D views (static without
/// layers): reachable by component (or load factor), then its
/// [`clouds`].
fn log_branch_layer(
    rec: &RecordingStream,
    ws: &Workspace,
    plane: Plane,
    bw: &crate::BranchWorkspace,
    layer: usize,
    radius: f32,
) -> Result<()> {
    let grid = &ws.slice.grid;
    let in_layer = |i: usize| plane.shows(grid, i, layer);
    let base = plane_path(bw.branch);
    let nodes = |set: &crate::workspace::NodeSet| -> Vec<usize> {
        set.iter().filter(|&i| in_layer(i)).collect()
    };
    let reachable = nodes(&bw.reachable);
    let points =
        |ids: &[usize]| Points2D::new(ids.iter().map(|&i| plane.project(&grid.position(i))));
    let log = |path: String, what: &dyn rerun::AsComponents| -> Result<()> {
        if plane.layer.is_some() {
            rec.log(path, what)?;
        } else {
            rec.log_static(path, what)?;
        }
        Ok(())
    };
    let reachable_points = points(&reachable)
        .with_class_ids(
            reachable
                .iter()
                .map(|&i| bw.component(i).unwrap_or(0).min(u32::from(u16::MAX)) as u16),
        )
        .with_radii([radius]);
    // Under gravity the nodes take the colour of their load factor.
    let reachable_points = match load_colours(ws, bw, &reachable) {
        Some(c) => reachable_points.with_colors(c),
        None => reachable_points,
    };
    log(format!("{base}/reachable"), &reachable_points)?;
    for c in clouds(ws, bw) {
        log(
            format!("{base}/{}", c.path),
            &points(&nodes(&c.nodes))
                .with_colors([c.color])
                .with_radii([radius * c.scale[0]]),
        )?;
    }
    Ok(())
}

/// Logs, on timeline `step` in the view of the trajectory's branch, foot
/// B's trace so far and its current position (red when blocked).
pub(crate) fn log_trace(rec: &RecordingStream, ws: &Workspace, traj: &Trajectory) -> Result<()> {
    let plane = Plane::of(&ws.slice.grid);
    let base = plane_path(traj.branch);
    let spacing = ws.slice.grid.axes[plane.u].spacing() as f32;
    let mut trace: Vec<[f32; 2]> = Vec::new();
    for (k, step) in traj.steps.iter().enumerate() {
        rec.set_time_sequence("step", k as i64);
        if step.feasible {
            trace.push(plane.project(&step.position));
        }
        let [r, g, b] = colors::TRACE;
        rec.log(
            format!("{base}/trace"),
            &LineStrips2D::new([trace.clone()])
                .with_colors([Color::from_rgb(r, g, b)])
                .with_radii([0.5 * spacing]),
        )?;
        let c = if step.feasible {
            [240, 240, 240]
        } else {
            let [r, g, b, _] = colors::COLLISION;
            [r, g, b]
        };
        rec.log(
            format!("{base}/foot_b"),
            &Points2D::new([plane.project(&step.position)])
                .with_colors([Color::from_rgb(c[0], c[1], c[2])])
                .with_radii([2.0 * spacing])
                .with_labels(["foot B"]),
        )?;
    }
    rec.reset_time();
    Ok(())
}

/// Draws a plan's route in the 2D views, static: in each branch's view the
/// steps taken on that branch, projected on the slice's plane.
pub(crate) fn log_plan_route(rec: &RecordingStream, ws: &Workspace, plan: &Plan) -> Result<()> {
    let plane = Plane::of(&ws.slice.grid);
    let spacing = ws.slice.grid.axes[plane.u].spacing() as f32;
    for bw in &ws.branches {
        let mut strips: Vec<Vec<[f32; 2]>> = Vec::new();
        let mut current: Vec<[f32; 2]> = Vec::new();
        for s in &plan.steps {
            if s.branch == bw.branch {
                current.push(plane.project(&s.position));
            } else if !current.is_empty() {
                strips.push(std::mem::take(&mut current));
            }
        }
        if !current.is_empty() {
            strips.push(current);
        }
        if strips.is_empty() {
            continue;
        }
        let [r, g, b] = colors::TRACE;
        rec.log_static(
            format!("{}/plan", plane_path(bw.branch)),
            &LineStrips2D::new(strips)
                .with_colors([Color::from_rgb(r, g, b)])
                .with_radii([0.6 * spacing])
                .with_labels(["plan"]),
        )?;
    }
    Ok(())
}
