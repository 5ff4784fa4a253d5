//! The scene and the workspace as static entities.

use rerun::{
    AnnotationContext, Boxes3D, Color, FillMode, Mesh3D, Points3D, RecordingStream, TextDocument,
    ViewCoordinates,
};

use super::slice2d::Plane;
use super::{branch_color, colors, quat, shade, vec3};
use crate::error::Result;
use crate::forward::ForwardCloud;
use crate::structure::Beam;
use crate::workspace::Workspace;
use crate::workspace::surface::surfaces;

/// Logs the static parts: view coordinates, the beams and the summary text.
pub fn log_scene(rec: &RecordingStream, beams: &[Beam], summary: &str) -> Result<()> {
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
        .with_fill_mode(FillMode::Solid)
        .with_labels(beams.iter().map(|b| {
            let role = match (b.support, b.collide) {
                (true, true) => " (foot A stands on it)",
                (true, false) => " (foot A stands on it; not an obstacle)",
                (false, false) => " (not an obstacle)",
                (false, true) => "",
            };
            format!("{}{role}", b.name)
        }));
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
    let three_d = grid.dimension() >= 3;
    let plane = Plane::of(grid);
    for (b, bw) in ws.branches.iter().enumerate() {
        let base = format!("world/workspace/{}", bw.branch.path());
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
            base.as_str(),
            &AnnotationContext::new(
                classes
                    .iter()
                    .map(|(id, label, c)| (*id, label.as_str(), *c)),
            ),
        )?;
        if three_d {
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
        let at = |i: usize| vec3(&(grid.position(i) + lift));
        let reachable: Vec<usize> = bw.reachable.iter().collect();
        let points = Points3D::new(reachable.iter().map(|&i| at(i)))
            .with_class_ids(
                reachable
                    .iter()
                    .map(|&i| bw.components[i].min(u32::from(u16::MAX)) as u16),
            )
            .with_radii([radius]);
        rec.log_static(format!("{base}/reachable"), &points)?;
        let boundary: Vec<usize> = bw.boundary.difference(&bw.barrier).iter().collect();
        rec.log_static(
            format!("{base}/boundary"),
            &Points3D::new(boundary.iter().map(|&i| at(i)))
                .with_colors([shade(color, 0.45)])
                .with_radii([radius * 1.2]),
        )?;
        let barrier: Vec<usize> = bw.barrier.iter().collect();
        rec.log_static(
            format!("{base}/barrier"),
            &Points3D::new(barrier.iter().map(|&i| at(i)))
                .with_colors([shade(colors::BARRIER, 1.0)])
                .with_radii([radius * 1.6])
                .with_labels(["internal barrier"])
                .with_show_labels(false),
        )?;
        if !ws.structure.is_empty() {
            let closed: Vec<usize> = bw.closed_by_structure.iter().collect();
            rec.log_static(
                format!("{base}/closed_by_structure"),
                &Points3D::new(closed.iter().map(|&i| at(i)))
                    .with_colors([shade(colors::CLOSED, 1.0)])
                    .with_radii([radius * 0.8])
                    .with_labels(["closed by the structure"])
                    .with_show_labels(false),
            )?;
        }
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
