//! A posture of the robot: its collision boxes, actuators, hip and hip axes.

use rerun::{Arrows3D, Boxes3D, Color, FillMode, LineStrips3D, RecordingStream};

use super::error::Result;
use super::{BODY_ALPHA, FOOT_ALPHA, colors, quat, vec3};
use crate::collision::{Part, RobotBoxes};
use crate::kinematics::{ACTUATOR_NAMES, LinkFrames, Posture};
use crate::robot::Robot;

/// Length of the hip-axis arrows (cm).
const HIP_AXIS_LENGTH: f64 = 5.0;
/// Radius of the actuator lines (cm).
const ACTUATOR_RADIUS: f32 = 0.25;
/// Actuators within this of their limits (cm) are drawn as within them.
const LIMIT_SLACK: f64 = 1e-9;

/// Logs a posture under `base` (e.g. `world/trajectory/robot`): the five
/// collision boxes (leg colours, the hip grey; red when in `highlight`),
/// the eight actuators (red when outside their limits) and both hip axes.
pub fn log_robot(
    rec: &RecordingStream,
    base: &str,
    robot: &Robot,
    q: &Posture,
    highlight: &[Part],
) -> Result<()> {
    log_robot_as(rec, base, robot, q, highlight, false)
}

/// Each box of the robot at posture `q` as drawn: its leg's colour (red
/// when `highlight`ed), bodies and hip more translucent than the feet.
fn part_boxes(robot: &Robot, q: &Posture, highlight: &[Part]) -> Vec<(Part, Boxes3D)> {
    let boxes = RobotBoxes::new(robot, q);
    Part::ALL
        .into_iter()
        .map(|part| {
            let b = boxes.part(part);
            let leg_color = match part {
                Part::FootA | Part::BodyA => colors::LEG_A,
                Part::FootB | Part::BodyB => colors::LEG_B,
                Part::Hip => colors::HIP_BOX,
            };
            let c = if highlight.contains(&part) {
                colors::COLLISION
            } else {
                leg_color
            };
            let alpha = if matches!(part, Part::BodyA | Part::BodyB | Part::Hip) {
                BODY_ALPHA
            } else {
                FOOT_ALPHA
            };
            let drawn =
                Boxes3D::from_centers_and_half_sizes([vec3(&b.centre)], [vec3(&b.half_extents)])
                    .with_quaternions([quat(&b.quaternion())])
                    .with_colors([Color::from_unmultiplied_rgba(c[0], c[1], c[2], alpha)])
                    .with_fill_mode(FillMode::Solid)
                    .with_labels([part.name()])
                    .with_show_labels(false);
            (part, drawn)
        })
        .collect()
}

/// [`log_robot`], as static data when `as_static` (visible on every timeline step).
pub fn log_robot_as(
    rec: &RecordingStream,
    base: &str,
    robot: &Robot,
    q: &Posture,
    highlight: &[Part],
    as_static: bool,
) -> Result<()> {
    let log = |path: String, what: &dyn rerun::AsComponents| -> Result<()> {
        if as_static {
            rec.log_static(path, what)?;
        } else {
            rec.log(path, what)?;
        }
        Ok(())
    };
    for (part, boxes) in part_boxes(robot, q, highlight) {
        log(format!("{base}/{}", part.name()), &boxes)?;
    }
    let segments = q.actuator_segments(robot);
    let (lo, hi) = (robot.l_min() - LIMIT_SLACK, robot.l_max() + LIMIT_SLACK);
    let rgb = |c: [u8; 3]| Color::from_rgb(c[0], c[1], c[2]);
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
                let [r, g, b, _] = colors::COLLISION;
                Color::from_rgb(r, g, b)
            } else if k < 4 {
                rgb(colors::ACTUATOR_A)
            } else {
                rgb(colors::ACTUATOR_B)
            }
        }))
        .with_radii([ACTUATOR_RADIUS])
        .with_labels(ACTUATOR_NAMES)
        .with_show_labels(false),
    )?;
    let f = LinkFrames::new(robot, q);
    let ha = f.distal_a.translation.vector;
    let hb = f.distal_b.translation.vector;
    let axis_a = f.distal_a.rotation * nalgebra::Vector3::y() * HIP_AXIS_LENGTH;
    let axis_b = f.distal_b.rotation * nalgebra::Vector3::y() * HIP_AXIS_LENGTH;
    log(
        format!("{base}/hip_axes"),
        &Arrows3D::from_vectors([vec3(&axis_a), vec3(&axis_b)])
            .with_origins([vec3(&ha), vec3(&hb)])
            .with_colors(colors::HIP_AXES.map(rgb))
            .with_labels(["hip axis A", "hip axis B"])
            .with_show_labels(false),
    )?;
    Ok(())
}
