//! How often the fast method misses a node that the paper's Monte Carlo
//! finds: both methods with the same seed, over a range of seeds.
//!
//! `cargo run --release --example agreement [-- --example 1 --grid 41x26 --seeds 64 --local-samples 100]`
//!
//! Prints one line per seed with a miss, then the totals: nodes Monte Carlo
//! finds that the fast method misses, and nodes the fast method finds that
//! Monte Carlo misses, over all seeds and branches.

use clap::Parser;
use hyrecro::{Method, Options, Robot, Scene, compute};

/// Misses of the fast method against Monte Carlo over many seeds.
#[derive(Debug, Parser)]
struct Args {
    /// The paper's Example 1 or 2, or 3 (four branches).
    #[arg(long, default_value_t = 1)]
    example: u8,
    /// Nodes per free axis, NXxNY.
    #[arg(long, default_value = "41x26")]
    grid: String,
    /// Seeds 1..=N.
    #[arg(long, default_value_t = 64)]
    seeds: u64,
    /// The fast method's local-search budget.
    #[arg(long, default_value_t = Options::default().local_samples)]
    local_samples: usize,
}

fn main() {
    let args = Args::parse();
    let (nx, ny) = args
        .grid
        .split_once('x')
        .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        .expect("--grid NXxNY");
    let robot = Robot::default();
    let mut scene = Scene::example(args.example).expect("embedded scene");
    scene.slice.grid.axes[0].n = nx;
    scene.slice.grid.axes[1].n = ny;
    let defaults = scene.options();
    println!(
        "{} at {nx}×{ny}, seeds 1..={}, n_t = {}, fast --local-samples {}",
        scene.name, args.seeds, defaults.samples, args.local_samples
    );
    let (mut missed, mut extra, mut seeds_with_miss) = (0, 0, 0);
    for seed in 1..=args.seeds {
        let options = |method| {
            let mut o = defaults.clone();
            o.method = method;
            o.seed = seed;
            o.local_samples = args.local_samples;
            o
        };
        let mc = compute(&robot, &scene.slice, &options(Method::MonteCarlo)).expect("workspace");
        let fast = compute(&robot, &scene.slice, &options(Method::Fast)).expect("workspace");
        let mut seed_missed = 0;
        for (bm, bf) in mc.branches.iter().zip(&fast.branches) {
            let m: Vec<usize> = bm.reachable.difference(&bf.reachable).iter().collect();
            if !m.is_empty() {
                println!("seed {seed} {}: fast misses nodes {m:?}", bm.branch.label());
            }
            seed_missed += m.len();
            extra += bf.reachable.difference(&bm.reachable).count();
        }
        missed += seed_missed;
        seeds_with_miss += usize::from(seed_missed > 0);
    }
    println!(
        "over {} seeds: Monte Carlo-only nodes {missed} (in {seeds_with_miss} seeds), fast-only nodes {extra}",
        args.seeds
    );
}
