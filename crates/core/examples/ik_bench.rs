//! ns per `BranchIk::solve` through the generic chain (`kinematics::chain`)
//! against the float IK as it was before (`src/kinematics/legacy.rs`),
//! in the same run, on the same random decisions, in case 1 and case 2:
//!
//! ```text
//! cargo run --release -p hyrecro-core --example ik_bench
//! ```
//!
//! With an argument `old` or `new`, only that one runs (for a loaded
//! machine: compare `perf stat -e instructions` of the two, which the load
//! does not disturb).

use std::hint::black_box;
use std::time::Instant;

use hyrecro_core::kinematics::{Decision, InverseKinematics, Pose};
use hyrecro_core::{Robot, forward};
use nalgebra::{Matrix3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

#[allow(dead_code)]
#[path = "../src/kinematics/legacy.rs"]
mod legacy;

/// Decisions per pose.
const DECISIONS: usize = 4_096;

/// Best of this many alternating rounds (`IK_BENCH_ROUNDS` overrides it).
const ROUNDS: usize = 15;

fn main() {
    let rounds: usize = std::env::var("IK_BENCH_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(ROUNDS);
    let robot = Robot::default();
    let mut rng = SmallRng::seed_from_u64(1);
    for (name, parallel) in [("case 1", false), ("case 2", true)] {
        // Poses by the forward kinematics of random postures (Δ = 0 for
        // case 2), and random decisions near each posture's.
        let mut poses: Vec<(Pose, Vec<Decision>)> = Vec::new();
        while poses.len() < 64 {
            let Some(mut q) = hyrecro_core::forward::sample_posture(&robot, &mut rng) else {
                continue;
            };
            if parallel {
                q.theta_b = q.theta_a;
            }
            let dvs = (0..DECISIONS)
                .map(|_| Decision {
                    phi1_b: q.phi1_b + rng.random_range(-0.3..0.3),
                    psi_b: q.psi_b + rng.random_range(-3.0..3.0),
                    alpha_b: q.phi1_b + q.phi2_b + rng.random_range(-0.3..0.3),
                })
                .collect();
            poses.push((forward(&robot, &q), dvs));
        }
        let branches: Vec<_> = poses
            .iter()
            .map(|(pose, _)| {
                let ik = InverseKinematics::new(&robot, pose);
                let branch = ik.branches()[0];
                let r: Matrix3<f64> = *pose.rotation.matrix();
                let p: Vector3<f64> = pose.translation.vector;
                let old = legacy::LegacyIk::new(
                    &r,
                    &p,
                    robot.geometry.t,
                    branch.sigma1_or_zero(),
                    branch.sigma2(),
                );
                (ik.branch(branch), old)
            })
            .collect();
        let n = (poses.len() * DECISIONS) as f64;
        let time_new = || {
            let start = Instant::now();
            let mut sum = 0.0;
            for ((new, _), (_, dvs)) in branches.iter().zip(&poses) {
                for dv in dvs {
                    if let Ok(q) = black_box(new).solve(black_box(dv)) {
                        sum += q.phi1_a + q.psi_a + q.theta_b;
                    }
                }
            }
            black_box(sum);
            start.elapsed().as_secs_f64() * 1e9 / n
        };
        let time_old = || {
            let start = Instant::now();
            let mut sum = 0.0;
            let mut solved = 0usize;
            for ((_, old), (_, dvs)) in branches.iter().zip(&poses) {
                for dv in dvs {
                    let dv = black_box(dv);
                    if let Ok(q) = black_box(old).solve(dv.phi1_b, dv.psi_b, dv.alpha_b) {
                        sum += q[0] + q[2] + q[7];
                        solved += 1;
                    }
                }
            }
            black_box(sum);
            (start.elapsed().as_secs_f64() * 1e9 / n, solved)
        };
        match std::env::args().nth(1).as_deref() {
            Some("old") => {
                let (ns, _) = (0..rounds)
                    .map(|_| time_old())
                    .fold((f64::INFINITY, 0), |a, b| (a.0.min(b.0), b.1));
                println!("{name}: old {ns:.1} ns/solve");
                continue;
            }
            Some("new") => {
                let ns = (0..rounds)
                    .map(|_| time_new())
                    .fold(f64::INFINITY, f64::min);
                println!("{name}: generic {ns:.1} ns/solve");
                continue;
            }
            _ => {}
        }
        let (mut best_new, mut best_old, mut solved) = (f64::INFINITY, f64::INFINITY, 0);
        for round in 0..rounds {
            // Alternate which goes first, against warm-up effects.
            let (old, new) = if round % 2 == 0 {
                let old = time_old();
                (old, time_new())
            } else {
                let new = time_new();
                (time_old(), new)
            };
            best_old = best_old.min(old.0);
            best_new = best_new.min(new);
            solved = old.1;
        }
        println!(
            "{name}: old {best_old:.1} ns/solve, generic {best_new:.1} ns/solve \
             ({:+.1} %; {solved} of {n} solved; best of {rounds})",
            100.0 * (best_new / best_old - 1.0)
        );
    }
}
