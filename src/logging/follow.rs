//! The camera that follows a climbing robot (`docs/viewer.md`, "Climbs"):
//! a pinhole camera logged at every motion sample, looking at the hip from
//! a distance that frames the robot and the step's next foothold, which a
//! 3D view tracks (`EyeControls3D::tracking_entity`: a tracked camera takes
//! over the view's eye). Its direction is fixed for a step (no jitter while
//! the robot moves), off the fixed foot's face and to the side of the step.

use nalgebra::{Matrix3, Vector3};
use rerun::{Pinhole, RecordingStream};

use super::error::Result;
use crate::climbing::{ClimbStep, ClimbStructure};
use crate::collision::{Part, RobotBoxes};
use crate::kinematics::Posture;
use crate::robot::Robot;

/// The follow camera's entity.
pub const FOLLOW_CAMERA: &str = "world/climb/follow";

/// Vertical field of view of the follow camera (degrees).
pub const FOLLOW_FOV_DEG: f64 = 72.0;

/// The camera's image (pixels): its aspect ratio.
const RESOLUTION: [f32; 2] = [1600.0, 1000.0];

/// Nearest and farthest the camera stands from the hip (cm).
const DISTANCE: [f64; 2] = [90.0, 295.0];

/// How far (cm) around the hip the view keeps room for the robot: most of
/// a leg (h + 2·L1, less the hip's half link).
fn robot_radius(robot: &Robot) -> f64 {
    0.8 * (robot.geometry.h + 2.0 * robot.l_max())
}

/// The hip's centre in the world at posture `q` of `step`.
fn hip_in_world(robot: &Robot, step: &ClimbStep, q: &Posture) -> Vector3<f64> {
    let hip = RobotBoxes::new(robot, q).part(Part::Hip).centre;
    step.fixed_pose.transform_point(&hip.into()).coords
}

/// The camera of a step: the unit direction from the hip to the eye and the
/// distance, so that the robot (its radius around the hip) and the step's
/// next foothold fit in the field of view at every sample, with a margin.
/// Among a few directions off the fixed foot's face (to either side of the
/// step, from behind it) the one needing the shortest distance: from
/// behind, a far foothold lies ahead along the line of sight and the
/// camera can stay close.
fn step_view(
    robot: &Robot,
    s: &ClimbStructure,
    step: &ClimbStep,
    hips: &[Vector3<f64>],
) -> (Vector3<f64>, f64) {
    let normal: Vector3<f64> = step.fixed_pose.rotation.matrix().column(1).into();
    let to = step.to.pose(robot, &s.beams).translation.vector;
    let along = to - step.fixed_pose.translation.vector;
    let mut side = normal.cross(&along);
    for fallback in [Vector3::x(), Vector3::z()] {
        if side.norm() > 1e-6 {
            break;
        }
        side = normal.cross(&fallback);
    }
    let side = side.normalize();
    // In the face's plane, opposite the step: from behind the robot the
    // next foothold lies ahead along the line of sight.
    let back = normal.cross(&side);
    let tan_v = 0.9 * (0.5 * FOLLOW_FOV_DEG).to_radians().tan();
    let tan_h = tan_v * f64::from(RESOLUTION[0] / RESOLUTION[1]);
    let radius = robot_radius(robot);
    let needed = |dir: &Vector3<f64>| -> f64 {
        let r = look(&(-dir));
        let (right, down) = (r.column(0), r.column(1));
        let mut d_min = radius / tan_v;
        for hip in hips {
            let d = to - hip;
            let toward = d.dot(dir);
            let need = toward + (d.dot(&down).abs() / tan_v).max(d.dot(&right).abs() / tan_h);
            d_min = d_min.max(need);
        }
        d_min
    };
    let mut best = (normal, f64::INFINITY);
    for (a, b, c) in [
        (0.55, 0.85, 0.0),
        (0.55, -0.85, 0.0),
        (0.6, 0.5, 0.6),
        (0.6, -0.5, 0.6),
        (0.7, 0.0, 0.7),
        (0.5, 0.0, 0.85),
        (1.0, 0.0, 0.0),
    ] {
        let dir: Vector3<f64> = (normal * a + side * b + back * c).normalize();
        let d = needed(&dir);
        if d < best.1 {
            best = (dir, d);
        }
    }
    (best.0, best.1.clamp(DISTANCE[0], DISTANCE[1]))
}

/// The camera's rotation (columns: right, down, forward, as RDF) looking
/// along `forward` with the world's +y up (or the structure's z when
/// looking along y).
fn look(forward: &Vector3<f64>) -> Matrix3<f64> {
    let mut up = Vector3::y();
    if forward.cross(&up).norm() < 1e-3 {
        up = Vector3::z();
    }
    let up = (up - forward * forward.dot(&up)).normalize();
    let down = -up;
    let right = down.cross(forward);
    Matrix3::from_columns(&[right, down, *forward])
}

/// Logs the pinhole of the follow camera (static): its field of view and a
/// small frustum in the overview.
pub fn log_follow_camera(rec: &RecordingStream) -> Result<()> {
    let fov = FOLLOW_FOV_DEG.to_radians() as f32;
    let focal = 0.5 * RESOLUTION[1] / (0.5 * fov).tan();
    rec.log_static(
        FOLLOW_CAMERA,
        &Pinhole::from_focal_length_and_resolution([focal, focal], RESOLUTION)
            .with_camera_xyz(rerun::components::ViewCoordinates::RDF)
            .with_image_plane_distance(1.0)
            // No frustum: the overview marks the robot with a dot instead.
            .with_color(rerun::Color::from_unmultiplied_rgba(0, 0, 0, 0))
            .with_line_width(0.0),
    )?;
    Ok(())
}

/// The follow camera's eye at a sample and the hip it looks at (world
/// frame, cm).
type EyeOnHip = (Vector3<f64>, Vector3<f64>);

/// The follow camera over `step`, world frame: its rotation (one for the
/// whole step: it keeps its direction and moves with the hip) and at every
/// sample (eye, the hip it looks at).
pub fn step_cameras(
    robot: &Robot,
    s: &ClimbStructure,
    step: &ClimbStep,
) -> (Matrix3<f64>, Vec<EyeOnHip>) {
    let hips: Vec<Vector3<f64>> = step
        .motion
        .steps
        .iter()
        .map(|m| hip_in_world(robot, step, &m.posture))
        .collect();
    let (direction, distance) = step_view(robot, s, step, &hips);
    let eyes = hips
        .into_iter()
        .map(|hip| (hip + direction * distance, hip))
        .collect();
    (look(&(-direction)), eyes)
}
