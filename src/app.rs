//! The jobs behind the CLI: the main job (workspace + trajectory + barrier
//! inspection to Rerun) and `trajectory`.

use anyhow::{Result, bail};

use crate::cli::{MainArgs, SinkArgs, SliceArgs, TrajectoryArgs, parse_point};
use crate::inspect::{inspect_nodes, pick_barrier_nodes};
use crate::kinematics::Branch;
use crate::logging::{self, Recorder, Sink};
use crate::robot::Robot;
use crate::trajectory::{self, Outcome, Trajectory, TrajectoryOptions};
use crate::workspace::scene::Scene;
use crate::workspace::{self, Workspace};

/// A one-paragraph report of a computed workspace, for the terminal.
pub fn workspace_report(ws: &Workspace, scene: &str) -> String {
    let dims: Vec<String> = ws
        .slice
        .grid
        .dims()
        .iter()
        .filter(|&&n| n > 1)
        .map(|n| n.to_string())
        .collect();
    let mut s = format!(
        "{scene}: {} grid, case {}, method {}, {:.2} s\n",
        dims.join("×"),
        if ws.parallel { 2 } else { 1 },
        ws.method.name(),
        ws.elapsed.as_secs_f64()
    );
    for b in &ws.branches {
        s += &format!(
            "  {:<22} reachable {:>6}  boundary {:>5}  barrier {:>5}  components {:?}\n",
            b.branch.label(),
            b.reachable.count(),
            b.boundary.count(),
            b.barrier.count(),
            &b.component_sizes[..b.component_sizes.len().min(6)]
        );
    }
    s.trim_end().to_string()
}

fn sink(args: &SinkArgs, default_save: &str) -> Sink {
    if args.spawn {
        Sink::Spawn
    } else if let Some(url) = &args.connect {
        Sink::Connect(url.clone())
    } else {
        Sink::Save(args.save.clone().unwrap_or_else(|| default_save.into()))
    }
}

fn default_rrd(scene: &Scene) -> String {
    format!(
        "{}.rrd",
        scene
            .name
            .to_lowercase()
            .replace(|c: char| !c.is_ascii_alphanumeric(), "")
    )
}

fn summary_markdown(
    ws: &Workspace,
    scene: &Scene,
    robot: &Robot,
    traj: Option<&Trajectory>,
) -> String {
    let mut s = format!(
        "# {}\n\n{}\n\nRobot: {}\n\n",
        scene.name, scene.description, robot.name
    );
    s += &format!("```\n{}\n```\n\n", workspace_report(ws, &scene.name));
    s += "Colours: blue σ2=+1 (case 2) or (σ1,σ2)=(1,1); red σ2=−1 or (1,−1); green (−1,1); orange (−1,−1). \
          Darker: boundary. **Yellow: internal barrier.** Robot: leg A teal, leg B purple, colliding boxes red.\n\n";
    if let Some(t) = traj {
        s += &format!(
            "Trajectory on {}: {} steps, ",
            t.branch.label(),
            t.steps.len()
        );
        s += &match &t.outcome {
            Outcome::Reached => "goal reached.".to_string(),
            Outcome::Blocked { step, reason, .. } => format!("blocked at step {step}: {reason}."),
            Outcome::NoStart { reason } => format!("no start: {reason}."),
        };
    }
    s
}

struct TrajectoryRequest {
    waypoints: Vec<nalgebra::Vector3<f64>>,
    branch: Branch,
    step: f64,
}

fn trajectory_request(
    scene: &Scene,
    ws: &Workspace,
    from: Option<&str>,
    to: Option<&str>,
    sigma1: Option<i8>,
    sigma2: Option<i8>,
    step: Option<f64>,
) -> Result<Option<TrajectoryRequest>> {
    let z = ws.slice.grid.axes[2].min;
    let spec = scene.trajectory.as_ref();
    let waypoints = match (from, to) {
        (Some(f), Some(t)) => vec![parse_point(f, "--from", z)?, parse_point(t, "--to", z)?],
        (None, None) => match spec {
            Some(s) => s.waypoints.clone(),
            None => return Ok(None),
        },
        _ => bail!("give both --from and --to (or neither, for the scene's trajectory)"),
    };
    let sigma2 = sigma2.or(spec.map(|s| s.sigma2)).unwrap_or(1);
    let sigma1 = if ws.parallel {
        0
    } else {
        sigma1
            .or(spec.map(|s| s.sigma1))
            .filter(|s| *s != 0)
            .unwrap_or(1)
    };
    for (name, v) in [("--sigma1", sigma1), ("--sigma2", sigma2)] {
        if !(v == 1 || v == -1 || (name == "--sigma1" && v == 0 && ws.parallel)) {
            bail!("invalid {name} {v}: must be 1 or -1");
        }
    }
    let step = step.or(spec.map(|s| s.step)).unwrap_or(0.5);
    if !(step.is_finite() && step > 0.0) {
        bail!("invalid --step {step}: must be a positive length in cm");
    }
    Ok(Some(TrajectoryRequest {
        waypoints,
        branch: Branch::new(sigma1, sigma2),
        step,
    }))
}

fn compute(args: &SliceArgs, scene: &Scene) -> Result<(Robot, Workspace)> {
    let robot = args.robot.load()?;
    let options = args.options(scene)?;
    let ws = workspace::compute(&robot, &scene.slice, &options)?;
    Ok((robot, ws))
}

fn run_attempt(robot: &Robot, ws: &Workspace, req: &TrajectoryRequest, seed: u64) -> Trajectory {
    trajectory::attempt(
        robot,
        ws,
        req.branch,
        &req.waypoints,
        &TrajectoryOptions {
            step: req.step,
            seed,
            ..TrajectoryOptions::default()
        },
    )
}

fn describe(traj: &Trajectory, ws: &Workspace) -> String {
    match &traj.outcome {
        Outcome::Reached => format!("trajectory: goal reached in {} steps", traj.steps.len()),
        Outcome::Blocked {
            step,
            reason,
            last_feasible,
        } => format!(
            "trajectory: {reason}\n  at step {step} of {}, last feasible position ({:.2}, {:.2}, {:.2}) cm{}",
            traj.steps.len(),
            last_feasible.x,
            last_feasible.y,
            last_feasible.z,
            if trajectory::blocked_at_barrier(ws, traj) {
                ", next to a boundary/barrier of the start branch"
            } else {
                ""
            }
        ),
        Outcome::NoStart { reason } => format!("trajectory: no start: {reason}"),
    }
}

/// The main job: workspace, trajectory attempt and barrier inspection, logged to Rerun.
pub fn run_main(args: &MainArgs) -> Result<()> {
    let scene = args.slice.scene()?;
    let recorder = Recorder::new(&sink(&args.sink, &default_rrd(&scene)))?;
    let (robot, ws) = compute(&args.slice, &scene)?;
    let seed = ws.seed;
    let req = if args.no_trajectory {
        None
    } else {
        trajectory_request(&scene, &ws, None, None, None, None, None)?
    };
    let traj = req.as_ref().map(|r| run_attempt(&robot, &ws, r, seed));
    let inspect_branch = traj
        .as_ref()
        .and_then(|t| ws.branch_index(t.branch))
        .unwrap_or(0);
    let nodes = pick_barrier_nodes(&ws, inspect_branch, args.inspect_barriers);
    let inspections = inspect_nodes(&robot, &ws, inspect_branch, &nodes, 4000, seed);
    let rec = &recorder.rec;
    logging::send_blueprint(rec)?;
    logging::log_scene(
        rec,
        &scene.beams,
        &summary_markdown(&ws, &scene, &robot, traj.as_ref()),
    )?;
    logging::log_workspace(rec, &ws)?;
    if let Some(t) = &traj {
        logging::log_trajectory(rec, &robot, t)?;
    }
    logging::log_inspections(rec, &robot, &inspections)?;
    let saved = recorder.finish()?;
    if !args.slice.quiet {
        println!("{}", workspace_report(&ws, &scene.name));
        if let Some(t) = &traj {
            println!("{}", describe(t, &ws));
        }
        println!(
            "barrier inspection: {} postures on {} (timeline `barrier`)",
            inspections.len(),
            ws.branches[inspect_branch].branch.label()
        );
        match saved {
            Some(path) => {
                println!("wrote {}", path.display());
                println!(
                    "open it with: pip install rerun-sdk==0.36.3 && rerun {}",
                    path.display()
                );
            }
            None => println!("streamed to the viewer"),
        }
    }
    Ok(())
}

/// `hyrecro trajectory`: compute the slice, attempt the motion, log it.
pub fn run_trajectory(args: &TrajectoryArgs) -> Result<()> {
    let scene = args.slice.scene()?;
    let recorder = Recorder::new(&sink(
        &args.sink,
        &format!("trajectory-{}", default_rrd(&scene)),
    ))?;
    let (robot, ws) = compute(&args.slice, &scene)?;
    let Some(req) = trajectory_request(
        &scene,
        &ws,
        args.from.as_deref(),
        args.to.as_deref(),
        args.sigma1,
        args.sigma2,
        args.step,
    )?
    else {
        bail!("the scene has no [trajectory]: give --from X,Y and --to X,Y");
    };
    let traj = run_attempt(&robot, &ws, &req, ws.seed);
    let rec = &recorder.rec;
    logging::send_blueprint(rec)?;
    logging::log_scene(
        rec,
        &scene.beams,
        &summary_markdown(&ws, &scene, &robot, Some(&traj)),
    )?;
    logging::log_workspace(rec, &ws)?;
    logging::log_trajectory(rec, &robot, &traj)?;
    let saved = recorder.finish()?;
    if !args.slice.quiet {
        println!("{}", describe(&traj, &ws));
        if let Some(path) = saved {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
