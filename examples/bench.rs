//! Benchmark: the paper's Monte Carlo (n_t = 5000) against the fast method
//! on Examples 1 and 2 at 200×200, in the same run, plus memory.
//!
//! `cargo run --release --example bench [-- --grid 200 --samples 5000 --seed 1 --local-samples 100 --3d N]`
//!
//! Prints a Markdown table: wall time (medians over three rounds of three
//! fast runs and one Monte Carlo run, interleaved; every run of a method has
//! the same seed and result), nodes reachable per branch, nodes found by one
//! method and not the other, and the speed ratio; then the structure's cost and
//! the certified method beside the other two (Examples 1, 2 and the case-1
//! scene, one run each: times, proved, undecided pairs), and the cost of
//! statics under gravity (`bench/gravity.rs`). With `--3d N`
//! it also computes a 3D slice of Example 1 (N³ nodes, p_z ∈ [−40, 40]) with
//! the fast method and prints its time, the engine's memory estimate and the
//! process's peak resident memory.

use std::time::Instant;

#[path = "bench/gravity.rs"]
mod gravity;

use clap::Parser;
use hyrecro::workspace::Axis;
use hyrecro::workspace::memory_estimate;
use hyrecro::{Method, Options, Robot, Scene, Workspace, compute};

/// Monte Carlo against the fast method, in the same run.
#[derive(Debug, Parser)]
struct Args {
    /// Nodes per axis of the 2D slices (N×N).
    #[arg(long, default_value_t = 200)]
    grid: usize,
    /// n_t, Monte Carlo's samples per (node, branch).
    #[arg(long, default_value_t = Options::default().samples)]
    samples: usize,
    /// The seed of both methods.
    #[arg(long, default_value_t = Options::default().seed)]
    seed: u64,
    /// The fast method's local-search budget.
    #[arg(long, default_value_t = Options::default().local_samples)]
    local_samples: usize,
    /// Also a 3D slice of Example 1 with N³ nodes (fast method, memory).
    #[arg(long = "3d", value_name = "N")]
    three_d: Option<usize>,
    /// First (so that the peak resident memory is its own): Example 1
    /// swept about z over a full turn in N layers at the --grid
    /// resolution, fast method, robot alone and with the beam.
    #[arg(long, value_name = "LAYERS")]
    stack: Option<usize>,
    /// Only the gravity tables (statics' cost, the tower under gravity).
    #[arg(long)]
    gravity_only: bool,
}

/// The orientation stack: Example 1 swept about z over [−180°, 180°) in
/// `layers` layers, the robot alone then with the beam, medians of three
/// runs each, with the engine's estimate and the peak resident memory.
fn stack_cost(robot: &Robot, args: &Args, layers: usize) {
    use hyrecro::workspace::Sweep;
    let n = args.grid;
    let scene = Scene::example(1).expect("embedded scene");
    let sweep =
        Sweep::new(nalgebra::Vector3::z(), -180.0, 180.0, layers, "--stack").expect("sweep");
    println!("\n## Orientation stack: Example 1 swept about z, {n}×{n}×{layers}\n");
    println!(
        "| structure | time (s), median of 3 | of which branch changes (s) | engine estimate (MiB) | peak RSS after (MiB) | reachable per branch | branch changes |"
    );
    println!("|---|---|---|---|---|---|---|");
    for with_beam in [false, true] {
        let mut slice = if with_beam {
            scene.slice.clone()
        } else {
            scene.slice.without_structure()
        };
        slice.grid.axes[0].n = n;
        slice.grid.axes[1].n = n;
        let slice = slice.with_sweep(Some(sweep));
        let mut times = Vec::new();
        let mut without_changes = Vec::new();
        let mut last = None;
        for _ in 0..3 {
            let options = {
                let mut o = Options::default();
                o.seed = args.seed;
                o.local_samples = args.local_samples;
                o
            };
            let start = Instant::now();
            let ws = compute(robot, &slice, &options).expect("stack");
            times.push(start.elapsed().as_secs_f64());
            let start = Instant::now();
            compute(robot, &slice, &{
                let mut o = options;
                o.branch_change_samples = 0;
                o
            })
            .expect("stack");
            without_changes.push(start.elapsed().as_secs_f64());
            last = Some(ws);
        }
        let ws = last.expect("a run");
        let (t, t0) = (median(&mut times), median(&mut without_changes));
        println!(
            "| {} | {t:.2} | {:.2} | {} | {:.0} | {:?} | {} |",
            if with_beam {
                "the beam"
            } else {
                "none (robot alone)"
            },
            (t - t0).max(0.0),
            memory_estimate(&ws.slice.grid, ws.branches.len(), !ws.structure.is_empty()) >> 20,
            peak_rss_mib().unwrap_or(f64::NAN),
            ws.branches
                .iter()
                .map(|b| b.reachable.count())
                .collect::<Vec<_>>(),
            ws.branch_changes.len()
        );
    }
}

fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn run(robot: &Robot, scene: &Scene, method: Method, args: &Args) -> (Workspace, f64) {
    let options = {
        let mut o = Options::default();
        o.method = method;
        o.samples = args.samples;
        o.seed = args.seed;
        o.local_samples = args.local_samples;
        o
    };
    let start = Instant::now();
    let ws = compute(robot, &scene.slice, &options).expect("workspace");
    (ws, start.elapsed().as_secs_f64())
}

/// Rounds of the benchmark per scene: each runs the fast method
/// [`FAST_PER_ROUND`] times, then Monte Carlo once; the table shows medians.
const ROUNDS: usize = 3;

/// Fast runs per round.
const FAST_PER_ROUND: usize = 3;

/// The certified method beside the other two (`docs/certified.md`): the
/// robot alone on Examples 1, 2 and the case-1 scene, each method once in
/// the same run; the undecided pairs as a share of all (node, branch)
/// pairs.
fn certified_cost(robot: &Robot, args: &Args) {
    println!(
        "\n| scene | Monte Carlo (s) | fast (s) | certified (s) | proved unreachable | undecided pairs | of all pairs |"
    );
    println!("|---|---|---|---|---|---|---|");
    for example in [1u8, 2, 3] {
        let mut scene = Scene::example(example).expect("embedded scene");
        scene.slice = scene.slice.without_structure();
        scene.slice.grid.axes[0].n = args.grid;
        scene.slice.grid.axes[1].n = args.grid;
        let (_, t_mc) = run(robot, &scene, Method::MonteCarlo, args);
        let (_, t_fast) = run(robot, &scene, Method::Fast, args);
        let (ws, t_cert) = run(robot, &scene, Method::Certified, args);
        let proofs = ws.branches.iter().filter_map(|b| b.proof);
        let (proved, undecided) =
            proofs.fold((0, 0), |(p, u), c| (p + c.unreachable, u + c.undecided));
        let pairs = ws.slice.grid.len() * ws.branches.len();
        println!(
            "| {} | {t_mc:.2} | {t_fast:.3} | {t_cert:.2} | {proved} | {undecided} | {:.3} % |",
            scene.name,
            100.0 * undecided as f64 / pairs as f64
        );
    }
}

/// The structure's cost: the fast method on Examples 1 and 2 with the
/// scene's beams as obstacles (the robot alone first, then the structure:
/// what `hyrecro workspace` runs) against the robot alone, interleaved.
fn structure_cost(robot: &Robot, args: &Args) {
    println!(
        "\n| scene | fast, robot alone (s) | fast, with the structure (s) | ratio | reachable alone | reachable with the structure | closed by the structure |"
    );
    println!("|---|---|---|---|---|---|---|");
    for example in [1u8, 2] {
        let mut scene = Scene::example(example).expect("embedded scene");
        scene.slice.grid.axes[0].n = args.grid;
        scene.slice.grid.axes[1].n = args.grid;
        let alone = Scene {
            slice: scene.slice.without_structure(),
            ..scene.clone()
        };
        let (mut t_alone, mut t_with) = (Vec::new(), Vec::new());
        let (mut ws_alone, mut ws_with) = (None, None);
        for _ in 0..ROUNDS * FAST_PER_ROUND {
            let (ws, t) = run(robot, &alone, Method::Fast, args);
            t_alone.push(t);
            ws_alone.get_or_insert(ws);
            let (ws, t) = run(robot, &scene, Method::Fast, args);
            t_with.push(t);
            ws_with.get_or_insert(ws);
        }
        let (a, w) = (ws_alone.expect("a run"), ws_with.expect("a run"));
        let count = |ws: &Workspace| {
            ws.branches
                .iter()
                .map(|b| b.reachable.count())
                .sum::<usize>()
        };
        let closed: usize = w
            .branches
            .iter()
            .map(|b| b.closed_by_structure.count())
            .sum();
        let (ta, tw) = (median(&mut t_alone), median(&mut t_with));
        println!(
            "| {} | {ta:.4} | {tw:.4} | {:.2}× | {} | {} | {closed} |",
            scene.name,
            tw / ta,
            count(&a),
            count(&w)
        );
    }
}

fn median(times: &mut [f64]) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let args = Args::parse();
    let (n, samples, seed) = (args.grid, args.samples, args.seed);
    let robot = Robot::default();
    println!(
        "machine: {} logical CPUs ({}), rayon threads {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(
                |c| c.lines().find(|l| l.starts_with("model name")).map(|l| l
                    .split(':')
                    .nth(1)
                    .unwrap_or("")
                    .trim()
                    .to_string())
            )
            .unwrap_or_else(|| "unknown CPU".into()),
        rayon::current_num_threads()
    );
    if args.gravity_only {
        gravity::gravity_cost(&robot, n, seed);
        gravity::climb_cost();
        return;
    }
    if let Some(layers) = args.stack {
        stack_cost(&robot, &args, layers);
        println!();
    }
    println!("grid {n}×{n}, Monte Carlo n_t = {samples}, seed {seed}\n");
    println!(
        "| scene | branch | monte-carlo reachable | fast reachable | MC only | fast only | MC time (s) | fast time (s) | speed-up |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for example in [1u8, 2] {
        // The paper's setting: the robot alone (the beams are drawn only).
        let mut scene = Scene::example(example).expect("embedded scene");
        scene.slice = scene.slice.without_structure();
        scene.slice.grid.axes[0].n = n;
        scene.slice.grid.axes[1].n = n;
        // A shared machine has slow moments: interleave ROUNDS rounds of
        // (FAST_PER_ROUND fast runs, one Monte Carlo run) and compare the
        // medians. Every run of a method gives the same result (same seed).
        let mut fast_times = Vec::new();
        let mut mc_times = Vec::new();
        let (mut fast, mut mc) = (None, None);
        for _ in 0..ROUNDS {
            for _ in 0..FAST_PER_ROUND {
                let (ws, t) = run(&robot, &scene, Method::Fast, &args);
                fast_times.push(t);
                fast.get_or_insert(ws);
            }
            let (ws, t) = run(&robot, &scene, Method::MonteCarlo, &args);
            mc_times.push(t);
            mc.get_or_insert(ws);
        }
        let (fast, mc) = (fast.expect("a fast run"), mc.expect("a Monte Carlo run"));
        let (t_fast, t_mc) = (median(&mut fast_times), median(&mut mc_times));
        for (b_mc, b_fast) in mc.branches.iter().zip(&fast.branches) {
            let mc_only = b_mc.reachable.difference(&b_fast.reachable).count();
            let fast_only = b_fast.reachable.difference(&b_mc.reachable).count();
            println!(
                "| {} | {} | {} | {} | {} | {} | {:.3} | {:.4} | {:.0}× |",
                scene.name,
                b_mc.branch.label(),
                b_mc.reachable.count(),
                b_fast.reachable.count(),
                mc_only,
                fast_only,
                t_mc,
                t_fast,
                t_mc / t_fast
            );
        }
    }
    structure_cost(&robot, &args);
    gravity::gravity_cost(&robot, n, seed);
    gravity::climb_cost();
    certified_cost(&robot, &args);
    if let Some(n3) = args.three_d {
        let mut scene = Scene::example(1).expect("embedded scene");
        scene.slice.grid.axes[0].n = n3;
        scene.slice.grid.axes[1].n = n3;
        scene.slice.grid.axes[2] = Axis {
            min: -40.0,
            max: 40.0,
            n: n3,
        };
        let before = peak_rss_mib().unwrap_or(0.0);
        let (ws, t) = run(&robot, &scene, Method::Fast, &args);
        let reach: Vec<usize> = ws.branches.iter().map(|b| b.reachable.count()).collect();
        println!(
            "\n3D slice of Example 1, {n3}³ nodes, fast: {t:.1} s, reachable per branch {reach:?}, \
             engine estimate {} MiB, peak RSS {:.0} MiB (before: {before:.0} MiB)",
            memory_estimate(&ws.slice.grid, ws.branches.len(), !ws.structure.is_empty()) >> 20,
            peak_rss_mib().unwrap_or(f64::NAN)
        );
    }
}
