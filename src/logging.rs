//! The Rerun logging layer: the robot, the workspace, trajectory attempts
//! and barrier inspections, streamed live or saved to an `.rrd` file.
//!
//! Entity tree (frame {A}, cm, y up):
//! - `world` — view coordinates (right-handed, y up);
//! - `world/scene/beams` — beams of the scene (grey boxes, static);
//! - `world/workspace/<branch>/{reachable,boundary,barrier}` (branch: `sigma2_pos`, `sigma1_neg_sigma2_pos`, …) — static point
//!   clouds per IK branch; `reachable` carries component class ids;
//! - `world/trajectory/robot/*`, `world/trajectory/trace` — on timeline `step`;
//!   `world/trajectory/blocked/*` — the blocked posture, static;
//! - `world/inspection/robot/*`, `world/inspection/node` — on timeline `barrier`;
//! - `plots/actuators/<u1_a…>`, `plots/separation` — scalars on `step`;
//! - `events` — text log (start, blocked step, inspections); `summary` — static text.

use std::path::PathBuf;

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView,
    TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::{
    AnnotationContext, Arrows3D, Boxes3D, Color, FillMode, LineStrips3D, Points3D, Quaternion,
    RecordingStream, Scalars, TextDocument, TextLog, TextLogLevel, ViewCoordinates,
};

use crate::collision::{OrientedBox, Pair, Part, RobotBoxes};
use crate::error::{Error, Result};
use crate::inspect::BarrierInspection;
use crate::kinematics::{Branch, LinkFrames, Posture};
use crate::robot::Robot;
use crate::trajectory::{Outcome, Trajectory};
use crate::workspace::Workspace;
use crate::workspace::scene::Beam;

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// Save to an `.rrd` file (written to a temporary file, renamed by [`Recorder::finish`]).
    Save(PathBuf),
    /// Start the `rerun` viewer (must be on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer at this gRPC URL.
    Connect(String),
}

/// An open recording and, when saving, its temporary and final paths.
pub struct Recorder {
    /// The Rerun recording stream.
    pub rec: RecordingStream,
    save: Option<(tempfile::TempPath, PathBuf)>,
}

fn rerun_err(e: impl std::fmt::Display) -> Error {
    Error::Rerun(e.to_string())
}

/// Application id of every recording (the viewer groups recordings by it).
pub const APP_ID: &str = "hyrecro";

impl Recorder {
    /// Opens a recording on `sink`. For [`Sink::Save`] the output directory is
    /// checked (a temporary file is created in it) before anything is computed.
    pub fn new(sink: &Sink) -> Result<Self> {
        let builder = rerun::RecordingStreamBuilder::new(APP_ID);
        match sink {
            Sink::Save(path) => {
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let tmp = tempfile::Builder::new()
                    .prefix(".hyrecro-")
                    .suffix(".rrd.tmp")
                    .tempfile_in(&dir)
                    .map_err(|e| Error::io(&dir, e))?
                    .into_temp_path();
                let rec = builder.save(&tmp).map_err(rerun_err)?;
                Ok(Recorder {
                    rec,
                    save: Some((tmp, path.clone())),
                })
            }
            Sink::Spawn => {
                if !on_path("rerun") {
                    return Err(Error::Rerun(
                        "--spawn needs the `rerun` viewer on PATH: pip install rerun-sdk==0.36.3"
                            .into(),
                    ));
                }
                Ok(Recorder {
                    rec: builder.spawn().map_err(rerun_err)?,
                    save: None,
                })
            }
            Sink::Connect(url) => Ok(Recorder {
                rec: builder.connect_grpc_opts(url.clone()).map_err(rerun_err)?,
                save: None,
            }),
        }
    }

    /// Flushes the recording and, when saving, renames the temporary file to
    /// its final path. Returns the saved path.
    pub fn finish(self) -> Result<Option<PathBuf>> {
        self.rec.flush_blocking().map_err(rerun_err)?;
        drop(self.rec);
        match self.save {
            Some((tmp, path)) => {
                crate::workspace::output::make_readable(&tmp).map_err(|e| Error::io(&path, e))?;
                tmp.persist(&path).map_err(|e| Error::io(&path, e.error))?;
                Ok(Some(path))
            }
            None => Ok(None),
        }
    }
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// Colour of a branch, in the order of `MODEL.md`: blue and red as in the
/// paper's figures for σ2 = +1 / −1, then green and orange.
pub fn branch_color(branch: Branch) -> [u8; 3] {
    match (branch.sigma1, branch.sigma2) {
        (0 | 1, 1) => [40, 110, 230],
        (0 | 1, _) => [220, 50, 50],
        (_, 1) => [40, 170, 80],
        _ => [240, 150, 30],
    }
}

/// Colour of internal barrier nodes: bright yellow, unlike every branch.
pub const BARRIER_COLOR: [u8; 3] = [255, 225, 0];
const LEG_A_COLOR: [u8; 4] = [0, 150, 136, 255];
const LEG_B_COLOR: [u8; 4] = [150, 90, 200, 255];
const COLLISION_COLOR: [u8; 4] = [255, 0, 0, 255];
const BEAM_COLOR: [u8; 4] = [150, 150, 150, 255];

/// Entity path segment of a branch, e.g. `sigma2_pos` or `sigma1_neg_sigma2_pos`.
pub fn branch_path(branch: Branch) -> String {
    let s = |x: i8| if x > 0 { "pos" } else { "neg" };
    if branch.sigma1 == 0 {
        format!("sigma2_{}", s(branch.sigma2))
    } else {
        format!("sigma1_{}_sigma2_{}", s(branch.sigma1), s(branch.sigma2))
    }
}

fn shade(c: [u8; 3], f: f32) -> Color {
    let s = |x: u8| (f32::from(x) * f).min(255.0) as u8;
    Color::from_rgb(s(c[0]), s(c[1]), s(c[2]))
}

/// Logs the static parts: view coordinates, the beams and the summary text.
pub fn log_scene(rec: &RecordingStream, beams: &[Beam], summary: &str) -> Result<()> {
    rec.log_static("world", &ViewCoordinates::RIGHT_HAND_Y_UP())
        .map_err(rerun_err)?;
    if !beams.is_empty() {
        let boxes = Boxes3D::from_centers_and_half_sizes(
            beams.iter().map(|b| vec3(&b.centre)),
            beams.iter().map(|b| vec3(&(b.size * 0.5))),
        )
        .with_quaternions(beams.iter().map(|b| {
            let q = nalgebra::UnitQuaternion::from_rotation_matrix(&b.rotation);
            quat(&q)
        }))
        .with_colors(beams.iter().map(|_| {
            Color::from_unmultiplied_rgba(BEAM_COLOR[0], BEAM_COLOR[1], BEAM_COLOR[2], 90)
        }))
        .with_fill_mode(FillMode::Solid)
        .with_labels(beams.iter().map(|b| b.name.clone()));
        rec.log_static("world/scene/beams", &boxes)
            .map_err(rerun_err)?;
    }
    rec.log_static(
        "summary",
        &TextDocument::new(summary).with_media_type(rerun::MediaType::markdown()),
    )
    .map_err(rerun_err)?;
    Ok(())
}

fn vec3(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn quat(q: &nalgebra::UnitQuaternion<f64>) -> Quaternion {
    Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// Logs the workspace as static point clouds, one entity per branch, with a
/// legend (annotation context: one class per component) and colours per branch.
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
        let base = format!("world/workspace/{}", branch_path(bw.branch));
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
        )
        .map_err(rerun_err)?;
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
        rec.log_static(format!("{base}/reachable"), &points)
            .map_err(rerun_err)?;
        let boundary: Vec<usize> = bw.boundary.difference(&bw.barrier).iter().collect();
        rec.log_static(
            format!("{base}/boundary"),
            &Points3D::new(boundary.iter().map(|&i| vec3(&grid.position(i))))
                .with_colors([shade(color, 0.45)])
                .with_radii([radius * 1.2]),
        )
        .map_err(rerun_err)?;
        let barrier: Vec<usize> = bw.barrier.iter().collect();
        rec.log_static(
            format!("{base}/barrier"),
            &Points3D::new(barrier.iter().map(|&i| vec3(&grid.position(i))))
                .with_colors([shade(BARRIER_COLOR, 1.0)])
                .with_radii([radius * 1.6])
                .with_labels(["internal barrier"])
                .with_show_labels(false),
        )
        .map_err(rerun_err)?;
    }
    Ok(())
}

/// Names of the eight actuators, in the order drawn.
pub const ACTUATORS: [&str; 8] = [
    "u1_a", "v1_a", "u2_a", "v2_a", "u1_b", "v1_b", "u2_b", "v2_b",
];

/// The eight actuator segments (anchor to anchor) of a posture, in {A} (cm),
/// in the order of [`ACTUATORS`], with the body of each leg at `display_psi1`.
pub fn actuator_segments(robot: &Robot, q: &Posture) -> [[nalgebra::Point3<f64>; 2]; 8] {
    use nalgebra::Point3;
    let f = LinkFrames::new(robot, q);
    let (hb, hp, h) = (
        0.5 * robot.geometry.b,
        0.5 * robot.geometry.p,
        robot.geometry.h,
    );
    let leg = |foot: &crate::kinematics::Pose,
               body: &crate::kinematics::Pose,
               distal: &crate::kinematics::Pose,
               psi1: f64| {
        let mut out = [[Point3::origin(); 2]; 4];
        for (k, sx) in [-1.0, 1.0].into_iter().enumerate() {
            out[k] = [
                foot * Point3::new(sx * hp, 0.0, 0.0),
                body * Point3::new(sx * hb, psi1, 0.0),
            ];
            out[2 + k] = [
                body * Point3::new(sx * hb, psi1 + h, 0.0),
                distal * Point3::new(sx * hp, 0.0, 0.0),
            ];
        }
        out
    };
    let a = leg(
        &crate::kinematics::Pose::identity(),
        &f.body_a,
        &f.distal_a,
        q.leg_a().display_psi1(robot),
    );
    let b = leg(
        &f.foot_b,
        &f.body_b,
        &f.distal_b,
        q.leg_b().display_psi1(robot),
    );
    [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
}

/// Logs a posture under `base` (e.g. `world/trajectory/robot`): the four
/// collision boxes (leg colours, red when in a colliding pair of `highlight`),
/// the central bodies, the eight actuators (red when outside their limits),
/// the hip segment and both hip axes.
pub fn log_robot(
    rec: &RecordingStream,
    base: &str,
    robot: &Robot,
    q: &Posture,
    highlight: &[Pair],
) -> Result<()> {
    log_robot_as(rec, base, robot, q, highlight, false)
}

/// [`log_robot`], as static data when `as_static` (visible on every timeline step).
pub fn log_robot_as(
    rec: &RecordingStream,
    base: &str,
    robot: &Robot,
    q: &Posture,
    highlight: &[Pair],
    as_static: bool,
) -> Result<()> {
    let log = |path: String, what: &dyn rerun::AsComponents| -> Result<()> {
        if as_static {
            rec.log_static(path, what).map_err(rerun_err)
        } else {
            rec.log(path, what).map_err(rerun_err)
        }
    };
    let boxes = RobotBoxes::new(robot, q);
    let parts = [Part::FootA, Part::BodyA, Part::FootB, Part::BodyB];
    let red = |p: Part| highlight.iter().any(|pair| pair.0 == p || pair.1 == p);
    for part in parts {
        let b: &OrientedBox = boxes.part(part);
        let leg_color = if matches!(part, Part::FootA | Part::BodyA) {
            LEG_A_COLOR
        } else {
            LEG_B_COLOR
        };
        let c = if red(part) {
            COLLISION_COLOR
        } else {
            leg_color
        };
        let alpha = if matches!(part, Part::BodyA | Part::BodyB) {
            70
        } else {
            220
        };
        log(
            format!("{base}/{}", part.name()),
            &Boxes3D::from_centers_and_half_sizes(
                [vec3(&b.pose.translation.vector)],
                [vec3(&b.half_extents)],
            )
            .with_quaternions([quat(&b.pose.rotation)])
            .with_colors([Color::from_unmultiplied_rgba(c[0], c[1], c[2], alpha)])
            .with_fill_mode(FillMode::Solid)
            .with_labels([part.name()])
            .with_show_labels(false),
        )?;
    }
    let segments = actuator_segments(robot, q);
    let (lo, hi) = (robot.l_min() - 1e-9, robot.l_max() + 1e-9);
    log(
        format!("{base}/actuators"),
        &LineStrips3D::new(
            segments
                .iter()
                .map(|s| [vec3(&s[0].coords), vec3(&s[1].coords)]),
        )
        .with_colors(segments.iter().enumerate().map(|(k, s)| {
            let len = (s[1] - s[0]).norm();
            if len < lo || len > hi {
                Color::from_rgb(255, 0, 0)
            } else if k < 4 {
                Color::from_rgb(20, 90, 80)
            } else {
                Color::from_rgb(90, 40, 130)
            }
        }))
        .with_radii([0.25])
        .with_labels(ACTUATORS)
        .with_show_labels(false),
    )?;
    let f = LinkFrames::new(robot, q);
    let ha = f.distal_a.translation.vector;
    let hb = f.distal_b.translation.vector;
    log(
        format!("{base}/hip"),
        &LineStrips3D::new([[vec3(&ha), vec3(&hb)]])
            .with_colors([Color::from_rgb(60, 60, 60)])
            .with_radii([0.6])
            .with_labels(["hip"])
            .with_show_labels(false),
    )?;
    let axis_a = f.distal_a.rotation * nalgebra::Vector3::y() * 5.0;
    let axis_b = f.distal_b.rotation * nalgebra::Vector3::y() * 5.0;
    log(
        format!("{base}/hip_axes"),
        &Arrows3D::from_vectors([vec3(&axis_a), vec3(&axis_b)])
            .with_origins([vec3(&ha), vec3(&hb)])
            .with_colors([Color::from_rgb(0, 120, 110), Color::from_rgb(120, 60, 170)])
            .with_labels(["hip axis A", "hip axis B"])
            .with_show_labels(false),
    )?;
    Ok(())
}

/// Logs a trajectory attempt on timeline `step`: robot, foot B's trace,
/// actuator lengths and smallest leg separation, and the blocked event.
pub fn log_trajectory(rec: &RecordingStream, robot: &Robot, traj: &Trajectory) -> Result<()> {
    let mut trace: Vec<[f32; 3]> = Vec::new();
    for (k, step) in traj.steps.iter().enumerate() {
        rec.set_time_sequence("step", k as i64);
        let highlight: Vec<Pair> = if step.feasible {
            Vec::new()
        } else {
            step.assessment
                .as_ref()
                .map(|a| a.interference.intersecting.clone())
                .unwrap_or_default()
        };
        if let Some(q) = &step.posture {
            log_robot(rec, "world/trajectory/robot", robot, q, &highlight)?;
            for (name, seg) in ACTUATORS.iter().zip(actuator_segments(robot, q)) {
                rec.log(
                    format!("plots/actuators/{name}"),
                    &Scalars::single((seg[1] - seg[0]).norm()),
                )
                .map_err(rerun_err)?;
            }
        }
        if let Some(a) = &step.assessment {
            rec.log(
                "plots/separation",
                &Scalars::single(a.interference.min_separation),
            )
            .map_err(rerun_err)?;
        }
        if step.feasible {
            trace.push(vec3(&step.position));
        }
        rec.log(
            "world/trajectory/trace",
            &LineStrips3D::new([trace.clone()])
                .with_colors([Color::from_rgb(20, 20, 20)])
                .with_radii([0.3]),
        )
        .map_err(rerun_err)?;
        rec.log(
            "world/trajectory/target",
            &Points3D::new([vec3(&step.position)])
                .with_colors([if step.feasible {
                    Color::from_rgb(20, 20, 20)
                } else {
                    Color::from_rgb(255, 0, 0)
                }])
                .with_radii([0.8]),
        )
        .map_err(rerun_err)?;
        if k == 0 {
            let text = format!(
                "start at ({:.1}, {:.1}, {:.1}) cm on {}",
                step.position.x,
                step.position.y,
                step.position.z,
                traj.branch.label()
            );
            rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))
                .map_err(rerun_err)?;
        }
    }
    let (level, text) = match &traj.outcome {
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
    };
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
                &a.interference.intersecting,
                true,
            )?;
        }
    }
    rec.log("events", &TextLog::new(text).with_level(level))
        .map_err(rerun_err)?;
    rec.reset_time();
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
            &[ins.report.nearest_pair],
        )?;
        rec.log(
            "world/inspection/node",
            &Points3D::new([vec3(&ins.position)])
                .with_colors([shade(BARRIER_COLOR, 1.0)])
                .with_radii([1.0]),
        )
        .map_err(rerun_err)?;
        rec.log(
            "plots/inspection_separation",
            &Scalars::single(ins.report.min_separation),
        )
        .map_err(rerun_err)?;
        let text = format!(
            "barrier node {} at ({:.2}, {:.2}, {:.2}) cm: nearest pair {} at {:.3} cm",
            ins.node,
            ins.position.x,
            ins.position.y,
            ins.position.z,
            ins.report.nearest_pair.name(),
            ins.report.min_separation
        );
        rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))
            .map_err(rerun_err)?;
    }
    rec.reset_time();
    Ok(())
}

/// Sends the default layout: the workspace with the trajectory (timeline
/// `step`) and with the barrier inspection (timeline `barrier`), the plots,
/// the summary and the event log.
pub fn send_blueprint(rec: &RecordingStream) -> Result<()> {
    let trajectory_view = Spatial3DView::new("Workspace and trajectory (timeline: step)")
        .with_origin("/world")
        .with_contents(["+ /world/**", "- /world/inspection/**"]);
    let inspection_view = Spatial3DView::new("Barrier inspection (timeline: barrier)")
        .with_origin("/world")
        .with_contents(["+ /world/**", "- /world/trajectory/**"]);
    let layout = Horizontal::new([
        Vertical::new([
            trajectory_view.into(),
            TimeSeriesView::new("Actuator lengths (cm)")
                .with_origin("/plots/actuators")
                .into(),
        ])
        .with_row_shares([3.0, 1.0])
        .into(),
        Vertical::new([
            inspection_view.into(),
            TimeSeriesView::new("Smallest leg separation (cm)")
                .with_origin("/plots")
                .with_contents(["+ /plots/separation", "+ /plots/inspection_separation"])
                .into(),
            TextDocumentView::new("Summary")
                .with_origin("/summary")
                .into(),
            TextLogView::new("Events").with_origin("/events").into(),
        ])
        .with_row_shares([3.0, 1.0, 1.5, 1.0])
        .into(),
    ])
    .with_column_shares([3.0, 2.0]);
    Blueprint::new(layout)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline("step"))
        .send(rec, BlueprintActivation::default())
        .map_err(rerun_err)
}
