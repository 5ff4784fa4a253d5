//! How often the fast method misses a node that the paper's Monte Carlo
//! finds: both methods with the same seed, over a range of seeds.
//!
//! `cargo run --release --example agreement [-- --example 1 --grid 41x26 --seeds 64 --local-samples 100]`
//!
//! Prints one line per seed with a miss, then the totals: nodes Monte Carlo
//! finds that the fast method misses, and nodes the fast method finds that
//! Monte Carlo misses, over all seeds and branches.

use hyrecro::Robot;
use hyrecro::workspace::scene::Scene;
use hyrecro::workspace::{self, Method, Options};

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|k| args.get(k + 1).cloned())
}

fn main() {
    let example: u8 = arg("--example").map_or(1, |s| s.parse().expect("--example N"));
    let grid = arg("--grid").unwrap_or_else(|| "41x26".into());
    let (nx, ny) = grid
        .split_once('x')
        .map(|(a, b)| {
            (
                a.parse().expect("--grid NXxNY"),
                b.parse().expect("--grid NXxNY"),
            )
        })
        .expect("--grid NXxNY");
    let seeds: u64 = arg("--seeds").map_or(64, |s| s.parse().expect("--seeds N"));
    let defaults = Options::default();
    let local_samples = arg("--local-samples").map_or(defaults.local_samples, |s| {
        s.parse().expect("--local-samples N")
    });
    let robot = Robot::default();
    let mut scene = Scene::example(example).expect("embedded scene");
    scene.slice.grid.axes[0].n = nx;
    scene.slice.grid.axes[1].n = ny;
    println!(
        "{} at {nx}×{ny}, seeds 1..={seeds}, n_t = {}, fast --local-samples {local_samples}",
        scene.name, defaults.samples
    );
    let (mut missed, mut extra, mut seeds_with_miss) = (0, 0, 0);
    for seed in 1..=seeds {
        let options = |method| Options {
            method,
            seed,
            local_samples,
            ..Options::default()
        };
        let mc = workspace::compute(&robot, &scene.slice, &options(Method::MonteCarlo))
            .expect("workspace");
        let fast =
            workspace::compute(&robot, &scene.slice, &options(Method::Fast)).expect("workspace");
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
        "over {seeds} seeds: Monte Carlo-only nodes {missed} (in {seeds_with_miss} seeds), fast-only nodes {extra}"
    );
}
