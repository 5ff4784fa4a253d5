//! The jobs behind the subcommands: each turns its arguments into the
//! library's structs, calls the library and reports on the terminal.

use anyhow::{Result, bail};
use hyrecro::decision::{DecisionGrid, PoseSolutions, pose_solutions};
use hyrecro::inspect::{self, inspect_nodes, pick_barrier_nodes};
use hyrecro::logging::{self, Recorder, Run};
use hyrecro::motion::FollowerOptions;
use hyrecro::planning::{self, PlanOptions, PlanReport, PlanRequest, StraightLine};
use hyrecro::script::Answer;
use hyrecro::structure::Structure;
use hyrecro::trajectory::{self, Outcome, Trajectory, TrajectoryRequest};
use hyrecro::workspace;

/// The file helpers and the workspace's writers the jobs use.
mod output {
    pub use hyrecro::files::{create_dir, write_atomically};
    pub use hyrecro::workspace::{Tables, write_all};
}
use hyrecro::{Branch, Options, Robot, Scene, Workspace};

use super::progress::Bar;
use super::{
    ForwardArgs, MainArgs, MergeArgs, NodeArgs, PlanArgs, ScriptArgs, SliceArgs, SweepArgs,
    TrajectoryArgs, WorkspaceArgs, parse_point, parse_target, rename_fields,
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
fn default_rrd(scene: &Scene) -> String {
    format!(
        "{}.rrd",
        scene
            .name
            .to_lowercase()
            .replace(|c: char| !c.is_ascii_alphanumeric(), "")
    )
}

/// The robot and the engine's options of a slice's arguments (validated).
fn prepare(args: &SliceArgs, scene: &Scene) -> Result<(Robot, Options)> {
    Ok((args.scene.robot.load()?, args.engine.options(scene)?))
}

/// The workspace of the scene's slice, with a progress bar unless `--quiet`.
fn compute_ws(
    args: &SliceArgs,
    scene: &Scene,
    robot: &Robot,
    options: &Options,
) -> Result<Workspace> {
    let bar = Bar::new(!args.scene.quiet);
    workspace::compute_with_progress(robot, &scene.slice, options, &bar).map_err(memory_hint)
}

/// [`prepare`] then [`compute_ws`].
fn compute(args: &SliceArgs, scene: &Scene) -> Result<(Robot, Workspace)> {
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
    let options = FollowerOptions {
        seed: ws.seed,
        ..FollowerOptions::default()
    };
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
    let plan = match plan_request(&scene, &ws, None)? {
        Some(r) if !args.no_plan => {
            let options = PlanOptions {
                follower: FollowerOptions {
                    seed: ws.seed,
                    ..FollowerOptions::default()
                },
                ..PlanOptions::default()
            };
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
        println!("{}", ws.report(&scene.name));
        if let Some(t) = &traj {
            println!("{}", t.describe(&ws));
        }
        if let Some(p) = &plan {
            println!("{}", p.describe());
        }
        println!(
            "barrier inspection: {} postures on {} (timeline `barrier`)",
            inspections.len(),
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
                closed.len()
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
    Ok(())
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
        if let Some(path) = saved {
            println!("wrote {}", path.display());
        }
    }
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
        if let Some(path) = saved {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// `hyrecro forward`: foot B's positions by forward kinematics (paper Fig.
/// 1a) beside the IK workspace of the scene, logged to Rerun.
pub fn run_forward(args: &ForwardArgs) -> Result<()> {
    let scene = args.scene.load()?;
    let recorder = Recorder::new(&args.sink.sink(&format!("forward-{}", default_rrd(&scene))))?;
    let robot = args.scene.robot.load()?;
    let defaults = scene.options();
    let options = Options {
        seed: args.seed.unwrap_or(defaults.seed),
        ..defaults
    };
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
        if let Some(path) = saved {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// `hyrecro workspace`: compute the slice and write its files.
pub fn run_workspace(args: &WorkspaceArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let (robot, options) = prepare(&args.slice, &scene)?;
    output::create_dir(&args.out)?;
    let tables = output::Tables {
        parquet: true,
        csv: args.csv,
        bin: args.bin,
    };
    let quiet = args.slice.scene.quiet;
    let cache = args
        .cache
        .as_deref()
        .map(hyrecro::cache::Cache::open)
        .transpose()?;
    let key = hyrecro::cache::key(&[
        "workspace",
        &format!("{robot:?}"),
        &format!("{:?}", (&scene.name, &scene.slice)),
        &format!("{options:?}"),
        &format!("{tables:?}"),
    ]);
    if let Some(cache) = &cache {
        match cache.get(&key) {
            hyrecro::cache::Lookup::Hit(bytes) => match hyrecro::cache::unbundle(&bytes) {
                Ok(files) => {
                    for (name, content) in &files {
                        let path = args.out.join(name);
                        output::write_atomically(&path, |out| out.write_all(content))?;
                        if !quiet {
                            eprintln!("wrote {} (from the cache)", path.display());
                        }
                    }
                    return Ok(());
                }
                Err(e) if !quiet => eprintln!("cache: recomputing a bad entry ({e})"),
                Err(_) => {}
            },
            hyrecro::cache::Lookup::Corrupt(why) if !quiet => {
                eprintln!("cache: recomputing a bad entry ({why})")
            }
            _ => {}
        }
    }
    let ws = compute_ws(&args.slice, &scene, &robot, &options)?;
    let files = output::write_all(&args.out, &ws, &robot, &scene.name, tables)?;
    if let Some(cache) = &cache {
        let mut entry = Vec::new();
        for f in &files {
            let name = f.file_name().expect("a file").to_string_lossy().to_string();
            entry.push((
                name,
                std::fs::read(f).map_err(|e| hyrecro::Error::io(f, e))?,
            ));
        }
        cache.put(&key, &hyrecro::cache::bundle(&entry))?;
    }
    if !quiet {
        eprintln!("{}", ws.report(&scene.name));
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// The motion to plan: `--from`/`--to`/`--sigma1`/`--sigma2`/`--step` over
/// the scene's `[plan]`; `None` when neither gives one.
fn plan_request(
    scene: &Scene,
    ws: &Workspace,
    args: Option<&PlanArgs>,
) -> Result<Option<PlanRequest>> {
    let spec = scene.plan.as_ref();
    let z = ws.slice.grid.axes[2].min;
    let flag = |f: fn(&PlanArgs) -> Option<&String>| args.and_then(f);
    let (from, to) = match (flag(|a| a.from.as_ref()), flag(|a| a.to.as_ref())) {
        (Some(f), Some(t)) => (parse_target(f, "--from", z)?, parse_target(t, "--to", z)?),
        (None, None) => match spec {
            Some(s) => (s.from, s.to),
            None => return Ok(None),
        },
        _ => bail!("give both --from and --to (or neither, for the scene's [plan])"),
    };
    let (sigma1, sigma2) = (args.and_then(|a| a.sigma1), args.and_then(|a| a.sigma2));
    let branch = match (sigma1, sigma2) {
        (None, None) => spec.and_then(|s| s.branch),
        (_, Some(s2)) => Some(Branch::from_signs(sigma1, s2, ws.case, "--")?),
        (Some(_), None) => bail!("invalid --sigma1: give --sigma2 with it"),
    };
    let step = args
        .and_then(|a| a.step)
        .or(spec.map(|s| s.step))
        .unwrap_or(TrajectoryRequest::DEFAULT_STEP);
    Ok(Some(PlanRequest::new(ws, from, to, branch, step, "--")?))
}

/// `hyrecro plan`: compute the slice or stack, plan, execute, write the
/// JSON and the recording.
pub fn run_plan(args: &PlanArgs) -> Result<()> {
    let scene = args.slice.scene.load()?;
    let (robot, options) = prepare(&args.slice, &scene)?;
    // Check where the outputs go before the work.
    output::create_dir(&output_dir(&args.out))?;
    let recorder = Recorder::new(&args.sink.sink(&format!("plan-{}", default_rrd(&scene))))?;
    let ws = compute_ws(&args.slice, &scene, &robot, &options)?;
    let Some(request) = plan_request(&scene, &ws, Some(args))? else {
        bail!("the scene has no [plan]: give --from X,Y[,Z][@γ] and --to X,Y[,Z][@γ]");
    };
    let plan_options = PlanOptions {
        gamma_cost_per_deg: args.gamma_cost,
        clearance_nodes: args.clearance,
        max_replans: args.max_replans,
        follower: FollowerOptions {
            seed: ws.seed,
            ..FollowerOptions::default()
        },
        ..PlanOptions::default()
    };
    plan_options
        .validate()
        .map_err(|e| rename_fields(e, &[("gamma_cost_per_deg", "--gamma-cost")]))?;
    let (plan, straight) = planning::plan_and_straight_line(&robot, &ws, &request, &plan_options)?;
    let report = PlanReport::new(&plan, Some(StraightLine::new(&straight, &ws)));
    let text = report.to_json_text();
    output::write_atomically(&args.out, |out| writeln!(out, "{text}"))?;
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
        println!("straight line: {}", straight.describe(&ws));
        println!("{}", plan.describe());
        println!("wrote {}", args.out.display());
        if let Some(path) = saved {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// The directory a file goes to.
fn output_dir(path: &std::path::Path) -> std::path::PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => ".".into(),
    }
}

/// `hyrecro sweep`: every design over every scene, one table.
pub fn run_sweep(args: &SweepArgs) -> Result<()> {
    use hyrecro::sweep;
    let start = std::time::Instant::now();
    let mut scenes = Vec::new();
    for &n in &args.examples {
        scenes.push(Scene::example(n)?);
    }
    for path in &args.scenes {
        scenes.push(Scene::from_file(path)?);
    }
    if scenes.is_empty() {
        bail!("invalid `--example`/`--scene`: give at least one scene to sweep over");
    }
    for scene in &mut scenes {
        if args.no_structure {
            scene.slice = scene.slice.without_structure();
        }
        if let Some(text) = &args.grid {
            super::apply_grid(scene, text)?;
        }
        if scene.slice.grid.dimension() != 2 || scene.slice.grid.layers > 1 {
            bail!(
                "invalid scene `{}` for a sweep: it is not a 2D slice (sweeps report areas and lengths in the plane)",
                scene.name
            );
        }
    }
    let varies = args
        .vary
        .iter()
        .map(|v| sweep::Vary::parse(v))
        .collect::<hyrecro::error::Result<Vec<_>>>()?;
    let base = match &args.robot.robot {
        Some(path) => std::fs::read_to_string(path).map_err(|e| hyrecro::Error::io(path, e))?,
        None => hyrecro::robot::DEFAULT_ROBOT_TOML.to_string(),
    };
    // The base design itself must be valid: a typo there is not a design.
    let origin = args
        .robot
        .robot
        .as_ref()
        .map_or("the default robot".to_string(), |p| p.display().to_string());
    Robot::from_toml_str(&base, &origin)?;
    let options = |scene: &Scene| -> hyrecro::Options {
        args.engine
            .options(scene)
            .expect("options checked before the sweep")
    };
    args.engine.options(&scenes[0])?;
    let designs = match args.random_designs {
        Some(n) => sweep::random_designs(&varies, n, args.engine.seed.unwrap_or(1)),
        None => sweep::factorial(&varies),
    };
    let shard = args.shard.as_deref().map(sweep::Shard::parse).transpose()?;
    // What makes two runs the same sweep: everything that decides the rows.
    let definition = format!(
        "{}\n{:?}\n{:?}\n{:?}\n{:?}\n{base}",
        env!("CARGO_PKG_VERSION"),
        varies,
        designs,
        scenes
            .iter()
            .map(|s| (&s.name, &s.slice, &s.trajectory))
            .collect::<Vec<_>>(),
        options(&scenes[0]),
    );
    let hash = sweep::definition_hash(&definition);
    let cache = args
        .cache
        .as_deref()
        .map(hyrecro::cache::Cache::open)
        .transpose()?;
    let quiet = args.quiet;
    let on_corrupt = |why: &str| {
        if !quiet {
            eprintln!("cache: recomputing a bad entry ({why})");
        }
    };
    let mut rows = Vec::new();
    let mut hits = 0;
    for (k, design) in designs.iter().enumerate() {
        if shard.is_some_and(|s| !s.holds(design.index)) {
            continue;
        }
        if !args.quiet {
            let values: Vec<String> = varies
                .iter()
                .zip(&design.values)
                .map(|(v, x)| format!("{} = {x}", v.key))
                .collect();
            eprintln!("design {}/{}: {}", k + 1, designs.len(), values.join(", "));
        }
        let (design_rows, design_hits) = sweep::run_design(
            &base,
            &varies,
            design,
            &scenes,
            &options,
            cache.as_ref(),
            &on_corrupt,
        )?;
        rows.extend(design_rows);
        hits += design_hits;
    }
    output::create_dir(&args.out)?;
    if let Some(shard) = shard {
        let file = sweep::ShardFile {
            sweep: hash,
            shard,
            designs: designs.len(),
            keys: varies.iter().map(|v| v.key.clone()).collect(),
            rows,
        };
        let path = args.out.join(shard.file_name());
        let text = serde_json::to_string(&file).expect("plain values");
        output::write_atomically(&path, |out| out.write_all(text.as_bytes()))?;
        if !args.quiet {
            eprintln!(
                "wrote {} ({:.2} s)",
                path.display(),
                start.elapsed().as_secs_f64()
            );
        }
        return Ok(());
    }
    let written = write_sweep_outputs(&args.out, &varies, &rows)?;
    if !args.quiet {
        let invalid = designs.len()
            - designs
                .iter()
                .filter(|d| {
                    rows.iter()
                        .any(|r| r.design.index == d.index && r.error.is_none())
                })
                .count();
        eprintln!(
            "{} designs × {} scenes in {:.2} s ({invalid} invalid{})",
            designs.len(),
            scenes.len(),
            start.elapsed().as_secs_f64(),
            if cache.is_some() {
                format!(", {hits} from the cache")
            } else {
                String::new()
            }
        );
        for f in written {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}

/// Writes a sweep's DIR/sweep.parquet, DIR/sweep.csv and DIR/sweep.rrd
/// (the metrics over each key, the heat maps); returns their paths.
fn write_sweep_outputs(
    dir: &std::path::Path,
    varies: &[hyrecro::sweep::Vary],
    rows: &[hyrecro::sweep::SweepRow],
) -> Result<[std::path::PathBuf; 3]> {
    use hyrecro::sweep;
    let parquet = dir.join("sweep.parquet");
    output::write_atomically(&parquet, |out| sweep::write_parquet(out, varies, rows))?;
    let csv = dir.join("sweep.csv");
    output::write_atomically(&csv, |out| sweep::write_csv(out, varies, rows))?;
    let rrd = dir.join("sweep.rrd");
    let recorder = Recorder::new(&hyrecro::logging::Sink::Save(rrd.clone()))?;
    logging::sweep::log_sweep(&recorder.rec, varies, rows)?;
    recorder.finish()?;
    Ok([parquet, csv, rrd])
}

/// `hyrecro merge`: the shards of a sweep into its tables.
pub fn run_merge(args: &MergeArgs) -> Result<()> {
    use hyrecro::sweep;
    let mut files = Vec::new();
    for path in &args.shards {
        let text = std::fs::read_to_string(path).map_err(|e| hyrecro::Error::io(path, e))?;
        let file: sweep::ShardFile = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("invalid shard file {}: {e}", path.display()))?;
        files.push((path.display().to_string(), file));
    }
    let (keys, rows) = sweep::merge(&files)?;
    let columns = sweep::keys_as_columns(&keys);
    output::create_dir(&args.out)?;
    let written = write_sweep_outputs(&args.out, &columns, &rows)?;
    if !args.quiet {
        eprintln!("merged {} shards, {} rows", files.len(), rows.len());
        for f in written {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
