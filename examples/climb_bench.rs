//! `hyrecro climb` on the shipped structures, against a baseline that
//! picks footholds at random with the same budget of emptiness tests.
//!
//!     cargo run --release --example climb_bench              # 20 seeds per structure
//!     cargo run --release --example climb_bench -- --seeds 5
//!     cargo run --release --example climb_bench -- --targets # issue 31's (10 seeds)
//!
//! The planner: steps, beams visited, planning time, footholds, pairs
//! tested, motions planned and failed (seed 1, and the success rate over
//! the seeds). The baseline: from the start stance, repeatedly move a
//! random foot to a random candidate foothold within reach that the
//! emptiness test accepts (no motion planned), until a foot stands on the
//! goal beam or it has used as many tests as the planner did on that seed
//! (or 16 steps); success rate and time over the same seeds.

use std::time::Instant;

#[path = "climb_bench/targets.rs"]
mod targets;

use hyrecro::Robot;
use hyrecro::climbing::{
    ClimbOptions, ClimbOutcome, ClimbStructure, Goal, candidate_footholds, climb, relative_pose,
    structure_in,
};
use hyrecro::workspace::reachable_at;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// The random baseline: true when it reached the goal within `tests`.
fn baseline(
    robot: &Robot,
    s: &ClimbStructure,
    options: &ClimbOptions,
    tests: usize,
    seed: u64,
) -> bool {
    let holds = candidate_footholds(robot, s, &options.lattice);
    let poses: Vec<_> = holds.iter().map(|h| h.pose(robot, &s.beams)).collect();
    let Goal::Beam(goal) = s.goal else {
        return false;
    };
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut stance = [0usize, 1usize];
    let mut used = 0;
    for _ in 0..16 {
        if stance.iter().any(|&i| holds[i].beam == goal) {
            return true;
        }
        let moving = rng.random_range(0..2);
        let fixed = stance[1 - moving];
        loop {
            if used >= tests {
                return false;
            }
            let j = rng.random_range(0..holds.len());
            if stance.contains(&j)
                || (poses[j].translation.vector - poses[fixed].translation.vector).norm() > 130.0
            {
                continue;
            }
            used += 1;
            let Ok(st) = structure_in(robot, &poses[fixed], &s.beams) else {
                continue;
            };
            let rel = relative_pose(&poses[fixed], &poses[j]);
            if reachable_at(robot, &st, &rel, options.samples, seed ^ used as u64).is_some() {
                stance[moving] = j;
                break;
            }
        }
    }
    stance.iter().any(|&i| holds[i].beam == goal)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|k| args.get(k + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    if args.iter().any(|a| a == "--targets") {
        targets::run(if args.iter().any(|a| a == "--seeds") {
            seeds
        } else {
            10
        });
        return;
    }
    let robot = Robot::default();
    println!(
        "machine: {} logical CPUs; {seeds} seeds per structure; default lattice (5 cm, 90°), 500 samples per test",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!();
    println!(
        "| structure | steps (seed 1) | beams visited | footholds | pairs tested (proved) | motions (failed) | planner: found, median s, max s | random baseline: found, median s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for name in ["example2", "warren_truss", "tower"] {
        let path = format!("assets/structures/{name}.toml");
        let mut s = ClimbStructure::from_file(path.as_ref(), &robot).expect("structure");
        // The geometry alone: the shipped robot holds none of these under
        // the files' gravity (docs/benchmarks.md, "Climbs under gravity").
        s.beams = s.beams.with_gravity(None);
        let mut first = None;
        let (mut found, mut times) = (0, Vec::new());
        let (mut base_found, mut base_times) = (0, Vec::new());
        for seed in 1..=seeds {
            let mut options = ClimbOptions::default();
            options.seed = seed;
            options.motion.joint.seed = seed;
            let c = climb(&robot, &s, &options).expect("climb");
            if c.outcome == ClimbOutcome::Found {
                found += 1;
            }
            times.push(c.time_s);
            let clock = Instant::now();
            if baseline(&robot, &s, &options, c.footholds_tried, seed) {
                base_found += 1;
            }
            base_times.push(clock.elapsed().as_secs_f64());
            if first.is_none() {
                first = Some(c);
            }
        }
        let c = first.expect("one seed");
        let mut beams: Vec<&str> = Vec::new();
        for h in s.start.iter().chain(c.steps.iter().map(|st| &st.to)) {
            if !beams.contains(&s.beams[h.beam].name.as_str()) {
                beams.push(&s.beams[h.beam].name);
            }
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let max = times.iter().copied().fold(0.0, f64::max);
        println!(
            "| {name} | {} | {} | {} | {} ({}) | {} ({}) | {found}/{seeds}, {:.2}, {max:.2} | {base_found}/{seeds}, {:.2} |",
            c.steps.len(),
            beams.join(", "),
            c.footholds,
            c.footholds_tried,
            c.footholds_proved,
            c.motions_planned,
            c.motions_failed,
            median(&mut times),
            median(&mut base_times)
        );
    }
}
