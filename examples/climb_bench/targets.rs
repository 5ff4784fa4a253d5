//! Issue 31's targets, measured in one run (`climb_bench -- --targets`):
//! the broad phase on a 2 000-box structure against the 10 boxes around a
//! pair, the shipped bridge end to end over seeds (whole processes: time
//! and peak memory), a climb twice as long on the same bridge, the 72-bar
//! truss, and the tower.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use hyrecro::Robot;
use hyrecro::climbing::{Face, Foothold, Reach, foothold_reach, structure_in};
use hyrecro::structure::{Beam, BeamSet};
use nalgebra::{Rotation3, Vector3};

/// The `hyrecro` binary next to this example (target/release).
fn binary() -> PathBuf {
    std::env::current_exe()
        .expect("own path")
        .parent()
        .and_then(Path::parent)
        .map(|p| p.join("hyrecro"))
        .expect("target/release")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A beam along x (cm).
fn beam(name: &str, centre: [f64; 3], size: [f64; 3]) -> Beam {
    Beam {
        name: name.into(),
        centre: Vector3::from(centre),
        size: Vector3::from(size),
        rotation: Rotation3::identity(),
        collide: true,
        support: false,
    }
}

/// The 10 boxes around the pairs: a 300 cm beam the feet stand on and
/// nine cross pieces near it.
fn local_beams() -> Vec<Beam> {
    let mut v = vec![beam("deck", [0.0, -7.0, 0.0], [300.0, 10.0, 10.0])];
    for k in 0..9 {
        let x = -120.0 + 30.0 * k as f64;
        v.push(beam(
            &format!("cross {k}"),
            [x, -7.0, 60.0],
            [8.0, 8.0, 80.0],
        ));
    }
    v
}

/// Seconds per pair test of `fixed` → `target` among `beams`, over `n`.
fn time_pair(robot: &Robot, beams: &BeamSet, holds: [Foothold; 2], n: usize) -> (f64, Reach) {
    let (a, b) = (holds[0].pose(robot, beams), holds[1].pose(robot, beams));
    // Once untimed: what a process computes once (the leg's length range)
    // is not the pair's cost.
    let mut last = foothold_reach(robot, beams, &a, &b, 500, 1);
    let clock = Instant::now();
    for seed in 0..n as u64 {
        last = foothold_reach(robot, beams, &a, &b, 500, seed + 1);
    }
    (clock.elapsed().as_secs_f64() / n as f64, last)
}

fn broad_phase(robot: &Robot) {
    let local = local_beams();
    let mut big = local.clone();
    // 1 990 more boxes, a 10 m lattice of members 3–13 m away: beyond the
    // stance's reach (2.24 m for the paper's robot), so that the pair sees
    // the same 10 boxes around it in both structures.
    let mut k = 0;
    'outer: for i in 0..40 {
        for j in 0..50 {
            let (x, z) = (-600.0 + 30.0 * i as f64, 300.0 + 20.0 * j as f64);
            big.push(beam(&format!("far {k}"), [x, 0.0, z], [20.0, 10.0, 10.0]));
            k += 1;
            if k == 1990 {
                break 'outer;
            }
        }
    }
    let (local, big) = (BeamSet::new(local), BeamSet::new(big));
    let a = Foothold {
        beam: 0,
        face: Face::PosY,
        at: [0.0, 0.0],
        yaw_deg: 90.0,
    }
    .pose(robot, &big);
    assert_eq!(
        structure_in(robot, &a, &big).map(|s| s.len()).ok(),
        Some(10),
        "the far boxes lie beyond the stance's reach"
    );
    let at = |u: f64| Foothold {
        beam: 0,
        face: Face::PosY,
        at: [0.0, u],
        yaw_deg: 90.0,
    };
    println!(
        "Broad phase: one pair test (500 draws a branch), 10 boxes against 2 000 (same run, 40 tests each)"
    );
    println!();
    println!("| pair | 10 boxes (ms) | 2 000 boxes (ms) | ratio |");
    println!("|---|---|---|---|");
    for (name, pair) in [
        ("reachable (40 cm apart)", [at(-20.0), at(20.0)]),
        (
            "unreachable (140 cm apart, within the filter)",
            [at(-70.0), at(70.0)],
        ),
    ] {
        let (t_small, r_small) = time_pair(robot, &local, pair, 40);
        let (t_big, r_big) = time_pair(robot, &big, pair, 40);
        assert_eq!(r_small, r_big, "the same answer among more boxes");
        println!(
            "| {name}: {r_small:?} | {:.3} | {:.3} | {:.2}× |",
            1e3 * t_small,
            1e3 * t_big,
            t_big / t_small
        );
    }
    println!();
}

/// One `hyrecro climb` process: (wall s, peak RSS MiB, steps, footholds).
type Process = (f64, Option<f64>, u64, u64);

/// Runs one `hyrecro climb` process on `structure` with the `extra` flags.
fn climb_process(structure: &Path, extra: &[&str]) -> Process {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("climb.json");
    let time = Path::new("/usr/bin/time");
    let mut cmd = if time.exists() {
        let mut c = Command::new(time);
        c.args(["-f", "%M"]).arg(binary());
        c
    } else {
        Command::new(binary())
    };
    // The geometry alone: the shipped robot holds no climb under the
    // files' gravity (docs/benchmarks.md, "Climbs under gravity").
    cmd.args(["climb", "--quiet", "--no-gravity", "--structure"])
        .arg(structure)
        .arg("--out")
        .arg(&out)
        .arg("--save")
        .arg(dir.path().join("climb.rrd"))
        .args(extra);
    let clock = Instant::now();
    let output = cmd.output().expect("hyrecro runs");
    let seconds = clock.elapsed().as_secs_f64();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let rss = String::from_utf8_lossy(&output.stderr)
        .lines()
        .last()
        .and_then(|l| l.trim().parse::<f64>().ok())
        .map(|kb| kb / 1024.0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("climb.json")).expect("JSON");
    assert_eq!(json["status"], "found", "{}", json["reason"]);
    let steps = json["steps"].as_array().map_or(0, |s| s.len() as u64);
    (
        seconds,
        rss,
        steps,
        json["footholds_generated"].as_u64().unwrap_or(0),
    )
}

pub fn run(seeds: u64) {
    let robot = Robot::default();
    broad_phase(&robot);
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/structures/");
    let bridge = PathBuf::from(format!("{dir}pratt_bridge.toml"));
    println!(
        "Whole `hyrecro climb` processes, default options but the seed; seed by seed across the cases"
    );
    println!();
    println!(
        "| climb | seeds | found | steps (median) | footholds generated (median) | median s | slowest s | peak RSS, largest (MiB) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    // The start's nearer foot is at x = 205 cm; top chord k begins at
    // x = 150·k: chord 6 is 695 cm away, chord 11 1445 cm (2.08 times).
    let half = "--goal=south top chord 6/top flange";
    let twice = "--goal=south top chord 11/top flange";
    let cases: [(&str, &PathBuf, Option<&str>, u64); 5] = [
        ("bridge, end to end (18 m)", &bridge, None, seeds),
        (
            "bridge, to top chord 6 (6.95 m)",
            &bridge,
            Some(half),
            seeds.min(5),
        ),
        (
            "bridge, to top chord 11 (14.45 m)",
            &bridge,
            Some(twice),
            seeds.min(5),
        ),
        (
            "72-bar truss, bottom to top",
            &PathBuf::from(format!("{dir}fox_schmit_72_bar.toml")),
            None,
            3,
        ),
        ("tower", &PathBuf::from(format!("{dir}tower.toml")), None, 5),
    ];
    // Seed by seed across the cases (interleaved), so that the machine's
    // drift from minute to minute falls on every case alike.
    let mut runs: Vec<Vec<Process>> = vec![Vec::new(); cases.len()];
    let most = cases.iter().map(|c| c.3).max().unwrap_or(0);
    for seed in 1..=most {
        for ((_, path, goal, n), out) in cases.iter().zip(&mut runs) {
            if seed > *n {
                continue;
            }
            let s = seed.to_string();
            let mut extra = vec!["--seed", s.as_str()];
            extra.extend(goal);
            out.push(climb_process(path, &extra));
        }
    }
    let mut medians = Vec::new();
    for ((name, _, _, n), out) in cases.iter().zip(runs) {
        let times: Vec<f64> = out.iter().map(|r| r.0).collect();
        let slowest = times.iter().copied().fold(0.0, f64::max);
        let peak = out.iter().filter_map(|r| r.1).fold(0.0, f64::max);
        let m = median(times);
        medians.push(m);
        println!(
            "| {name} | {n} | {n}/{n} | {} | {} | {m:.2} | {slowest:.2} | {peak:.0} |",
            median(out.iter().map(|r| r.2 as f64).collect()),
            median(out.iter().map(|r| r.3 as f64).collect())
        );
    }
    println!();
    println!(
        "Twice as long along the bridge (14.45 m against 6.95 m, 2.08×): {:.2}× the time (medians).",
        medians[2] / medians[1]
    );
}
