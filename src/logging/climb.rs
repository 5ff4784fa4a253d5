//! A climb (timeline `climb`): the structure, the robot at every motion
//! sample of every step in world coordinates (its frame {A} is the fixed
//! foot's, a transform at each step's first sample), the fixed foot marked,
//! the stances as markers, each stance's tested footholds coloured by their
//! answer, foot traces, the actuator lengths and the separation (sent as
//! columns, a step at a time).

use std::collections::HashMap;
use std::collections::hash_map::Entry;

use rerun::{
    Color, LineStrips3D, Points3D, RecordingStream, Scalars, TextLog, TextLogLevel, TimeColumn,
    Transform3D,
};

use super::blueprint::{self, Eye, Node, TimeSettings, View, ViewKind};
use super::error::Result;
use super::follow::{FOLLOW_CAMERA, log_follow_camera, step_cameras};
use super::plan::plot_values;
use super::pose_plan::around;
use super::workspace::log_scene;
use super::{RobotColumns, quat, send_columns, vec3};
use crate::climbing::{Climb, ClimbOutcome, ClimbStep, ClimbStructure, Reach, world_pose};
use crate::kinematics::ACTUATOR_NAMES;
use crate::planning::PlanStep;
use crate::robot::Robot;

/// A camera on the structure: obliquely from the front, far enough to see
/// every beam.
fn eye(s: &ClimbStructure) -> Eye {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for b in &s.beams {
        // The beam's axis-aligned extent: Σ_j |R_kj|·size_j / 2 along k.
        let r = b.rotation.matrix().abs() * (b.size * 0.5);
        for k in 0..3 {
            lo[k] = lo[k].min(b.centre[k] - r[k]);
            hi[k] = hi[k].max(b.centre[k] + r[k]);
        }
    }
    let target = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(80.0, f64::max);
    Eye {
        position: [
            target[0] + 0.5 * span,
            target[1] + 0.5 * span,
            target[2] + 1.2 * span,
        ]
        .map(|v| v as f32),
        target: target.map(|v| v as f32),
        up: [0.0, 1.0, 0.0],
    }
}

fn layout(s: &ClimbStructure) -> Node {
    // The overview: the whole structure, the robot marked, no labels (they
    // would pile up at this scale).
    let far = vec!["+ $origin/**".to_string(), format!("- /{LABELS}")];
    let overview = View::new(ViewKind::Spatial3D, "Overview", "/world", &far).with_eye(eye(s));
    // The tracked camera must be among the view's entities.
    let near = vec!["+ $origin/**".to_string(), format!("- /{MARKER}")];
    let follow = View::new(ViewKind::Spatial3D, "Following the robot", "/world", &near)
        .tracking(&format!("/{FOLLOW_CAMERA}"));
    around(Node::Row(
        vec![Node::View(follow), Node::View(overview)],
        vec![1.6, 1.0],
    ))
}

/// Where the overview marks the robot (a large dot at the hip).
const MARKER: &str = "world/climb/marker";

/// The robot's entity: its frame {A} is the fixed foot's, a transform
/// logged at each step's first sample.
const ROBOT: &str = "world/climb/robot";

/// The names of the beams the climb stands on (the follow view only).
const LABELS: &str = "world/climb/labels";

/// The names of the beams the climb stands on, at the footholds it uses
/// (static): labels only where they help, not on every beam.
fn log_labels(
    rec: &RecordingStream,
    robot: &Robot,
    s: &ClimbStructure,
    climb: &Climb,
) -> Result<()> {
    let mut points: Vec<[f32; 3]> = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    for h in s.start.iter().chain(climb.steps.iter().map(|st| &st.to)) {
        let name = &s.beams[h.beam].name;
        if !labels.contains(name) {
            labels.push(name.clone());
            points.push(vec3(&h.pose(robot, &s.beams).translation.vector));
        }
    }
    rec.log_static(
        LABELS,
        &Points3D::new(points)
            .with_labels(labels)
            .with_radii([0.5])
            .with_colors([Color::from_rgb(230, 230, 230)]),
    )?;
    Ok(())
}

/// The recording's summary document.
fn summary(s: &ClimbStructure, climb: &Climb) -> String {
    format!(
        "# {} — a climb\n\n{}\n\n{}\n\nThe robot moves on timeline `climb` (every motion sample of every step, in the world); the fixed foot is marked white, the stances are the yellow markers, the moving foot's trace is drawn per step. At each step, the footholds the search tested from the fixed foot: green reachable, orange rejected by the sampled test, red proved unreachable by the certified method.\n",
        s.name,
        s.description,
        climb.describe(s)
    )
}

/// The colour of a candidate foothold: green reachable, orange rejected by
/// the test, red proved unreachable.
fn reach_colour(r: Reach) -> Color {
    match r {
        Reach::Reachable => Color::from_rgb(60, 200, 90),
        Reach::Unreachable => Color::from_rgb(255, 150, 40),
        Reach::Proved => Color::from_rgb(220, 40, 40),
    }
}

/// The candidates of a step's stance at their footholds' points (the foot
/// frame's origin); footholds at one point with other yaws show the best
/// of their answers (reachable, then rejected, then proved).
fn log_candidates(
    rec: &RecordingStream,
    robot: &Robot,
    s: &ClimbStructure,
    step: &ClimbStep,
) -> Result<()> {
    let rank = |r: Reach| match r {
        Reach::Reachable => 0,
        Reach::Unreachable => 1,
        Reach::Proved => 2,
    };
    // Points in the order first met, each with the best answer there.
    let mut best: Vec<([f32; 3], Reach)> = Vec::new();
    let mut at: HashMap<[u32; 3], usize> = HashMap::new();
    for (h, r) in &step.candidates {
        let p = vec3(&h.pose(robot, &s.beams).translation.vector);
        // (+ 0.0: −0 and 0 are one point, as `==` has them.)
        match at.entry(p.map(|x| (x + 0.0).to_bits())) {
            Entry::Occupied(e) => {
                let e = &mut best[*e.get()];
                if rank(*r) < rank(e.1) {
                    e.1 = *r;
                }
            }
            Entry::Vacant(v) => {
                v.insert(best.len());
                best.push((p, *r));
            }
        }
    }
    rec.log(
        "world/climb/candidates",
        &Points3D::new(best.iter().map(|e| e.0))
            .with_colors(best.iter().map(|e| reach_colour(e.1)))
            .with_radii([1.4]),
    )?;
    Ok(())
}

/// Logs `climb` of `s` (see the module docs); the time panel opens on
/// `climb`.
pub fn log_climb(
    rec: &RecordingStream,
    robot: &Robot,
    s: &ClimbStructure,
    climb: &Climb,
) -> Result<()> {
    let time = TimeSettings {
        timeline: (!climb.steps.is_empty()).then(|| "climb".to_string()),
        follow: false,
    };
    blueprint::send(rec, &layout(s), &time)?;
    log_scene(rec, &s.beams, &summary(s, climb), false)?;
    log_follow_camera(rec)?;
    log_labels(rec, robot, s, climb)?;
    log_stances_and_traces(rec, robot, s, climb)?;
    // What the steps' columns do not carry: colours, radii, labels.
    RobotColumns::log_style(rec, ROBOT)?;
    rec.log_static(
        MARKER,
        &Points3D::update_fields()
            .with_colors([Color::from_rgb(255, 60, 200)])
            .with_radii([6.0]),
    )?;
    let mut t = 0i64;
    for (k, st) in climb.steps.iter().enumerate() {
        rec.set_time_sequence("climb", t);
        rec.set_time_sequence("step", k as i64);
        rec.log(
            "events",
            &TextLog::new(format!(
                "step {}: foot {:?} from {} to {}",
                k + 1,
                st.moving,
                st.from.label(&s.beams),
                st.to.label(&s.beams)
            ))
            .with_level(TextLogLevel::INFO),
        )?;
        log_candidates(rec, robot, s, st)?;
        t = log_step_motion(rec, robot, s, st, k, t)?;
    }
    rec.set_time_sequence("climb", (t - 1).max(0));
    rec.set_time_sequence("step", climb.steps.len().saturating_sub(1) as i64);
    let level = match climb.outcome {
        ClimbOutcome::Found => TextLogLevel::INFO,
        _ => TextLogLevel::WARN,
    };
    rec.log("events", &TextLog::new(climb.describe(s)).with_level(level))?;
    rec.reset_time();
    Ok(())
}

/// The stances (both feet's footholds after every step) and the moving
/// foot's traces, static.
fn log_stances_and_traces(
    rec: &RecordingStream,
    robot: &Robot,
    s: &ClimbStructure,
    climb: &Climb,
) -> Result<()> {
    // The stances: both feet's footholds after every step.
    let mut stance_points = vec![vec3(&s.start[0].pose(robot, &s.beams).translation.vector)];
    stance_points.push(vec3(&s.start[1].pose(robot, &s.beams).translation.vector));
    for st in &climb.steps {
        stance_points.push(vec3(&st.to.pose(robot, &s.beams).translation.vector));
    }
    rec.log_static(
        "world/climb/stances",
        &Points3D::new(stance_points)
            .with_colors([Color::from_rgb(255, 210, 60)])
            .with_radii([1.5]),
    )?;
    let traces: Vec<Vec<[f32; 3]>> = climb
        .steps
        .iter()
        .map(|st| {
            st.motion
                .steps
                .iter()
                .map(|m| {
                    vec3(
                        &world_pose(robot, &st.fixed_pose, &m.posture)
                            .translation
                            .vector,
                    )
                })
                .collect()
        })
        .collect();
    rec.log_static(
        "world/climb/traces",
        &LineStrips3D::new(traces)
            .with_colors([Color::from_rgb(255, 80, 220)])
            .with_radii([0.4]),
    )?;
    Ok(())
}

/// Step `k`'s samples from `climb` time `t` on: the follow camera, the
/// hip marker, the robot on its fixed foot, the plots; the time after.
/// What holds for the whole step (the robot's frame, the fixed foot) is
/// logged once at its first sample, the plots as columns.
fn log_step_motion(
    rec: &RecordingStream,
    robot: &Robot,
    s: &ClimbStructure,
    st: &ClimbStep,
    k: usize,
    mut t: i64,
) -> Result<i64> {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&st.fixed_pose.rotation);
    let p = st.fixed_pose.translation.vector;
    rec.set_time_sequence("climb", t);
    rec.set_time_sequence("step", k as i64);
    rec.log(
        ROBOT,
        &Transform3D::from_translation_rotation(vec3(&p), quat(&q)),
    )?;
    rec.log(
        "world/climb/fixed_foot",
        &Points3D::new([vec3(&p)])
            .with_colors([Color::from_rgb(255, 255, 255)])
            .with_radii([1.2]),
    )?;
    let (look, cameras) = step_cameras(robot, s, st);
    let mut plots = StepPlots::default();
    let mut poses = RobotColumns::default();
    let (mut eyes, mut hips) = (Vec::new(), Vec::new());
    for (m, (eye, hip)) in st.motion.steps.iter().zip(&cameras) {
        eyes.push(vec3(eye));
        hips.push(vec3(hip));
        poses.push(robot, &m.posture);
        plots.push(robot, m, t);
        t += 1;
    }
    let index = plots.index(k);
    let turn = quat(&nalgebra::UnitQuaternion::from_matrix(&look));
    let camera = Transform3D::update_fields()
        .with_many_quaternion(std::iter::repeat_n(turn, eyes.len()))
        .with_many_translation(eyes);
    send_columns(
        rec,
        FOLLOW_CAMERA.into(),
        &index,
        camera.columns_of_unit_batches(),
    )?;
    let marker = Points3D::update_fields().with_positions(hips);
    send_columns(rec, MARKER.into(), &index, marker.columns_of_unit_batches())?;
    poses.send(rec, ROBOT, &index)?;
    plots.send(rec, &index)?;
    Ok(t)
}

/// A step's plots (`plots/actuators/…`, `plots/separation`: the values
/// `plan.rs`'s `log_posture_plots` logs sample by sample), kept
/// to be sent as columns on `climb` and `step`.
#[derive(Default)]
struct StepPlots {
    times: Vec<i64>,
    lengths: [Vec<f64>; 8],
    separation: Vec<f64>,
}

impl StepPlots {
    fn push(&mut self, robot: &Robot, m: &PlanStep, t: i64) {
        let (lengths, separation) = plot_values(robot, m);
        self.times.push(t);
        for (column, length) in self.lengths.iter_mut().zip(lengths) {
            column.push(length);
        }
        self.separation.push(separation);
    }

    /// The rows' times on `climb` and `step` (step `k`).
    fn index(&self, k: usize) -> Vec<TimeColumn> {
        vec![
            TimeColumn::new_sequence("climb", self.times.iter().copied()),
            TimeColumn::new_sequence("step", self.times.iter().map(|_| k as i64)),
        ]
    }

    fn send(&self, rec: &RecordingStream, index: &[TimeColumn]) -> Result<()> {
        let column =
            |values: &[f64]| Scalars::new(values.iter().copied()).columns_of_unit_batches();
        for (name, values) in ACTUATOR_NAMES.iter().zip(&self.lengths) {
            send_columns(
                rec,
                format!("plots/actuators/{name}"),
                index,
                column(values),
            )?;
        }
        send_columns(
            rec,
            "plots/separation".into(),
            index,
            column(&self.separation),
        )
    }
}
