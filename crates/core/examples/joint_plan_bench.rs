//! The joint-space planner (`motion::plan_postures`) on seeded random
//! queries in Example 2's structure (beam 1 under foot A, beam 2
//! perpendicular to it), three sets of N each:
//!
//! - `beam 1 → beam 2`: foot B from a pose just above beam 1's top face
//!   (R = I) to a pose just off beam 2's face (R = Rz(90°)), the quarter
//!   turn between them;
//! - `over a wall`: Example 2 with a wall across beam 1 (x ∈ [33, 37],
//!   15 cm high, 60 cm deep): foot B from one side of it to the other on
//!   beam 1's top (R = I);
//! - `over a 60 cm wall`: the same with a wall 60 cm high and 200 cm deep
//!   (from its low side to its far side);
//! - `random postures`: a random feasible start posture to the pose (by
//!   forward kinematics) of another random feasible posture.
//!
//! Prints a row per set: success rate, median and p95 planning time
//! (pose sets, search, shortcutting), path length in joint space (the sum
//! of the stance's max-norm distances, in continuity steps of 10° / 1 cm),
//! postures returned, iterations, and the share of the nearest-neighbour
//! scans in the time;
//! with `-v`, one line per query.
//!
//! ```text
//! cargo run --release -p hyrecro-core --example joint_plan_bench -- [N] [SEED] [-v] [--no-sweep]
//! ```
//!
//! `--no-sweep`: edges checked at the continuity steps alone (`sweep =
//! None`), for comparison.
//!
//! N (default 20) queries per set whose poses have a feasible posture
//! (others are drawn again and counted). Budget per query: the planner's
//! default (`JointPlanOptions::default()`): 20 000 iterations, no time
//! limit, extensions of 4 steps, edges checked every step and every 1 cm
//! of the boxes' motion, 300 shortcut attempts; seed = the query's index.

use std::hint::black_box;
use std::time::Instant;

use hyrecro_core::collision::Obb;
use hyrecro_core::motion::{
    JointOutcome, JointPlanOptions, PoseSetOptions, Space, StanceSpace, Start, plan_postures,
    pose_postures,
};
use hyrecro_core::structure::{Beam, Structure};
use hyrecro_core::{Pose, Posture, Robot, Scene, forward};
use nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// A pose of foot B: position (cm) and rotation about z_A (degrees).
fn pose(p: Vector3<f64>, about_z_deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(p),
        Rotation3::from_axis_angle(&Vector3::z_axis(), about_z_deg.to_radians()),
    )
}

/// Foot B just above beam 1's top face (y = −2: foot B's sole at p_y − 2),
/// its pivot at x in `xs`.
fn near_beam_1(rng: &mut SmallRng, xs: std::ops::Range<f64>) -> Pose {
    let p = Vector3::new(
        rng.random_range(xs),
        rng.random_range(0.3..3.0),
        rng.random_range(-3.0..3.0),
    );
    pose(p, 0.0)
}

/// Foot B just off beam 2's face x = 67 (R = Rz(90°): the sole at p_x + 2).
fn near_beam_2(rng: &mut SmallRng) -> Pose {
    let p = Vector3::new(
        rng.random_range(61.5..64.5),
        rng.random_range(10.0..60.0),
        rng.random_range(-3.0..3.0),
    );
    pose(p, 90.0)
}

/// Example 2's beams and a wall across beam 1 (x ∈ [33, 37]) of `height`
/// and `depth` (cm).
fn walled(robot: &Robot, height: f64, depth: f64) -> Structure {
    let mut beams = Scene::example(2).expect("embedded scene").slice.beams;
    beams.push(Beam {
        name: "wall".into(),
        centre: Vector3::new(35.0, -2.0 + 0.5 * height, 0.0),
        size: Vector3::new(4.0, height, depth),
        rotation: Rotation3::identity(),
        collide: true,
        support: false,
    });
    let foot_a = Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity());
    Structure::new(&beams, &foot_a).expect("the walled structure")
}

/// A random feasible posture of the stance (rejection sampling).
fn feasible_posture(space: &StanceSpace, rng: &mut SmallRng) -> Posture {
    loop {
        let q = space.sample(rng);
        if space.is_valid(&q) {
            return q;
        }
    }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Draws a query: the start, the goal pose.
type Draw = Box<dyn Fn(&StanceSpace, &mut SmallRng) -> (Start, Pose)>;

/// What a set of queries gave.
#[derive(Default)]
struct Tally {
    found: usize,
    redrawn: usize,
    times: Vec<f64>,
    lengths: Vec<f64>,
    postures: Vec<f64>,
    iterations: Vec<f64>,
    total_time: f64,
    scanned: u64,
}

fn fmt(v: &Vector3<f64>) -> String {
    format!("({:6.1},{:6.1},{:5.1})", v.x, v.y, v.z)
}

/// Runs `n` queries drawn by `draw` (start, goal pose) among `structure`.
fn run_set(
    robot: &Robot,
    structure: &Structure,
    n: usize,
    rng: &mut SmallRng,
    verbose: bool,
    draw: &Draw,
    options: JointPlanOptions,
) -> Tally {
    let space = StanceSpace::new(robot, structure, options.bound);
    let probe = PoseSetOptions {
        size: 1,
        ..options.pose_set
    };
    let has = |p: &Pose| pose_postures(&space, p, &probe, 0, "goal").is_ok();
    let mut tally = Tally::default();
    let mut k = 0;
    while k < n {
        let (start, goal) = draw(&space, rng);
        if !has(&goal) || matches!(&start, Start::Pose(p) if !has(p)) {
            tally.redrawn += 1;
            continue;
        }
        let opts = JointPlanOptions {
            seed: k as u64,
            ..options
        };
        let plan = plan_postures(robot, structure, &start, &goal, &opts).expect("valid options");
        let t = plan.total_time.as_secs_f64();
        tally.total_time += t;
        tally.scanned += plan.stats.nearest_scanned;
        let from = match &start {
            Start::Pose(p) => p.translation.vector,
            Start::Postures(q) => forward(robot, &q[0]).translation.vector,
            _ => unreachable!("the bench makes these two"),
        };
        let nodes = plan.stats.start_nodes + plan.stats.goal_nodes;
        let head = format!(
            "{k:>4} {} → {} {t:>8.3} s {:>6} iterations {nodes:>6} nodes",
            fmt(&from),
            fmt(&goal.translation.vector),
            plan.stats.iterations
        );
        match &plan.outcome {
            JointOutcome::Found(path) => {
                tally.found += 1;
                tally.times.push(t);
                tally.lengths.push(path.length);
                tally.postures.push(path.steps.len() as f64);
                tally.iterations.push(plan.stats.iterations as f64);
                if verbose {
                    println!(
                        "{head}  length {:6.1} ({} steps)",
                        path.length,
                        path.steps.len()
                    );
                }
            }
            JointOutcome::NotFound(why) if verbose => println!("{head}  not found: {why}"),
            _ => {}
        }
        k += 1;
    }
    for v in [
        &mut tally.times,
        &mut tally.lengths,
        &mut tally.postures,
        &mut tally.iterations,
    ] {
        v.sort_by(f64::total_cmp);
    }
    tally
}

/// Seconds per stance distance (the nearest-neighbour scans' unit of work).
fn seconds_per_distance(space: &StanceSpace) -> f64 {
    let mut rng = SmallRng::seed_from_u64(9);
    let points: Vec<Posture> = (0..1024).map(|_| space.sample(&mut rng)).collect();
    let q = points[0];
    let rounds = 2000;
    let clock = Instant::now();
    let mut sum = 0.0;
    for _ in 0..rounds {
        for p in &points {
            sum += space.distance(black_box(p), black_box(&q));
        }
    }
    black_box(sum);
    clock.elapsed().as_secs_f64() / (rounds * points.len()) as f64
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let mut options = JointPlanOptions::default();
    if args.iter().any(|a| a == "--no-sweep") {
        options.sweep = None;
    }
    let numbers: Vec<u64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let n = numbers.first().map_or(20, |&v| v as usize);
    let seed = numbers.get(1).copied().unwrap_or(1);
    let robot = Robot::default();
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let example = Scene::example(2).expect("embedded scene").slice.beams;
    let plain = Structure::new(&example, &foot_a).expect("Example 2's beams");
    let wall = walled(&robot, 15.0, 60.0);
    let high = walled(&robot, 60.0, 200.0);
    let per_distance = seconds_per_distance(&StanceSpace::new(
        &robot,
        &plain,
        JointPlanOptions::default().bound,
    ));
    let sets: [(&str, &Structure, Draw); 4] = [
        (
            "beam 1 → beam 2",
            &plain,
            Box::new(|_, rng| {
                let s = near_beam_1(rng, 15.0..60.0);
                (Start::Pose(s), near_beam_2(rng))
            }),
        ),
        (
            "over a wall",
            &wall,
            Box::new(|_, rng| {
                let (a, b) = (near_beam_1(rng, 12.0..30.0), near_beam_1(rng, 40.0..62.0));
                if rng.random::<bool>() {
                    (Start::Pose(a), b)
                } else {
                    (Start::Pose(b), a)
                }
            }),
        ),
        (
            "over a 60 cm wall",
            &high,
            Box::new(|_, rng| {
                let (a, b) = (near_beam_1(rng, 12.0..30.0), near_beam_1(rng, 40.0..62.0));
                (Start::Pose(a), b)
            }),
        ),
        (
            "random postures",
            &plain,
            Box::new(|space, rng| {
                let s = feasible_posture(space, rng);
                let g = feasible_posture(space, rng);
                (Start::Postures(vec![s]), forward(space.robot(), &g))
            }),
        ),
    ];
    let mut rows = Vec::new();
    for (name, structure, draw) in &sets {
        if verbose {
            println!("{name}:");
        }
        let mut rng = SmallRng::seed_from_u64(seed);
        let t = run_set(&robot, structure, n, &mut rng, verbose, draw, options);
        rows.push((name, t));
    }
    println!(
        "Example 2's structure; budget per query: {} iterations, no time limit; sweep {:?} cm; N = {n} per set, seed {seed}",
        options.budget.max_iterations, options.sweep
    );
    println!(
        "| queries | found | median time (s) | p95 time (s) | median length (steps) | p95 length | median postures | median iterations | p95 iterations | nearest-neighbour share | redrawn |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, t) in &rows {
        let share = t.scanned as f64 * per_distance / t.total_time.max(1e-12);
        println!(
            "| {name} | {}/{n} | {:.3} | {:.3} | {:.1} | {:.1} | {:.0} | {:.0} | {:.0} | {:.2} % | {} |",
            t.found,
            quantile(&t.times, 0.5),
            quantile(&t.times, 0.95),
            quantile(&t.lengths, 0.5),
            quantile(&t.lengths, 0.95),
            quantile(&t.postures, 0.5),
            quantile(&t.iterations, 0.5),
            quantile(&t.iterations, 0.95),
            100.0 * share,
            t.redrawn
        );
    }
    println!(
        "(a stance distance costs {:.1} ns; the share is the nodes scanned times that over the planning time)",
        1e9 * per_distance
    );
}
