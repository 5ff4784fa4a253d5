//! Benchmark of the certified method (`docs/certified.md`): in the same run
//! and on the same grid, the paper's Monte Carlo (n_t = 5000), the fast
//! method and the certified method on Examples 1, 2 and the case-1 scene
//! (the robot alone, as in the paper's figures); then the undecided count
//! as a function of the width limit.
//!
//! `cargo run --release --example certified_bench [-- --grid 200x200 --examples 1,2,3 --widths 0.05,0.2,1]`
//!
//! Prints Markdown tables: per branch the nodes Monte Carlo, fast and
//! certified reach, the pairs proved unreachable and left undecided, how
//! many nodes Monte Carlo calls unreachable are in fact reachable, how many
//! of Monte Carlo's barrier nodes are proven (every unreachable face
//! neighbour on the branch proved unreachable), and each method's time.

use std::time::Instant;

use clap::Parser;
use hyrecro::{Method, Options, Robot, Scene, Workspace, compute};

/// Monte Carlo, fast and certified in the same run.
#[derive(Debug, Parser)]
struct Args {
    /// Grid NXxNY of the 2D slices (the paper's 200×200 by default).
    #[arg(long, default_value = "200x200")]
    grid: String,
    /// The examples (1, 2: the paper's; 3: the case-1 scene).
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    examples: Vec<u8>,
    /// Width limits (degrees / cm) of the undecided-versus-width table.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.2,1")]
    widths: Vec<f64>,
    /// n_t, Monte Carlo's samples per (node, branch).
    #[arg(long, default_value_t = 5000)]
    samples: usize,
}

fn timed(robot: &Robot, scene: &Scene, options: &Options) -> (Workspace, f64) {
    let start = Instant::now();
    let ws = compute(robot, &scene.slice, options).expect("the scene computes");
    (ws, start.elapsed().as_secs_f64())
}

fn main() {
    let args = Args::parse();
    let dims: Vec<usize> = args
        .grid
        .split('x')
        .map(|s| s.parse().expect("grid NXxNY"))
        .collect();
    let robot = Robot::default();
    println!(
        "grid {}×{}, Monte Carlo n_t = {}, seed 1, rayon threads {}\n",
        dims[0],
        dims[1],
        args.samples,
        rayon::current_num_threads()
    );
    println!(
        "| scene | branch | MC reachable | fast reachable | certified reachable | proved unreachable | undecided (% of pairs) | MC-unreachable in fact reachable | MC barrier nodes proven | MC (s) | fast (s) | certified (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut scenes = Vec::new();
    for &example in &args.examples {
        let mut scene = Scene::example(example).expect("embedded scene");
        scene.slice = scene.slice.without_structure();
        scene.slice.grid.axes[0].n = dims[0];
        scene.slice.grid.axes[1].n = dims[1];
        let base = {
            let mut o = Options::default();
            o.samples = args.samples;
            o.branch_change_samples = 0;
            o
        };
        let (mc, t_mc) = timed(&robot, &scene, &{
            let mut o = base.clone();
            o.method = Method::MonteCarlo;
            o
        });
        let (fast, t_fast) = timed(&robot, &scene, &{
            let mut o = base.clone();
            o.method = Method::Fast;
            o
        });
        let (cert, t_cert) = timed(&robot, &scene, &{
            let mut o = base.clone();
            o.method = Method::Certified;
            o
        });
        let grid = &cert.slice.grid;
        let pairs = grid.len() * cert.branches.len();
        for (k, c) in cert.branches.iter().enumerate() {
            let m = &mc.branches[k];
            let proof = c.proof.expect("certified");
            let in_fact = c.reachable.difference(&m.reachable).count();
            let proven_barrier = m
                .barrier
                .iter()
                .filter(|&i| {
                    let mut all = true;
                    grid.for_each_neighbour(i, true, |n| {
                        if !m.reachable.contains(n) {
                            all &= !c.reachable.contains(n) && !c.undecided.contains(n);
                        }
                    });
                    all
                })
                .count();
            println!(
                "| {} | {} | {} | {} | {} | {} | {} ({:.3} %) | {} | {} of {} | {:.2} | {:.3} | {:.2} |",
                scene.name,
                c.branch.label(),
                m.reachable.count(),
                fast.branches[k].reachable.count(),
                c.reachable.count(),
                proof.unreachable,
                proof.undecided,
                100.0 * proof.undecided as f64 / pairs as f64,
                in_fact,
                proven_barrier,
                m.barrier.count(),
                t_mc,
                t_fast,
                t_cert
            );
        }
        scenes.push(scene);
    }
    println!("\n| scene | width limit | undecided pairs | of all pairs | boxes | certified (s) |");
    println!("|---|---|---|---|---|---|");
    for scene in &scenes {
        for &w in &args.widths {
            let options = {
                let mut o = Options::default();
                o.method = Method::Certified;
                o.branch_change_samples = 0;
                o.certify.min_width = w;
                o
            };
            let (ws, t) = timed(&robot, scene, &options);
            let undecided: usize = ws.branches.iter().map(|b| b.undecided.count()).sum();
            let boxes: u64 = ws
                .branches
                .iter()
                .map(|b| b.proof.map_or(0, |p| p.boxes))
                .sum();
            let pairs = ws.slice.grid.len() * ws.branches.len();
            println!(
                "| {} | {w} | {undecided} | {:.3} % | {boxes} | {t:.2} |",
                scene.name,
                100.0 * undecided as f64 / pairs as f64
            );
        }
    }
}
