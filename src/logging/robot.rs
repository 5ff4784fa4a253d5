//! A posture of the robot: its collision boxes, actuators, hip and hip axes.

use rerun::{Arrows3D, Boxes3D, Color, FillMode, LineStrips3D, RecordingStream, TimeColumn};

use super::error::Result;
use super::{BODY_ALPHA, FOOT_ALPHA, colors, quat, send_columns, vec3};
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

/// Each box of the robot at posture `q` as drawn: its place and turn,
/// and [`part_style`] (red when `highlight`ed).
fn part_boxes(robot: &Robot, q: &Posture, highlight: &[Part]) -> Vec<(Part, [Boxes3D; 2])> {
    let boxes = RobotBoxes::new(robot, q);
    Part::ALL
        .into_iter()
        .map(|part| {
            let b = boxes.part(part);
            let placed =
                Boxes3D::from_centers_and_half_sizes([vec3(&b.centre)], [vec3(&b.half_extents)])
                    .with_quaternions([quat(&b.quaternion())]);
            (part, [placed, part_style(part, highlight.contains(&part))])
        })
        .collect()
}

/// What a box of `part` looks like at any posture: its leg's colour (red
/// when `highlighted`), solid, labelled with the part's name (hidden).
fn part_style(part: Part, highlighted: bool) -> Boxes3D {
    Boxes3D::update_fields()
        .with_colors([part_color(part, highlighted)])
        .with_fill_mode(FillMode::Solid)
        .with_labels([part.name()])
        .with_show_labels(false)
}

/// What the actuators look like at any posture: their radius and names
/// (hidden); their colours follow their lengths ([`actuator_lines`]).
fn actuator_style() -> LineStrips3D {
    LineStrips3D::update_fields()
        .with_radii([ACTUATOR_RADIUS])
        .with_labels(ACTUATOR_NAMES)
        .with_show_labels(false)
}

/// What the hip axes look like at any posture: their colours and names
/// (hidden).
fn hip_axes_style() -> Arrows3D {
    Arrows3D::update_fields()
        .with_colors(colors::HIP_AXES.map(rgb))
        .with_labels(["hip axis A", "hip axis B"])
        .with_show_labels(false)
}

/// A box's colour: its leg's (red when `highlighted`), bodies and hip
/// more translucent than the feet.
fn part_color(part: Part, highlighted: bool) -> Color {
    let leg_color = match part {
        Part::FootA | Part::BodyA => colors::LEG_A,
        Part::FootB | Part::BodyB => colors::LEG_B,
        Part::Hip => colors::HIP_BOX,
    };
    let c = if highlighted {
        colors::COLLISION
    } else {
        leg_color
    };
    let alpha = if matches!(part, Part::BodyA | Part::BodyB | Part::Hip) {
        BODY_ALPHA
    } else {
        FOOT_ALPHA
    };
    Color::from_unmultiplied_rgba(c[0], c[1], c[2], alpha)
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
    let (strips, strip_colors) = actuator_lines(robot, q);
    log(
        format!("{base}/actuators"),
        &[
            LineStrips3D::new(strips).with_colors(strip_colors),
            actuator_style(),
        ],
    )?;
    let (vectors, origins) = hip_axes(robot, q);
    log(
        format!("{base}/hip_axes"),
        &[
            Arrows3D::from_vectors(vectors).with_origins(origins),
            hip_axes_style(),
        ],
    )?;
    Ok(())
}

/// An sRGB colour from its three bytes.
fn rgb(c: [u8; 3]) -> Color {
    Color::from_rgb(c[0], c[1], c[2])
}

/// The eight actuators at posture `q` as drawn (frame {A}, cm): each a
/// segment, red when outside its limits, else its leg's colour.
fn actuator_lines(robot: &Robot, q: &Posture) -> ([[[f32; 3]; 2]; 8], [Color; 8]) {
    let segments = q.actuator_segments(robot);
    let (lo, hi) = (robot.l_min() - LIMIT_SLACK, robot.l_max() + LIMIT_SLACK);
    let strips = segments.map(|s| [vec3(&s[0].coords), vec3(&s[1].coords)]);
    let mut k = 0;
    let colours = segments.map(|s| {
        let len = (s[1] - s[0]).norm();
        let c = if len < lo || len > hi {
            let [r, g, b, _] = colors::COLLISION;
            Color::from_rgb(r, g, b)
        } else if k < 4 {
            rgb(colors::ACTUATOR_A)
        } else {
            rgb(colors::ACTUATOR_B)
        };
        k += 1;
        c
    });
    (strips, colours)
}

/// Both hip axes at posture `q` (frame {A}, cm): the arrows' vectors
/// ([`HIP_AXIS_LENGTH`] along each distal frame's y) and origins (the hip
/// pivots).
fn hip_axes(robot: &Robot, q: &Posture) -> ([[f32; 3]; 2], [[f32; 3]; 2]) {
    let f = LinkFrames::new(robot, q);
    let axis = |d: &crate::kinematics::Pose| d.rotation * nalgebra::Vector3::y() * HIP_AXIS_LENGTH;
    (
        [vec3(&axis(&f.distal_a)), vec3(&axis(&f.distal_b))],
        [
            vec3(&f.distal_a.translation.vector),
            vec3(&f.distal_b.translation.vector),
        ],
    )
}

/// A motion's postures under one entity path, kept to be sent as columns
/// ([`RobotColumns::send`]): what [`log_robot`] logs at each sample that
/// changes with the posture (the boxes' centres, half sizes and
/// orientations, the actuators' segments and colours, the hip axes); the
/// rest (box colours, fill, labels, radii) is logged once, static, by
/// [`RobotColumns::log_style`].
#[derive(Default)]
pub(crate) struct RobotColumns {
    boxes: [BoxColumn; 5],
    strips: Vec<[[f32; 3]; 2]>,
    strip_colors: Vec<Color>,
    axes: Vec<[f32; 3]>,
    axis_origins: Vec<[f32; 3]>,
}

/// One box's centres, half sizes and orientations (frame {A}, cm).
#[derive(Default)]
struct BoxColumn {
    centres: Vec<[f32; 3]>,
    halves: Vec<[f32; 3]>,
    turns: Vec<rerun::Quaternion>,
}

impl RobotColumns {
    /// Logs under `base`, static, what [`log_robot`] draws the same at
    /// every posture (no part highlighted): the boxes' colours, fill and
    /// labels, the actuators' radius and labels, the hip axes' colours and
    /// labels.
    pub(crate) fn log_style(rec: &RecordingStream, base: &str) -> Result<()> {
        for part in Part::ALL {
            rec.log_static(format!("{base}/{}", part.name()), &part_style(part, false))?;
        }
        rec.log_static(format!("{base}/actuators"), &actuator_style())?;
        rec.log_static(format!("{base}/hip_axes"), &hip_axes_style())?;
        Ok(())
    }

    /// Adds posture `q`'s row.
    pub(crate) fn push(&mut self, robot: &Robot, q: &Posture) {
        let boxes = RobotBoxes::new(robot, q);
        for (column, part) in self.boxes.iter_mut().zip(Part::ALL) {
            let b = boxes.part(part);
            column.centres.push(vec3(&b.centre));
            column.halves.push(vec3(&b.half_extents));
            column.turns.push(quat(&b.quaternion()));
        }
        let (strips, colours) = actuator_lines(robot, q);
        self.strips.extend(strips);
        self.strip_colors.extend(colours);
        let (vectors, origins) = hip_axes(robot, q);
        self.axes.extend(vectors);
        self.axis_origins.extend(origins);
    }

    /// Sends the rows under `base` (as [`log_robot`]'s entities) at the
    /// times `index` gives, one per row.
    pub(crate) fn send(
        &self,
        rec: &RecordingStream,
        base: &str,
        index: &[TimeColumn],
    ) -> Result<()> {
        let path = |name: &str| format!("{base}/{name}");
        for (column, part) in self.boxes.iter().zip(Part::ALL) {
            let boxes = Boxes3D::update_fields()
                .with_centers(column.centres.iter().copied())
                .with_half_sizes(column.halves.iter().copied())
                .with_quaternions(column.turns.iter().copied());
            send_columns(
                rec,
                path(part.name()),
                index,
                boxes.columns_of_unit_batches(),
            )?;
        }
        // One row a posture: its eight actuators, its two hip axes.
        let rows = self.boxes[0].centres.len();
        let strips = LineStrips3D::update_fields()
            .with_strips(self.strips.iter().copied())
            .with_colors(self.strip_colors.iter().copied());
        let strips = strips.columns(std::iter::repeat_n(8, rows));
        send_columns(rec, path("actuators"), index, strips)?;
        let axes = Arrows3D::update_fields()
            .with_vectors(self.axes.iter().copied())
            .with_origins(self.axis_origins.iter().copied());
        let axes = axes.columns(std::iter::repeat_n(2, rows));
        send_columns(rec, path("hip_axes"), index, axes)?;
        Ok(())
    }
}
