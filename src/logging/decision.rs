//! The IK solutions of one pose (`hyrecro node`): per branch its decision
//! space as a cloud, one entity per constraint that fails first, R_σ in the
//! branch's colour; and on the timeline `solution` a spread of feasible
//! postures.
//!
//! Coordinates of the cloud: x = φ1B (deg), z = αB (deg, case 2; 0 in case
//! 1), y = ψB mapped linearly from the range of any leg length onto
//! [−180, 180] so that the three axes span alike; the axes carry ticks
//! labelled in degrees and cm. Entities: `decision/<k>/<branch>/<constraint>`,
//! `decision/<k>/<branch>/axes`, `decision/<k>/<branch>/current`, and the
//! robot at `world/solution/<k>/<branch>/robot`.

use rerun::{
    AnnotationContext, Color, LineStrips3D, Points3D, RecordingStream, Scalars, TextLog,
    TextLogLevel,
};

use super::blueprint::Eye;
use super::error::Result;
use super::{branch_color, log_robot, shade};
use crate::Interval;
use crate::decision::{Constraint, DecisionSpace, PoseSolutions};
use crate::kinematics::Decision;
use crate::robot::Robot;

/// The colour of a constraint's points (R_σ: the branch's colour).
fn constraint_color(c: &Constraint, branch: [u8; 3]) -> [u8; 3] {
    match c {
        Constraint::Feasible => branch,
        Constraint::LegBAngles => [70, 70, 70],
        Constraint::LegBLength => [120, 120, 160],
        Constraint::HipReach => [90, 160, 160],
        Constraint::LegAAngles => [200, 130, 60],
        Constraint::LegALength => [170, 110, 190],
        Constraint::Collision(_) => [230, 40, 40],
        Constraint::Beam(..) => [130, 90, 40],
        _ => [90, 90, 90],
    }
}

/// ψB (cm) in the cloud's y coordinate.
fn psi_y(psi: f64, range: &Interval) -> f64 {
    -180.0 + 360.0 * (psi - range.lo) / range.width()
}

/// A decision point in the cloud's coordinates.
fn point(dv: &Decision, space: &DecisionSpace) -> [f32; 3] {
    let z = if space.parallel {
        crate::kinematics::wrap_angle(dv.alpha_b).to_degrees()
    } else {
        0.0
    };
    [
        crate::kinematics::wrap_angle(dv.phi1_b).to_degrees() as f32,
        psi_y(dv.psi_b, &space.psi_range) as f32,
        z as f32,
    ]
}

/// The origin of the view of space `s` of pose `k`.
pub(crate) fn origin(k: usize, space: &DecisionSpace) -> String {
    format!("decision/{k}/{}", space.branch.path())
}

/// The camera of a decision view: oblique onto the cloud's cube.
pub(crate) fn eye(parallel: bool) -> Eye {
    // In case 2 leg B's angle box is the slab |φ1B| ≤ φ_max, |αB − φ1B| ≤
    // φ_max: look at it face-on (along x − z), a little from above.
    let position = if parallel {
        [430.0, 260.0, -430.0]
    } else {
        [0.0, 0.0, 620.0]
    };
    Eye {
        position,
        target: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
    }
}

/// Axis lines with ticks: φ1B, αB in degrees, ψB in cm.
fn log_axes(rec: &RecordingStream, base: &str, space: &DecisionSpace) -> Result<()> {
    let r = &space.psi_range;
    let mut lines: Vec<Vec<[f32; 3]>> = vec![
        vec![[-180.0, -200.0, -180.0], [180.0, -200.0, -180.0]],
        vec![[-200.0, -180.0, -180.0], [-200.0, 180.0, -180.0]],
    ];
    let mut labels: Vec<([f32; 3], String)> = vec![
        ([0.0, -240.0, -180.0], "φ1B (deg)".into()),
        ([-290.0, 0.0, -180.0], "ψB (cm)".into()),
    ];
    for deg in [-180.0f32, -90.0, 0.0, 90.0, 180.0] {
        lines.push(vec![[deg, -200.0, -180.0], [deg, -210.0, -180.0]]);
        labels.push(([deg, -222.0, -180.0], format!("{deg:.0}")));
    }
    let levels = 4;
    for k in 0..=levels {
        let psi = r.lo + r.width() * f64::from(k) / f64::from(levels);
        let y = psi_y(psi, r) as f32;
        lines.push(vec![[-200.0, y, -180.0], [-210.0, y, -180.0]]);
        labels.push(([-240.0, y, -180.0], format!("{psi:.1}")));
    }
    if space.parallel {
        lines.push(vec![[-200.0, -200.0, -180.0], [-200.0, -200.0, 180.0]]);
        labels.push(([-200.0, -240.0, 0.0], "αB (deg)".into()));
        for deg in [-180.0f32, -90.0, 0.0, 90.0, 180.0] {
            labels.push(([-200.0, -215.0, deg], format!("{deg:.0}")));
        }
    }
    let grey = Color::from_rgb(170, 170, 170);
    rec.log_static(
        format!("{base}/axes"),
        &LineStrips3D::new(lines)
            .with_colors([grey])
            .with_radii([0.8]),
    )?;
    rec.log_static(
        format!("{base}/axes/labels"),
        &Points3D::new(labels.iter().map(|l| l.0))
            .with_labels(labels.iter().map(|l| l.1.clone()))
            .with_colors([grey])
            .with_radii([0.0]),
    )?;
    Ok(())
}

/// One decision space of pose `k` (static): its points by the first
/// constraint they fail (one class each, feasible ones larger) and its axes.
fn log_space(
    rec: &RecordingStream,
    pose: &PoseSolutions,
    k: usize,
    space: &crate::decision::DecisionSpace,
) -> Result<()> {
    let base = origin(k, space);
    let color = branch_color(space.branch);
    let mut classes: Vec<Constraint> = space.points.iter().map(|p| p.1).collect();
    classes.sort_unstable();
    classes.dedup();
    rec.log_static(
        base.as_str(),
        &AnnotationContext::new(
            classes
                .iter()
                .enumerate()
                .map(|(id, c)| {
                    let [r, g, b] = constraint_color(c, color);
                    (
                        id as u16,
                        c.label(&pose.structure),
                        Color::from_rgb(r, g, b).0,
                    )
                })
                .collect::<Vec<_>>()
                .iter()
                .map(|(id, label, c)| (*id, label.as_str(), *c)),
        ),
    )?;
    let spacing = 360.0 / ((space.points.len() as f64).cbrt().max(2.0)) as f32;
    for (id, c) in classes.iter().enumerate() {
        let pts: Vec<[f32; 3]> = space
            .points
            .iter()
            .filter(|p| p.1 == *c)
            .map(|p| point(&p.0, space))
            .collect();
        let radius = if *c == Constraint::Feasible {
            0.45
        } else {
            0.18
        } * spacing;
        rec.log_static(
            format!("{base}/{}", c.path()),
            &Points3D::new(pts)
                .with_class_ids([id as u16])
                .with_radii([radius]),
        )?;
    }
    log_axes(rec, &base, space)?;
    Ok(())
}

/// Logs the decision spaces and solutions of the poses `poses`.
pub(crate) fn log_decisions(
    rec: &RecordingStream,
    robot: &Robot,
    poses: &[PoseSolutions],
) -> Result<()> {
    let mut step = 0i64;
    for (k, pose) in poses.iter().enumerate() {
        for space in &pose.spaces {
            log_space(rec, pose, k, space)?;
        }
        for s in &pose.solutions {
            rec.set_time_sequence("solution", step);
            step += 1;
            let space = &pose.spaces[s.space];
            log_robot(
                rec,
                &format!("world/solution/{k}/{}/robot", space.branch.path()),
                robot,
                &s.posture,
                &[],
            )?;
            rec.log(
                format!("{}/current", origin(k, space)),
                &Points3D::new([point(&s.decision, space)])
                    .with_colors([shade([255, 255, 255], 1.0)])
                    .with_radii([6.0])
                    .with_labels(["this posture"]),
            )?;
            rec.log(
                "plots/solution_separation",
                &Scalars::single(s.min_separation),
            )?;
            let text = format!(
                "{} on {}: φ1B = {:.1}°, αB = {:.1}°, ψB = {:.2} cm, smallest separation {:.2} cm",
                pose.title,
                space.branch.label(),
                s.decision.phi1_b.to_degrees(),
                s.posture.decision().alpha_b.to_degrees(),
                s.decision.psi_b,
                s.min_separation
            );
            rec.log("events", &TextLog::new(text).with_level(TextLogLevel::INFO))?;
        }
    }
    rec.reset_time();
    Ok(())
}
