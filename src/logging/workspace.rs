//! The scene and the workspace as static entities.

use rerun::{
    AnnotationContext, Boxes3D, Color, FillMode, Mesh3D, Points3D, RecordingStream, TextDocument,
    ViewCoordinates,
};

use super::clouds::clouds;
use super::error::Result;
use super::slice2d::Plane;
use super::surface::surfaces;
use super::{branch_color, colors, load_colours, quat, shade, vec3};
use crate::forward::ForwardCloud;
use crate::structure::Beam;
use crate::workspace::NodeSet;
use crate::workspace::Workspace;
use crate::workspace::{Axis, Grid};

/// Logs the static parts: view coordinates, the beams (with their names as
/// labels when `labels`) and the summary text.
pub fn log_scene(rec: &RecordingStream, beams: &[Beam], summary: &str, labels: bool) -> Result<()> {
    rec.log_static("world", &ViewCoordinates::RIGHT_HAND_Y_UP())?;
    if !beams.is_empty() {
        let boxes = Boxes3D::from_centers_and_half_sizes(
            beams.iter().map(|b| vec3(&b.centre)),
            beams.iter().map(|b| vec3(&(b.size * 0.5))),
        )
        .with_quaternions(beams.iter().map(|b| {
            let q = nalgebra::UnitQuaternion::from_rotation_matrix(&b.rotation);
            quat(&q)
        }))
        .with_colors(beams.iter().map(|b| {
            let [r, g, b, a] = if b.collide {
                colors::BEAM
            } else {
                colors::BEAM_DRAWN_ONLY
            };
            Color::from_unmultiplied_rgba(r, g, b, a)
        }))
        .with_fill_mode(FillMode::Solid);
        let boxes = if !labels {
            boxes
        } else {
            boxes.with_labels(beams.iter().map(|b| {
                let role = match (b.support, b.collide) {
                    (true, true) => " (foot A stands on it)",
                    (true, false) => " (foot A stands on it; not an obstacle)",
                    (false, false) => " (not an obstacle)",
                    (false, true) => "",
                };
                format!("{}{role}", b.name)
            }))
        };
        rec.log_static("world/scene/beams", &boxes)?;
    }
    rec.log_static(
        "summary",
        &TextDocument::new(summary).with_media_type(rerun::MediaType::markdown()),
    )?;
    Ok(())
}

/// Logs the workspace in the 3D view, static, per branch under
/// `world/workspace/<branch>`: the annotation context (one class per
/// component). A 2D slice: its clouds (`reachable` with class ids,
/// `boundary`, `barrier`, `closed_by_structure`), each branch lifted along
/// the slice's normal by its own small offset so that the branches' colours
/// never fight. A 3D slice: its surfaces, `boundary_surface` (translucent)
/// and `barrier_surface` (yellow), with the clouds only if
/// `interior_points`.
pub fn log_workspace(rec: &RecordingStream, ws: &Workspace, interior_points: bool) -> Result<()> {
    let grid = &ws.slice.grid;
    let spacing = grid
        .axes
        .iter()
        .map(|a| a.spacing())
        .filter(|s| *s > 0.0)
        .fold(f64::INFINITY, f64::min) as f32;
    let radius = 0.3 * spacing;
    let stack = grid.layers > 1;
    let three_d = grid.axes.iter().all(|a| a.is_free());
    let plane = Plane::of(grid);
    // A stack shows its first layer in the world (one orientation, in
    // `log_clouds`), and its (p_x, p_y, γ) space as surfaces under `stack/`.
    for (b, bw) in ws.branches.iter().enumerate() {
        let base = format!("world/workspace/{}", bw.branch.path());
        log_components(rec, &base, bw)?;
        if stack {
            log_stack_surfaces(rec, ws, b)?;
        }
        if three_d && !stack {
            log_surfaces(rec, &base, ws, b)?;
            if !interior_points {
                continue;
            }
        }
        // The branches' sheets, stacked along the normal of the slice
        // behind the plane where the robot moves, so that neither hides
        // the other nor the robot.
        let mut lift = nalgebra::Vector3::zeros();
        if !three_d {
            lift[plane.normal()] = -(SHEET_BEHIND + f64::from(BRANCH_LIFT * spacing) * b as f64);
        }
        log_clouds(rec, ws, b, lift, radius)?;
    }
    log_branch_changes(rec, ws, radius)?;
    Ok(())
}

/// The annotation context of a branch's components under `base`: one
/// class per component, shaded from the branch's colour.
fn log_components(
    rec: &RecordingStream,
    base: &str,
    bw: &hyrecro_core::BranchWorkspace,
) -> Result<()> {
    let color = branch_color(bw.branch);
    let classes: Vec<(u16, String, rerun::Rgba32)> = bw
        .component_sizes
        .iter()
        .enumerate()
        .take(u16::MAX as usize - 1)
        .map(|(k, size)| {
            let c = shade(color, 1.0 - 0.08 * (k.min(5) as f32));
            (
                k as u16 + 1,
                format!("{} component {} ({} nodes)", bw.branch.label(), k + 1, size),
                c.0,
            )
        })
        .collect();
    rec.log_static(
        base,
        &AnnotationContext::new(
            classes
                .iter()
                .map(|(id, label, c)| (*id, label.as_str(), *c)),
        ),
    )?;
    Ok(())
}

/// Branch `b`'s clouds of a 2D slice (or a volume's interior points):
/// reachable nodes by component (or load factor), then its [`clouds`];
/// each node `lift`ed off the slice (cm), a stack's first layer only.
fn log_clouds(
    rec: &RecordingStream,
    ws: &Workspace,
    b: usize,
    lift: nalgebra::Vector3<f64>,
    radius: f32,
) -> Result<()> {
    let grid = &ws.slice.grid;
    let bw = &ws.branches[b];
    let base = format!("world/workspace/{}", bw.branch.path());
    let stack = grid.layers > 1;
    let first_layer = |i: &usize| !stack || grid.layer(*i) == 0;
    let at = |i: usize| vec3(&(grid.position(i) + lift));
    let reachable: Vec<usize> = bw.reachable.iter().filter(first_layer).collect();
    let points = Points3D::new(reachable.iter().map(|&i| at(i)))
        .with_class_ids(
            reachable
                .iter()
                .map(|&i| bw.component(i).unwrap_or(0).min(u32::from(u16::MAX)) as u16),
        )
        .with_radii([radius]);
    // Under gravity the nodes take the colour of their load factor.
    let points = match load_colours(ws, bw, &reachable) {
        Some(c) => points.with_colors(c),
        None => points,
    };
    rec.log_static(format!("{base}/reachable"), &points)?;
    for c in clouds(ws, bw) {
        let points = Points3D::new(c.nodes.iter().filter(first_layer).map(at))
            .with_colors([c.color])
            .with_radii([radius * c.scale[1]]);
        let points = match c.label {
            Some(label) => points.with_labels([label]).with_show_labels(false),
            None => points,
        };
        rec.log_static(format!("{base}/{}", c.path), &points)?;
    }
    Ok(())
}

/// The nodes where two branches meet (`workspace::branch_change`), white:
/// `world/workspace/branch_changes` (a stack's layer 0, as the world shows
/// it) and, for a stack of planes, `stack/branch_changes` in its space.
fn log_branch_changes(rec: &RecordingStream, ws: &Workspace, radius: f32) -> Result<()> {
    if ws.branch_changes.is_empty() {
        return Ok(());
    }
    let grid = &ws.slice.grid;
    let nodes: std::collections::BTreeSet<usize> =
        ws.branch_changes.iter().map(|c| c.node).collect();
    let white = Color::from_rgb(255, 255, 255);
    let world: Vec<[f32; 3]> = nodes
        .iter()
        .filter(|&&i| grid.layer(i) == 0)
        .map(|&i| vec3(&grid.position(i)))
        .collect();
    rec.log_static(
        "world/workspace/branch_changes",
        &Points3D::new(world)
            .with_colors([white])
            .with_radii([radius * 1.3])
            .with_labels(["branch change"])
            .with_show_labels(false),
    )?;
    if let Some((space, map)) = stack_space(ws) {
        rec.log_static(
            "stack/branch_changes",
            &Points3D::new(nodes.iter().map(|&i| vec3(&space.position(map(i)))))
                .with_colors([white])
                .with_radii([radius * 1.3]),
        )?;
    }
    Ok(())
}

/// The offset between the branches' sheets in the 3D view, in node spacings.
const BRANCH_LIFT: f32 = 1.5;

/// How far behind the slice's plane the first branch's sheet lies (cm):
/// more than half the depth of the robot's boxes.
const SHEET_BEHIND: f64 = 3.0;

/// Opacity of the external boundary's surface.
const BOUNDARY_ALPHA: u8 = 90;

/// The surfaces of branch `b` of a 3D slice.
fn log_surfaces(rec: &RecordingStream, base: &str, ws: &Workspace, b: usize) -> Result<()> {
    let bw = &ws.branches[b];
    let Some(s) = surfaces(&ws.slice.grid, &bw.reachable, &bw.barrier) else {
        return Ok(());
    };
    log_meshes(rec, base, ws, b, &s)
}

/// How γ is drawn in the stack's space (cm per degree).
pub(crate) const STACK_CM_PER_DEG: f64 = 0.5;

/// The grid of a stack of 2D slices as a 3D space: the two free position
/// axes, and γ (scaled by [`STACK_CM_PER_DEG`]) in place of the fixed one;
/// with the map from the stack's node indices to this grid's. `None` for a
/// stack of volumes.
pub(crate) fn stack_space(ws: &Workspace) -> Option<(Grid, impl Fn(usize) -> usize + '_)> {
    let grid = &ws.slice.grid;
    let plane = Plane::of(grid);
    if grid.layers <= 1 || plane.middle_of.is_some() {
        return None;
    }
    let n = plane.normal();
    let (g0, g1) = (ws.slice.gamma_deg(0), ws.slice.gamma_deg(grid.layers - 1));
    let mut axes = grid.axes;
    axes[n] = Axis {
        min: g0 * STACK_CM_PER_DEG,
        max: g1 * STACK_CM_PER_DEG,
        n: grid.layers,
    };
    let space = Grid::new(axes);
    let map = move |i: usize| {
        let mut c = grid.coords(i);
        c[n] = grid.layer(i);
        space.index(c)
    };
    Some((space, map))
}

/// The surfaces of branch `b` of a stack, in the stack's space `stack/`.
fn log_stack_surfaces(rec: &RecordingStream, ws: &Workspace, b: usize) -> Result<()> {
    let Some((space, map)) = stack_space(ws) else {
        return Ok(());
    };
    let bw = &ws.branches[b];
    let remap = |set: &NodeSet| {
        let mut out = NodeSet::new(space.len());
        for i in set.iter() {
            out.insert(map(i));
        }
        out
    };
    if b == 0 {
        log_stack_axes(rec, ws, &space)?;
    }
    let Some(s) = surfaces(&space, &remap(&bw.reachable), &remap(&bw.barrier)) else {
        return Ok(());
    };
    log_meshes(rec, &format!("stack/{}", bw.branch.path()), ws, b, &s)
}

/// The frame of the stack's space and its γ axis: a line along the
/// corner of the box, labelled at its ends and every 90°.
fn log_stack_axes(rec: &RecordingStream, ws: &Workspace, space: &Grid) -> Result<()> {
    rec.log_static("stack", &ViewCoordinates::RIGHT_HAND_Y_UP())?;
    let n = Plane::of(&ws.slice.grid).normal();
    let layers = ws.slice.grid.layers;
    let corner = |g: f64| {
        let mut p = space.axes.map(|a| a.min as f32);
        p[n] = (g * STACK_CM_PER_DEG) as f32;
        p
    };
    let (g0, g1) = (ws.slice.gamma_deg(0), ws.slice.gamma_deg(layers - 1));
    rec.log_static(
        "stack/gamma_axis",
        &rerun::LineStrips3D::new([[corner(g0), corner(g1)]])
            .with_colors([Color::from_rgb(200, 200, 200)]),
    )?;
    let mut ticks: Vec<f64> = vec![g0, g1];
    let first = (g0 / 90.0).ceil() as i64;
    let last = (g1 / 90.0).floor() as i64;
    ticks.extend(
        (first..=last)
            .map(|k| 90.0 * k as f64)
            .filter(|g| (g - g0).abs() > 20.0 && (g1 - g).abs() > 20.0),
    );
    rec.log_static(
        "stack/gamma_ticks",
        &Points3D::new(ticks.iter().map(|&g| corner(g)))
            .with_radii([0.6])
            .with_labels(ticks.iter().map(|g| format!("γ = {g:.0}°")))
            .with_show_labels(true),
    )?;
    Ok(())
}

/// A branch's boundary and barrier meshes under `base`.
fn log_meshes(
    rec: &RecordingStream,
    base: &str,
    ws: &Workspace,
    b: usize,
    s: &super::surface::BranchSurfaces,
) -> Result<()> {
    let bw = &ws.branches[b];
    let c = branch_color(bw.branch);
    for (name, mesh, color) in [
        (
            "boundary_surface",
            &s.boundary,
            Color::from_unmultiplied_rgba(c[0], c[1], c[2], BOUNDARY_ALPHA),
        ),
        ("barrier_surface", &s.barrier, shade(colors::BARRIER, 1.0)),
    ] {
        if mesh.is_empty() {
            continue;
        }
        rec.log_static(
            format!("{base}/{name}"),
            &Mesh3D::new(mesh.positions.iter().copied())
                .with_triangle_indices(mesh.triangles.iter().copied())
                .with_vertex_normals(mesh.normals.iter().copied())
                .with_albedo_factor(color.0),
        )?;
    }
    Ok(())
}

/// Logs foot B's positions sampled by forward kinematics as one static
/// cloud, `world/forward/points`.
pub fn log_forward(rec: &RecordingStream, cloud: &ForwardCloud) -> Result<()> {
    rec.log_static(
        "world/forward/points",
        &Points3D::new(cloud.positions.iter().map(vec3))
            .with_colors([shade(colors::FORWARD, 1.0)])
            .with_radii([FORWARD_RADIUS]),
    )?;
    Ok(())
}

/// Radius of the forward-kinematics points (cm).
const FORWARD_RADIUS: f32 = 0.25;
