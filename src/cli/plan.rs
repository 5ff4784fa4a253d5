//! `hyrecro plan`: the motion from the flags over the scene's `[plan]`, the
//! plan and its straight line, plan.json and the recording.

use anyhow::{Result, bail};
use hyrecro::Scene;
use hyrecro::logging::{self, Recorder, Run};
use hyrecro::planning::{self, PlanOptions, PlanReport, StraightLine};

use super::jobs::{compute_ws, default_rrd, prepare};
use super::plan_args::{checked_iterations, plan_request, write_plan_actuators};
use super::{Orientation, PlanArgs, parse_pose, rename_fields};

use hyrecro::files::{create_dir, write_atomically};

/// `hyrecro plan`: compute the slice or stack, plan, execute, write the
/// JSON and the recording.
pub fn run_plan(args: &PlanArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let (robot, options) = prepare(&args.slice, &scene)?;
    // Check where the outputs go before the work.
    create_dir(&output_dir(&args.out))?;
    args.table.checked(&robot)?;
    if let Some((from, to)) = off_slice_poses(&scene, args)? {
        return super::pose_plan::run_pose_plan(args, &scene, &robot, &from, &to);
    }
    let recorder = Recorder::new(&args.sink.sink(&format!("plan-{}", default_rrd(&scene))))?;
    let ws = compute_ws(&args.slice, &scene, &robot, &options)?;
    let Some(request) = plan_request(&scene, &ws, Some(args))? else {
        bail!("the scene has no [plan]: give --from X,Y[,Z][@γ] and --to X,Y[,Z][@γ]");
    };
    let mut plan_options = PlanOptions::default();
    plan_options.gamma_cost_per_deg = args.gamma_cost;
    plan_options.clearance_nodes = args.clearance;
    plan_options.max_replans = args.max_replans;
    plan_options.follower.seed = ws.seed;
    if let Some(n) = args.iterations {
        plan_options.joint_iterations = checked_iterations(n)?;
    }
    plan_options
        .validate()
        .map_err(|e| rename_fields(e, &[("gamma_cost_per_deg", "--gamma-cost")]))?;
    let (plan, straight) = planning::plan_and_straight_line(&robot, &ws, &request, &plan_options)?;
    let line = StraightLine::new(&straight, &ws);
    let said = line.description.clone();
    let report = PlanReport::new(&plan, Some(line)).with_robot(&robot, &plan, &ws.structure);
    write_plan_actuators(args, &robot, &plan)?;
    let text = report.to_json_text();
    write_atomically(&args.out, |out| writeln!(out, "{text}"))?;
    let run = Run {
        trajectory: Some(&straight),
        plan: Some(&plan),
        interior_points: args.sink.points,
        ..Run::new(&scene, &robot, &ws)
    };
    logging::log_run(&recorder.rec, &run)?;
    let saved = recorder.finish()?;
    if !args.slice.scene.quiet {
        println!("{}", ws.report(&scene.name));
        println!("straight line: {said}");
        println!("{}", plan.describe());
        println!("wrote {}", args.out.display());
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// The directory a file goes to.
fn output_dir(path: &std::path::Path) -> std::path::PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => ".".into(),
    }
}

/// The poses of `--from` and `--to` when either has a rotation that the
/// scene's slice (or a layer of its stack) does not hold, or a position
/// off it: those are planned in the joint space. A pose without a rotation
/// takes the slice's orientation R_0.
fn off_slice_poses(
    scene: &Scene,
    args: &PlanArgs,
) -> Result<Option<(hyrecro::Pose, hyrecro::Pose)>> {
    let (Some(f), Some(t)) = (&args.from, &args.to) else {
        return Ok(None);
    };
    let slice = &scene.slice;
    let z = slice.grid.axes[2].min;
    let (from, to) = (parse_pose(f, "--from", z)?, parse_pose(t, "--to", z)?);
    let rotated = |p: &super::PoseArg| matches!(p.orientation, Some(Orientation::Rotation(_)));
    if !rotated(&from) && !rotated(&to) {
        return Ok(None);
    }
    let pose = |p: &super::PoseArg| {
        let r = match p.orientation {
            Some(Orientation::Rotation(r)) => r,
            Some(Orientation::Gamma(g)) => slice.rotation_at(g),
            None => slice.rotation,
        };
        hyrecro::Pose::from_parts(p.position.into(), r)
    };
    let (a, b) = (pose(&from), pose(&to));
    let held = |p: &hyrecro::Pose| {
        planning::target_on(slice, &p.translation.vector, &p.rotation).is_some()
    };
    Ok((!held(&a) || !held(&b)).then_some((a, b)))
}
