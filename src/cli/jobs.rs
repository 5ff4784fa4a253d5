//! The jobs behind the subcommands: each turns its arguments into the
//! library's structs, calls the library and reports on the terminal.

use anyhow::{Result, bail};
use hyrecro::decision::{DecisionGrid, PoseSolutions, pose_solutions};
use hyrecro::inspect::{self, inspect_nodes, pick_barrier_nodes};
use hyrecro::logging::{self, Recorder, Run};
use hyrecro::motion::FollowerOptions;
use hyrecro::planning::{self, PlanOptions};
use hyrecro::script::Answer;
use hyrecro::structure::Structure;
use hyrecro::trajectory::{self, Outcome, Trajectory, TrajectoryRequest};
use hyrecro::workspace;

use hyrecro::files::create_dir;
use hyrecro::workspace::{Tables, Written, write_all, write_all_cached};
use hyrecro::{Branch, Options, Robot, Scene, Workspace};

use super::progress::Bar;
use super::{
    ForwardArgs, MainArgs, NodeArgs, ScriptArgs, SliceArgs, TrajectoryArgs, WorkspaceArgs,
    parse_point, rename_fields,
};

/// `hyrecro fk` / `hyrecro ik`: answers stdin's lines on stdout.
pub fn run_script(args: &ScriptArgs, answer: fn(&Robot, &Structure, &str) -> Answer) -> Result<()> {
    let (robot, structure) = args.load()?;
    let stdin = std::io::stdin().lock();
    hyrecro::script::run_lines(stdin, std::io::stdout().lock(), |line| {
        answer(&robot, &structure, line)
    })?;
    Ok(())
}

/// The default recording's file name: the scene's name in lower case,
/// letters and digits only (`example1.rrd`).
pub(super) fn default_rrd(scene: &Scene) -> String {
    format!(
        "{}.rrd",
        scene
            .name
            .to_lowercase()
            .replace(|c: char| !c.is_ascii_alphanumeric(), "")
    )
}

/// The robot and the engine's options of a slice's arguments (validated).
pub(super) fn prepare(args: &SliceArgs, scene: &Scene) -> Result<(Robot, Options)> {
    Ok((args.scene.robot.load()?, args.engine.options(scene)?))
}

/// The workspace of the scene's slice, with a progress bar unless `--quiet`.
pub(super) fn compute_ws(
    args: &SliceArgs,
    scene: &Scene,
    robot: &Robot,
    options: &Options,
) -> Result<Workspace> {
    let bar = Bar::new(!args.scene.quiet);
    workspace::compute_with_progress(robot, &scene.slice, options, &bar).map_err(memory_hint)
}

/// [`prepare`] then [`compute_ws`].
pub(super) fn compute(args: &SliceArgs, scene: &Scene) -> Result<(Robot, Workspace)> {
    let (robot, options) = prepare(args, scene)?;
    let ws = compute_ws(args, scene, &robot, &options)?;
    Ok((robot, ws))
}

/// Adds what to do about a memory refusal, in the command line's terms.
fn memory_hint(e: hyrecro::Error) -> anyhow::Error {
    match e {
        e @ hyrecro::Error::Memory { .. } => {
            anyhow::Error::new(e).context("use a coarser --grid or raise --max-memory")
        }
        e => e.into(),
    }
}

/// The trajectory to attempt: `--from`/`--to`/`--sigma1`/`--sigma2`/`--step`
/// over the scene's `[trajectory]`; `None` when neither gives a path.
fn trajectory_request(
    scene: &Scene,
    ws: &Workspace,
    args: Option<&TrajectoryArgs>,
) -> Result<Option<TrajectoryRequest>> {
    let spec = scene.trajectory.as_ref();
    let flag = |f: fn(&TrajectoryArgs) -> Option<&String>| args.and_then(f);
    let z = ws.slice.grid.axes[2].min;
    let waypoints = match (flag(|a| a.from.as_ref()), flag(|a| a.to.as_ref())) {
        (Some(f), Some(t)) => vec![parse_point(f, "--from", z)?, parse_point(t, "--to", z)?],
        (None, None) => match spec {
            Some(s) => s.waypoints.clone(),
            None => return Ok(None),
        },
        _ => bail!("give both --from and --to (or neither, for the scene's trajectory)"),
    };
    let sigma1 = args.and_then(|a| a.sigma1);
    let sigma2 = args.and_then(|a| a.sigma2);
    let branch = match (sigma1, sigma2, spec) {
        (None, None, Some(s)) => s.branch,
        _ => {
            let scene_sigma1 = spec.and_then(|s| s.branch.sigma1()).map(i64::from);
            let scene_sigma2 = spec.map(|s| i64::from(s.branch.sigma2()));
            Branch::from_signs(
                sigma1.or(scene_sigma1),
                sigma2.or(scene_sigma2).unwrap_or(1),
                ws.case,
                "--",
            )?
        }
    };
    let step = args
        .and_then(|a| a.step)
        .or(spec.map(|s| s.step))
        .unwrap_or(TrajectoryRequest::DEFAULT_STEP);
    Ok(Some(TrajectoryRequest::new(waypoints, branch, step, "--")?))
}

fn attempt(robot: &Robot, ws: &Workspace, request: &TrajectoryRequest) -> Trajectory {
    let mut options = FollowerOptions::default();
    options.seed = ws.seed;
    trajectory::attempt(robot, ws, request, &options)
}

/// The main job: workspace, trajectory attempt and barrier inspection, logged to Rerun.
pub fn run_main(args: &MainArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let recorder = Recorder::new(&args.sink.sink(&default_rrd(&scene)))?;
    let (robot, ws) = compute(&args.slice, &scene)?;
    let request = if args.no_trajectory {
        None
    } else {
        trajectory_request(&scene, &ws, None)?
    };
    let traj = request.as_ref().map(|r| attempt(&robot, &ws, r));
    // The scene's [plan]: its route, or why there is none.
    let plan = match super::plan_args::plan_request(&scene, &ws, None)? {
        Some(r) if !args.no_plan => {
            let mut options = PlanOptions::default();
            options.follower.seed = ws.seed;
            Some(planning::plan_and_straight_line(&robot, &ws, &r, &options)?)
        }
        _ => None,
    };
    // A plan that moves owns the `step` timeline; its straight line is
    // shown beside it (the scene's trajectory, if any, is not replayed).
    let (plan, traj) = match plan {
        Some((p, straight)) if !p.steps.is_empty() => (Some(p), Some(straight)),
        Some((p, _)) => (Some(p), traj),
        None => (None, traj),
    };
    let inspect_branch = traj
        .as_ref()
        .and_then(|t| ws.branch_index(t.branch))
        .unwrap_or(0);
    let nodes = pick_barrier_nodes(&ws, inspect_branch, args.inspect_barriers);
    let inspections = inspect_nodes(
        &robot,
        &ws,
        inspect_branch,
        &nodes,
        inspect::DEFAULT_SAMPLES,
        ws.seed,
    );
    let closed = inspect::closed_postures(&robot, &ws, args.closed_postures);
    let decisions = if args.no_decision_spaces {
        Vec::new()
    } else {
        main_job_decisions(&robot, &ws, traj.as_ref(), &inspections)
    };
    let run = Run {
        trajectory: traj.as_ref(),
        plan: plan.as_ref(),
        inspections: &inspections,
        closed: &closed,
        decisions: &decisions,
        interior_points: args.sink.points,
        ..Run::new(&scene, &robot, &ws)
    };
    logging::log_run(&recorder.rec, &run)?;
    let saved = recorder.finish()?;
    if !args.slice.scene.quiet {
        print_main(&run, inspect_branch, saved.as_deref());
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// The main job's summary on the terminal: the workspace, the trajectory,
/// the plan, the inspections, what the structure and gravity close, where
/// the recording went (`saved`: `None` when streamed).
fn print_main(run: &Run, inspect_branch: usize, saved: Option<&std::path::Path>) {
    let ws = run.workspace;
    println!("{}", ws.report(&run.scene.name));
    if let Some(t) = run.trajectory {
        println!("{}", t.describe(ws));
    }
    if let Some(p) = run.plan {
        println!("{}", p.describe());
    }
    println!(
        "barrier inspection: {} postures on {} (timeline `barrier`)",
        run.inspections.len(),
        ws.branches[inspect_branch].branch.label()
    );
    if !ws.structure.is_empty() {
        let closed_nodes: usize = ws
            .branches
            .iter()
            .map(|b| b.closed_by_structure.count())
            .sum();
        println!(
            "structure: {} colliding beams close {closed_nodes} (node, branch) pairs the robot alone reaches; {} of their postures on timeline `structure`",
            ws.structure.len(),
            run.closed.len()
        );
    }
    if let Some(g) = ws.slice.gravity {
        let closed: usize = ws
            .branches
            .iter()
            .map(|b| b.closed_by_gravity.count())
            .sum();
        println!(
            "gravity ({}, {}, {}) m/s²: closes {closed} (node, branch) pairs reachable without it",
            g.x, g.y, g.z
        );
    }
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

/// Feasible postures shown per decision space.
const SOLUTIONS_PER_SPACE: usize = 16;

/// The main job's decision spaces: R_σ where the trajectory blocks (at the
/// first infeasible position, on its branch) and at the middle inspected
/// barrier node (on the inspected branch), on a coarse grid.
fn main_job_decisions(
    robot: &Robot,
    ws: &Workspace,
    traj: Option<&Trajectory>,
    inspections: &[inspect::BarrierInspection],
) -> Vec<PoseSolutions> {
    let mut out = Vec::new();
    if let Some(t) = traj
        && let Outcome::Blocked { step, .. } = &t.outcome
    {
        let p = t.steps[*step].position;
        out.push(pose_solutions(
            robot,
            &ws.structure,
            &ws.slice.pose_at(&p),
            &[t.branch],
            DecisionGrid::COARSE,
            SOLUTIONS_PER_SPACE,
            format!("the blocked step ({:.1}, {:.1}, {:.1})", p.x, p.y, p.z),
        ));
    }
    if let Some(ins) = inspections.get(inspections.len() / 2) {
        let branch = ws
            .branches
            .iter()
            .find(|b| b.barrier.contains(ins.node))
            .map_or(ws.branches[0].branch, |b| b.branch);
        let p = ins.position;
        out.push(pose_solutions(
            robot,
            &ws.structure,
            &ws.pose(ins.node),
            &[branch],
            DecisionGrid::COARSE,
            SOLUTIONS_PER_SPACE,
            format!("barrier node ({:.1}, {:.1}, {:.1})", p.x, p.y, p.z),
        ));
    }
    out
}

/// `hyrecro node`: every branch's decision space at one pose, and a spread
/// of its feasible postures, logged to Rerun.
pub fn run_node(args: &NodeArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let recorder = Recorder::new(&args.sink.sink(&format!("node-{}", default_rrd(&scene))))?;
    let (robot, ws) = compute(&args.slice, &scene)?;
    let p = parse_point(&args.at, "--at", ws.slice.grid.axes[2].min)?;
    let branches: Vec<_> = ws.branches.iter().map(|b| b.branch).collect();
    let fine = DecisionGrid::fine(ws.case);
    let grid = DecisionGrid::new(
        args.angle_step.unwrap_or(fine.angle_step_deg),
        args.psi_levels.unwrap_or(fine.psi_levels),
    )
    .map_err(|e| {
        rename_fields(
            e,
            &[
                ("angle_step_deg", "--angle-step"),
                ("psi_levels", "--psi-levels"),
            ],
        )
    })?;
    let title = format!("({:.1}, {:.1}, {:.1})", p.x, p.y, p.z);
    let solutions = pose_solutions(
        &robot,
        &ws.structure,
        &ws.slice.pose_at(&p),
        &branches,
        grid,
        args.solutions,
        title,
    );
    let decisions = [solutions];
    let run = Run {
        decisions: &decisions,
        ..Run::new(&scene, &robot, &ws)
    };
    logging::log_run(&recorder.rec, &run)?;
    let saved = recorder.finish()?;
    if !args.slice.scene.quiet {
        for space in &decisions[0].spaces {
            println!(
                "{}: {} of {} decision points feasible",
                space.branch.label(),
                space.feasible().count(),
                space.points.len()
            );
        }
        let pose = ws.slice.pose_at(&p);
        super::statics::print_load_factors(&robot, &ws, &pose, &decisions[0].spaces);
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// `hyrecro trajectory`: compute the slice, attempt the motion, log it.
pub fn run_trajectory(args: &TrajectoryArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let recorder = Recorder::new(
        &args
            .sink
            .sink(&format!("trajectory-{}", default_rrd(&scene))),
    )?;
    let (robot, ws) = compute(&args.slice, &scene)?;
    let Some(request) = trajectory_request(&scene, &ws, Some(args))? else {
        bail!("the scene has no [trajectory]: give --from X,Y and --to X,Y");
    };
    let traj = attempt(&robot, &ws, &request);
    let run = Run {
        trajectory: Some(&traj),
        interior_points: args.sink.points,
        ..Run::new(&scene, &robot, &ws)
    };
    logging::log_run(&recorder.rec, &run)?;
    let saved = recorder.finish()?;
    if !args.slice.scene.quiet {
        println!("{}", traj.describe(&ws));
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// `hyrecro forward`: foot B's positions by forward kinematics (paper Fig.
/// 1a) beside the IK workspace of the scene, logged to Rerun.
pub fn run_forward(args: &ForwardArgs) -> Result<()> {
    let scene = args.scene.load()?;
    let recorder = Recorder::new(&args.sink.sink(&format!("forward-{}", default_rrd(&scene))))?;
    let robot = args.scene.robot.load()?;
    let mut options = scene.options();
    options.seed = args.seed.unwrap_or(options.seed);
    let bar = Bar::new(!args.scene.quiet);
    let ws = workspace::compute_with_progress(&robot, &scene.slice, &options, &bar)
        .map_err(memory_hint)?;
    let cloud = hyrecro::forward::sample(&robot, &ws.structure, args.samples, options.seed);
    let run = Run {
        forward: Some(&cloud),
        interior_points: args.sink.points,
        ..Run::new(&scene, &robot, &ws)
    };
    logging::log_run(&recorder.rec, &run)?;
    let saved = recorder.finish()?;
    if !args.scene.quiet {
        println!("{}", ws.report(&scene.name));
        println!(
            "forward kinematics: {} samples, {} postures kept ({} do not assemble, {} interfere, {} meet the structure)",
            cloud.samples,
            cloud.kept(),
            cloud.unassembled,
            cloud.interfering,
            cloud.in_structure
        );
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}

/// `hyrecro workspace`: compute the slice and write its files (through the
/// library's cache with `--cache`).
pub fn run_workspace(args: &WorkspaceArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let (robot, options) = prepare(&args.slice, &scene)?;
    create_dir(&args.out)?;
    let mut tables = Tables::default(); // nodes.parquet
    tables.csv = args.csv;
    tables.bin = args.bin;
    let quiet = args.slice.scene.quiet;
    let bar = Bar::new(!quiet);
    let compute = || workspace::compute_with_progress(&robot, &scene.slice, &options, &bar);
    let written = match &args.cache {
        Some(dir) => write_all_cached(
            &args.out,
            &hyrecro::cache::Cache::open(dir)?,
            &robot,
            &scene.name,
            &scene.slice,
            &options,
            tables,
            compute,
            |why| {
                if !quiet {
                    eprintln!("cache: recomputing a bad entry ({why})")
                }
            },
        )
        .map_err(memory_hint)?,
        None => {
            let ws = compute().map_err(memory_hint)?;
            let files = write_all(&args.out, &ws, &robot, &scene.name, tables)?;
            Written {
                files,
                workspace: Some(ws),
            }
        }
    };
    if !quiet {
        match &written.workspace {
            Some(ws) => {
                eprintln!("{}", ws.report(&scene.name));
                for f in &written.files {
                    eprintln!("wrote {}", f.display());
                }
            }
            None => {
                for f in &written.files {
                    eprintln!("wrote {} (from the cache)", f.display());
                }
            }
        }
    }
    Ok(())
}
