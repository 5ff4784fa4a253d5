//! `hyrecro plan` between two poses that no layer of the slice holds: the
//! joint-space planner of one stance (`planning::plan_poses`), plan.json
//! and a recording of its own; no workspace is computed.

use anyhow::Result;
use hyrecro::collision::Obb;
use hyrecro::files::write_atomically;
use hyrecro::logging::{self, Recorder};
use hyrecro::planning::{self, PlanReport, PosePlanOptions};
use hyrecro::structure::Structure;
use hyrecro::{Pose, Robot, Scene};
use nalgebra::{Matrix3, Vector3};

use super::jobs::default_rrd;
use super::plan_args::checked_iterations;
use super::{PlanArgs, rename_fields};

/// Plans from `from` to `to`, writes plan.json and the recording.
pub(super) fn run_pose_plan(
    args: &PlanArgs,
    scene: &Scene,
    robot: &Robot,
    from: &Pose,
    to: &Pose,
) -> Result<()> {
    let foot_a = Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity());
    let structure = Structure::new(&scene.slice.beams, &foot_a)?
        .with_support(hyrecro::workspace::support_of(robot, &scene.slice)?);
    let mut options = PosePlanOptions::default();
    options.joint.seed = args.slice.engine.seed.or(scene.search.seed).unwrap_or(1);
    if let Some(n) = args.iterations {
        options.joint.budget.max_iterations = checked_iterations(n)?;
    }
    options.approach_cm = args.approach;
    let names = [
        ("from", "--from"),
        ("to", "--to"),
        ("approach_cm", "--approach"),
    ];
    let planned = planning::plan_poses(robot, &structure, from, to, &options)
        .map_err(|e| rename_fields(e, &names))?;
    let plan = &planned.plan;
    let recorder = Recorder::new(&args.sink.sink(&format!("plan-{}", default_rrd(scene))))?;
    let report = PlanReport::new(plan, None).with_robot(robot, plan, &structure);
    super::plan_args::write_plan_actuators(args, robot, plan)?;
    let text = report.to_json_text();
    write_atomically(&args.out, |out| writeln!(out, "{text}"))?;
    let summary = summary(scene, from, to, &planned);
    logging::log_pose_plan(&recorder.rec, &scene.slice.beams, robot, plan, &summary)?;
    let saved = recorder.finish()?;
    if !args.slice.scene.quiet {
        println!("{}", summary_line(&planned));
        println!("wrote {}", args.out.display());
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// The plan and its search in one line.
fn summary_line(planned: &planning::PosePlan) -> String {
    let mut line = planned.plan.describe();
    if let Some(s) = &planned.search {
        line += &format!(
            " (joint-space search: {} iterations, {:.3} s)",
            s.stats.iterations,
            s.total_time.as_secs_f64()
        );
    }
    line
}

/// The recording's summary document.
fn summary(scene: &Scene, from: &Pose, to: &Pose, planned: &planning::PosePlan) -> String {
    let pose = |p: &Pose| {
        let t = p.translation.vector;
        let (r, pi, y) = p.rotation.euler_angles();
        format!(
            "({:.1}, {:.1}, {:.1}) cm, roll/pitch/yaw ({:.1}°, {:.1}°, {:.1}°)",
            t.x,
            t.y,
            t.z,
            r.to_degrees(),
            pi.to_degrees(),
            y.to_degrees()
        )
    };
    format!(
        "# {} — a plan between two poses\n\nFoot B from {} to {}, foot A fixed, planned in the joint space (RRT-Connect over the eight posture coordinates, every joint within the continuity bound; approach and retreat along a beam face's normal where foot B stands flush on one).\n\n{}\n\nThe route: foot B's trace in 3D (`world/plan/route`), the joint-space segments in magenta (`world/plan/joint`); the robot moves on timeline `step`.\n",
        scene.name,
        pose(from),
        pose(to),
        summary_line(planned)
    )
}
