//! `hyrecro plan` over many seeded random queries: found, valid (every step
//! re-checked from its posture), time after the workspace, path length
//! against the grid route's, replans and joint-space segments.
//!
//!     cargo run --release --example plan_bench              # 100 + 100 + 100 + 50 queries
//!     cargo run --release --example plan_bench -- --pairs 20
//!
//! Sets (seeded; a drawn position is kept when its grid node is reachable
//! on some branch, so that a failure is the planner's):
//! - the lift scene (Example 1 over p_z ∈ [−t, t]): start x ∈ [20, 60],
//!   goal x ∈ [−60, −20], y ∈ [10, 45], p_z = 0, start on σ2 = +1;
//! - the same with `assets/robot/compact75.toml`, p_z ∈ [−t, t] of that
//!   design;
//! - `perpendicular_sweep_x.toml` (a 19-layer stack): start and goal any
//!   reachable (node, layer);
//! - Example 2's structure, pose to pose: foot B from beam 1's top face
//!   (R = I, x ∈ [25, 60]) to beam 2's face (R = Rz(90°), y ∈ [5, 60]),
//!   with approach and retreat.
//!
//! Budgets: 1500 RRT-Connect iterations per connection on a slice (6000
//! for the last one), 200 replans; 20 000 iterations between poses.

use std::time::Instant;

use hyrecro::collision::Obb;
use hyrecro::kinematics::forward;
use hyrecro::motion::ContinuityBound;
use hyrecro::planning::{
    Plan, PlanOptions, PlanRequest, Planner, PosePlanOptions, StepKind, Target, plan, plan_poses,
};
use hyrecro::structure::Structure;
use hyrecro::workspace::{self, Axis, Workspace};
use hyrecro::{Pose, Robot, Scene, feasibility};
use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// One query's result.
struct Row {
    found: bool,
    valid: bool,
    seconds: f64,
    length: f64,
    grid_length: f64,
    replans: usize,
    joint_segments: usize,
    /// No plan because the grid shows the goal outside every component
    /// reachable from the start (with branch changes): a correct answer.
    grid_no_motion: bool,
    reason: String,
}

/// Every step re-checked: FK equals the step's pose, limits, no
/// interference or beam, every joint within the bound of the previous.
fn valid(robot: &Robot, structure: &Structure, plan: &Plan, bound: &ContinuityBound) -> bool {
    plan.steps.iter().enumerate().all(|(k, s)| {
        let pose = forward(robot, &s.posture);
        let at = (pose.translation.vector - s.position).norm() < 1e-9
            && (pose.rotation.matrix() - s.rotation.matrix()).abs().max() < 1e-9;
        let ok = feasibility::assess_in(robot, &s.posture, structure).is_feasible();
        let cont =
            k == 0 || bound.posture_distance(&plan.steps[k - 1].posture, &s.posture) <= 1.0 + 1e-9;
        at && ok && cont
    })
}

fn joint_segments(plan: &Plan) -> usize {
    plan.steps
        .windows(2)
        .filter(|w| w[1].planner == Planner::Joint && w[0].planner != Planner::Joint)
        .count()
        + usize::from(
            plan.steps
                .first()
                .is_some_and(|s| s.planner == Planner::Joint),
        )
}

fn route_length(ws: &Workspace, plan: &Plan) -> f64 {
    let g = &ws.slice.grid;
    plan.route
        .windows(2)
        .map(|w| (g.position(w[1].1) - g.position(w[0].1)).norm())
        .sum()
}

fn reachable(ws: &Workspace, p: &Vector3<f64>, layer: usize) -> bool {
    let i = ws.slice.grid.nearest_in(p, layer);
    ws.branches.iter().any(|b| b.reachable.contains(i))
}

/// Plans `n` random queries over `ws` drawn by `draw`.
fn grid_set(
    robot: &Robot,
    ws: &Workspace,
    n: usize,
    seed: u64,
    draw: &dyn Fn(&mut SmallRng) -> (Target, Target),
    sigma2: Option<i8>,
) -> Vec<Row> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let options = PlanOptions::default();
    let bound = ContinuityBound::of_step(&options.follower, 0.5);
    let branch = sigma2.and_then(|s| {
        ws.branches
            .iter()
            .find(|b| b.branch.sigma2() == s)
            .map(|b| b.branch)
    });
    let mut rows = Vec::new();
    while rows.len() < n {
        let (from, to) = draw(&mut rng);
        let layer = |t: &Target| {
            t.gamma_deg
                .map_or(0, |g| ws.slice.sweep.as_ref().unwrap().nearest_layer(g))
        };
        if !reachable(ws, &from.position, layer(&from)) || !reachable(ws, &to.position, layer(&to))
        {
            continue;
        }
        let request = PlanRequest::new(ws, from, to, branch, 0.5, "").expect("valid request");
        let clock = Instant::now();
        let p = plan(robot, ws, &request, &options).expect("plans");
        let seconds = clock.elapsed().as_secs_f64();
        rows.push(Row {
            found: p.is_found(),
            valid: p.is_found() && valid(robot, &ws.structure, &p, &bound),
            seconds,
            length: p.length_cm(),
            grid_length: route_length(ws, &p),
            replans: p.replans,
            joint_segments: joint_segments(&p),
            grid_no_motion: !p.is_found()
                && p.replans == 0
                && p.steps.is_empty()
                && p.blocks.is_empty(),
            reason: match &p.outcome {
                hyrecro::planning::PlanOutcome::NoPath { reason } => {
                    format!("{} → {}: {reason}", words(&from), words(&to))
                }
                _ => String::new(),
            },
        });
    }
    rows
}

/// A target as `hyrecro plan --from`/`--to` takes it.
fn words(t: &Target) -> String {
    let p = t.position;
    match t.gamma_deg {
        Some(g) => format!("{:.2},{:.2},{:.2}@{g}", p.x, p.y, p.z),
        None => format!("{:.2},{:.2},{:.2}", p.x, p.y, p.z),
    }
}

fn lift_scene(robot: &Robot) -> Scene {
    let mut scene = Scene::from_file("assets/scenes/example1_lift.toml".as_ref()).expect("scene");
    let t = robot.geometry.t;
    scene.slice.grid.axes[2] = Axis {
        min: -t,
        max: t,
        n: 27,
    };
    scene
}

fn lift_draw(rng: &mut SmallRng) -> (Target, Target) {
    let at = |x: f64, y: f64| Target {
        position: Vector3::new(x, y, 0.0),
        gamma_deg: None,
    };
    (
        at(rng.random_range(20.0..60.0), rng.random_range(10.0..45.0)),
        at(rng.random_range(-60.0..-20.0), rng.random_range(10.0..45.0)),
    )
}

fn pose_set(n: usize, seed: u64) -> Vec<Row> {
    let robot = Robot::default();
    let scene = Scene::example(2).expect("example 2");
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let structure = Structure::new(&scene.slice.beams, &foot_a).expect("structure");
    let mut rng = SmallRng::seed_from_u64(seed);
    let options = PosePlanOptions::default();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians());
    (0..n)
        .map(|_| {
            let from = Pose::from_parts(
                Translation3::new(rng.random_range(25.0..60.0), 0.0, 0.0),
                Rotation3::identity(),
            );
            let to = Pose::from_parts(
                Translation3::new(65.0, rng.random_range(5.0..60.0), 0.0),
                turn,
            );
            let clock = Instant::now();
            let r = plan_poses(&robot, &structure, &from, &to, &options);
            let seconds = clock.elapsed().as_secs_f64();
            match r {
                Ok(pp) => {
                    let p = &pp.plan;
                    let ends = p.steps.first().is_some_and(|s| s.kind == StepKind::Start);
                    Row {
                        found: p.is_found(),
                        valid: p.is_found()
                            && ends
                            && valid(&robot, &structure, p, &options.joint.bound),
                        seconds,
                        length: p.length_cm(),
                        grid_length: f64::NAN,
                        replans: 0,
                        joint_segments: joint_segments(p),
                        grid_no_motion: false,
                        reason: match &p.outcome {
                            hyrecro::planning::PlanOutcome::NoPath { reason } => reason.to_string(),
                            _ => String::new(),
                        },
                    }
                }
                Err(e) => Row {
                    found: false,
                    valid: false,
                    seconds,
                    length: f64::NAN,
                    grid_length: f64::NAN,
                    replans: 0,
                    joint_segments: 0,
                    grid_no_motion: false,
                    reason: e.to_string(),
                },
            }
        })
        .collect()
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// The times over every query of every set.
fn report_totals(rows: &[Row]) {
    let mut t: Vec<f64> = rows.iter().map(|r| r.seconds).collect();
    let (med, p95, max) = (
        percentile(&mut t, 0.5),
        percentile(&mut t, 0.95),
        percentile(&mut t, 1.0),
    );
    let found = rows.iter().filter(|r| r.found).count();
    let proved = rows.iter().filter(|r| r.grid_no_motion).count();
    println!(
        "| all sets | {} | {proved} | {found} of {} | | {med:.3} | {p95:.3} | {max:.3} | | | |",
        rows.len(),
        rows.len() - proved
    );
}

fn report(name: &str, rows: &[Row]) {
    let found = rows.iter().filter(|r| r.found).count();
    let valid = rows.iter().filter(|r| r.valid).count();
    let mut t: Vec<f64> = rows.iter().map(|r| r.seconds).collect();
    let (med, p95, max) = (
        percentile(&mut t, 0.5),
        percentile(&mut t, 0.95),
        percentile(&mut t, 1.0),
    );
    let ratio: Vec<f64> = rows
        .iter()
        .filter(|r| r.found && r.grid_length > 0.0)
        .map(|r| r.length / r.grid_length)
        .collect();
    let mut ratio_s = ratio.clone();
    let ratio_med = if ratio_s.is_empty() {
        "–".to_string()
    } else {
        format!("{:.2}", percentile(&mut ratio_s, 0.5))
    };
    let replans: usize = rows.iter().map(|r| r.replans).sum();
    let with_joint = rows.iter().filter(|r| r.joint_segments > 0).count();
    let proved = rows.iter().filter(|r| r.grid_no_motion).count();
    println!(
        "| {name} | {} | {proved} | {found} of {} | {valid} | {med:.3} | {p95:.3} | {max:.3} | {ratio_med} | {replans} | {with_joint} |",
        rows.len(),
        rows.len() - proved
    );
    for (k, r) in rows
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.valid && !r.grid_no_motion)
    {
        println!(
            "|   query {k}: {} after {:.2} s | | | | | | | | | | |",
            r.reason, r.seconds
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let pairs: usize = args
        .iter()
        .position(|a| a == "--pairs")
        .and_then(|k| args.get(k + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    println!(
        "machine: {} logical CPUs, rayon threads {}",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        rayon::current_num_threads()
    );
    println!();
    println!(
        "| set | queries | no motion (grid) | found (of the rest) | valid | median s | p95 s | max s | length / grid route (median) | replans (sum) | queries with joint segments |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let options = workspace::Options::default();
    let robot = Robot::default();
    let lift = lift_scene(&robot);
    let ws = workspace::compute(&robot, &lift.slice, &options).expect("lift");
    let mut all: Vec<Row> = Vec::new();
    let mut set = |name: &str, rows: Vec<Row>| {
        report(name, &rows);
        all.extend(rows);
    };
    set(
        "lift scene (Example 1, p_z ∈ [−t, t])",
        grid_set(&robot, &ws, pairs, 1, &lift_draw, Some(1)),
    );
    let compact = Robot::from_file("assets/robot/compact75.toml".as_ref()).expect("compact75");
    let lift = lift_scene(&compact);
    let ws = workspace::compute(&compact, &lift.slice, &options).expect("compact lift");
    set(
        "compact75 lifted",
        grid_set(&compact, &ws, pairs, 2, &lift_draw, Some(1)),
    );
    let stack =
        Scene::from_file("assets/scenes/perpendicular_sweep_x.toml".as_ref()).expect("stack");
    let ws = workspace::compute(&robot, &stack.slice, &options).expect("stack");
    let sweep = stack.slice.sweep.expect("a stack");
    let layers = stack.slice.grid.layers;
    let draw = move |rng: &mut SmallRng| {
        let one = |rng: &mut SmallRng| Target {
            position: Vector3::new(
                rng.random_range(-80.0..80.0),
                rng.random_range(-30.0..100.0),
                -40.0,
            ),
            gamma_deg: Some(sweep.gamma_deg(rng.random_range(0..layers))),
        };
        (one(rng), one(rng))
    };
    set(
        "perpendicular_sweep_x (19-layer stack)",
        grid_set(&robot, &ws, pairs, 3, &draw, None),
    );
    set(
        "Example 2, beam 1's face to beam 2's face",
        pose_set(pairs / 2, 4),
    );
    report_totals(&all);
}
