//! The scene and the workspace as static entities.

use rerun::{
    AnnotationContext, Boxes3D, Color, FillMode, Points3D, RecordingStream, TextDocument,
    ViewCoordinates,
};

use super::{branch_color, colors, quat, shade, vec3};
use crate::error::Result;
use crate::forward::ForwardCloud;
use crate::structure::Beam;
use crate::workspace::Workspace;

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

/// Logs the workspace as static point clouds, one entity per branch, with a
/// legend (annotation context: one class per component) and colours per
/// branch; with a structure, the nodes it closes as their own cloud
/// (`closed_by_structure`).
pub fn log_workspace(rec: &RecordingStream, ws: &Workspace) -> Result<()> {
    let grid = &ws.slice.grid;
    let spacing = grid
        .axes
        .iter()
        .map(|a| a.spacing())
        .filter(|s| *s > 0.0)
        .fold(f64::INFINITY, f64::min) as f32;
    let radius = 0.3 * spacing;
    for bw in &ws.branches {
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
        let reachable: Vec<usize> = bw.reachable.iter().collect();
        let points = Points3D::new(reachable.iter().map(|&i| vec3(&grid.position(i))))
            .with_colors(reachable.iter().map(|&i| {
                let k = bw.components[i].saturating_sub(1) as usize;
                shade(color, 1.0 - 0.08 * (k.min(5) as f32))
            }))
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
            &Points3D::new(boundary.iter().map(|&i| vec3(&grid.position(i))))
                .with_colors([shade(color, 0.45)])
                .with_radii([radius * 1.2]),
        )?;
        let barrier: Vec<usize> = bw.barrier.iter().collect();
        rec.log_static(
            format!("{base}/barrier"),
            &Points3D::new(barrier.iter().map(|&i| vec3(&grid.position(i))))
                .with_colors([shade(colors::BARRIER, 1.0)])
                .with_radii([radius * 1.6])
                .with_labels(["internal barrier"])
                .with_show_labels(false),
        )?;
        if !ws.structure.is_empty() {
            let closed: Vec<usize> = bw.closed_by_structure.iter().collect();
            rec.log_static(
                format!("{base}/closed_by_structure"),
                &Points3D::new(closed.iter().map(|&i| vec3(&grid.position(i))))
                    .with_colors([shade(colors::CLOSED, 1.0)])
                    .with_radii([radius * 0.8])
                    .with_labels(["closed by the structure"])
                    .with_show_labels(false),
            )?;
        }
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
