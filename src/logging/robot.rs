//! A posture of the robot: its collision boxes, actuators, hip and hip axes.

use rerun::{Arrows3D, Boxes3D, Color, FillMode, LineStrips3D, RecordingStream};

use super::{BODY_ALPHA, FOOT_ALPHA, colors, quat, vec3};
use crate::collision::{Pair, Part, RobotBoxes};
use crate::error::Result;
use crate::kinematics::{ACTUATOR_NAMES, LinkFrames, Posture};
use crate::robot::Robot;

/// Length of the hip-axis arrows (cm).
const HIP_AXIS_LENGTH: f64 = 5.0;
/// Radius of the actuator lines (cm).
const ACTUATOR_RADIUS: f32 = 0.25;
/// Radius of the hip segment (cm).
const HIP_RADIUS: f32 = 0.6;
/// Actuators within this of their limits (cm) are drawn as within them.
const LIMIT_SLACK: f64 = 1e-9;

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
            rec.log_static(path, what)?;
        } else {
            rec.log(path, what)?;
        }
        Ok(())
    };
    let boxes = RobotBoxes::new(robot, q);
    let red = |p: Part| highlight.iter().any(|pair| pair.0 == p || pair.1 == p);
    for part in [Part::FootA, Part::BodyA, Part::FootB, Part::BodyB] {
        let b = boxes.part(part);
        let leg_color = if matches!(part, Part::FootA | Part::BodyA) {
            colors::LEG_A
        } else {
            colors::LEG_B
        };
        let c = if red(part) {
            colors::COLLISION
        } else {
            leg_color
        };
        let alpha = if matches!(part, Part::BodyA | Part::BodyB) {
            BODY_ALPHA
        } else {
            FOOT_ALPHA
        };
        log(
            format!("{base}/{}", part.name()),
            &Boxes3D::from_centers_and_half_sizes([vec3(&b.centre)], [vec3(&b.half_extents)])
                .with_quaternions([quat(&b.quaternion())])
                .with_colors([Color::from_unmultiplied_rgba(c[0], c[1], c[2], alpha)])
                .with_fill_mode(FillMode::Solid)
                .with_labels([part.name()])
                .with_show_labels(false),
        )?;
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
    log(
        format!("{base}/hip"),
        &LineStrips3D::new([[vec3(&ha), vec3(&hb)]])
            .with_colors([rgb(colors::HIP)])
            .with_radii([HIP_RADIUS])
            .with_labels(["hip"])
            .with_show_labels(false),
    )?;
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
