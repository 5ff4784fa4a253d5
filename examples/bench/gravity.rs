//! Statics' cost (issue 32's target): Example 1 with its beam by the fast
//! method, each gravity against the same run without it, interleaved
//! rounds, medians; the share of the nodes reachable without gravity that
//! gravity closes.

use std::time::Instant;

use hyrecro::{Method, Options, Robot, Scene, Workspace, compute};
use nalgebra::Vector3;

/// Rounds of (without, with) per gravity.
const ROUNDS: usize = 5;

/// The gravities compared (m/s², frame {A}): a floor, a wall and a ceiling
/// at the Earth's and at the Moon's gravity.
const GRAVITIES: [(&str, [f64; 3]); 6] = [
    ("floor", [0.0, -9.81, 0.0]),
    ("wall", [9.81, 0.0, 0.0]),
    ("ceiling", [0.0, 9.81, 0.0]),
    ("floor, Moon", [0.0, -1.62, 0.0]),
    ("wall, Moon", [1.62, 0.0, 0.0]),
    ("ceiling, Moon", [0.0, 1.62, 0.0]),
];

fn timed(robot: &Robot, scene: &Scene, options: &Options) -> (Workspace, f64) {
    let start = Instant::now();
    let ws = compute(robot, &scene.slice, options).expect("workspace");
    (ws, start.elapsed().as_secs_f64())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Prints the table: per gravity the nodes it closes and the time ratio.
pub fn gravity_cost(robot: &Robot, n: usize, seed: u64) {
    println!(
        "\n## Gravity: Example 1 with its beam, fast, {n}×{n} (target ≤ 1.3× where statics closes ≥ 5 %)\n"
    );
    println!(
        "| foot A on | g (m/s², {{A}}) | closed by gravity | share | without (s) | with (s) | ratio | binding at closed nodes (median k*) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut scene = Scene::example(1).expect("embedded scene");
    scene.slice.grid.axes[0].n = n;
    scene.slice.grid.axes[1].n = n;
    let mut options = Options::default();
    options.method = Method::Fast;
    options.seed = seed;
    for (name, g) in GRAVITIES {
        let mut with = scene.clone();
        with.slice.gravity = Some(Vector3::from(g));
        let (mut t0, mut t1) = (Vec::new(), Vec::new());
        let (mut last, mut plain) = (None, None);
        for _ in 0..ROUNDS {
            let (ws0, t) = timed(robot, &scene, &options);
            t0.push(t);
            plain = Some(ws0);
            let (ws, t) = timed(robot, &with, &options);
            t1.push(t);
            last = Some(ws);
        }
        let ws = last.expect("a run");
        let closed: usize = ws
            .branches
            .iter()
            .map(|b| b.closed_by_gravity.count())
            .sum();
        let left: usize = ws.branches.iter().map(|b| b.reachable.count()).sum();
        let share = 100.0 * closed as f64 / (closed + left).max(1) as f64;
        let (t0, t1) = (median(t0), median(t1));
        let binding = binding_at_closed(robot, &scene, &plain.expect("a run"), &ws);
        println!(
            "| {name} | ({}, {}, {}) | {closed} | {share:.1} % | {t0:.4} | {t1:.4} | {:.2}× | {binding} |",
            g[0],
            g[1],
            g[2],
            t1 / t0
        );
    }
}

/// At the nodes gravity closes (`with`), the binding terms of the
/// no-gravity witnesses (`without`) under that gravity, most frequent
/// first, and their median k*: what closes them.
fn binding_at_closed(
    robot: &Robot,
    scene: &Scene,
    without: &Workspace,
    with: &Workspace,
) -> String {
    let Ok(Some(support)) = hyrecro::workspace::support_of(robot, &with.slice) else {
        return "—".into();
    };
    let mut terms: std::collections::BTreeMap<&str, usize> = Default::default();
    let mut k = Vec::new();
    for (b0, b1) in without.branches.iter().zip(&with.branches) {
        for i in b1.closed_by_gravity.iter() {
            let Some(d) = b0.witness(i) else { continue };
            let ik =
                hyrecro::InverseKinematics::new(robot, &scene.slice.node_pose(i)).branch(b0.branch);
            if let Ok(q) = ik.solve(&d) {
                let lf = support.load_factor(robot, &q);
                *terms.entry(lf.binding_name()).or_default() += 1;
                k.push(lf.value());
            }
        }
    }
    if k.is_empty() {
        return "—".into();
    }
    let mut terms: Vec<(&str, usize)> = terms.into_iter().collect();
    terms.sort_by_key(|t| std::cmp::Reverse(t.1));
    let list: Vec<String> = terms
        .iter()
        .take(3)
        .map(|(t, n)| format!("{t} {n}"))
        .collect();
    format!("{} ({:.2})", list.join(", "), median(k))
}

/// The shipped robot with its magnet's pull, its actuators' force and its
/// hip motors' torque times `f` (docs/benchmarks.md, "Climbs under
/// gravity": f = 20 is the weakest of that family that climbs the tower).
fn scaled_robot(f: f64) -> String {
    let scale = |text: String, key: &str, value: f64| {
        text.replace(
            &format!("{key} = {value:?}"),
            &format!("{key} = {:?}", value * f),
        )
    };
    let text = hyrecro::robot::DEFAULT_ROBOT_TOML.to_string();
    let text = scale(text, "holding_force_n", 200.0);
    let text = scale(text, "max_force_n", 100.0);
    scale(text, "max_torque_nm", 4.1)
}

/// One `hyrecro climb` process of the tower: (wall s, planning s).
fn tower_climb(robot: &std::path::Path, gravity: &str, seed: u64) -> (f64, f64) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("climb.json");
    let binary = std::env::current_exe()
        .expect("own path")
        .parent()
        .and_then(std::path::Path::parent)
        .map(|p| p.join("hyrecro"))
        .expect("target/release");
    let clock = Instant::now();
    let status = std::process::Command::new(binary)
        .args([
            "climb",
            "--quiet",
            "--structure",
            "assets/structures/tower.toml",
        ])
        .arg("--robot")
        .arg(robot)
        .args(["--seed", &seed.to_string()])
        .args(gravity.split_whitespace())
        .arg("--out")
        .arg(&out)
        .arg("--save")
        .arg(dir.path().join("climb.rrd"))
        .status()
        .expect("hyrecro runs");
    let wall = clock.elapsed().as_secs_f64();
    assert!(status.success());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("climb.json")).expect("JSON");
    assert_eq!(json["status"], "found", "{}", json["reason"]);
    (wall, json["time_s"].as_f64().expect("time_s"))
}

/// The tower climbed by the robot 20 times as strong, under the Earth's
/// gravity against without it (target ≤ 2×), five seeds each, interleaved.
pub fn climb_cost() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let robot = dir.path().join("robot.toml");
    std::fs::write(&robot, scaled_robot(20.0)).expect("robot file");
    let (mut without, mut with) = (Vec::new(), Vec::new());
    for seed in 1..=5 {
        without.push(tower_climb(&robot, "--no-gravity", seed));
        with.push(tower_climb(&robot, "--gravity 0,-9.81,0", seed));
    }
    let wall = |v: &[(f64, f64)]| median(v.iter().map(|x| x.0).collect());
    let plan = |v: &[(f64, f64)]| median(v.iter().map(|x| x.1).collect());
    println!(
        "\n## Gravity: the tower climbed (robot × 20 in magnet, actuators, hip), 5 seeds, medians\n"
    );
    println!("| | without gravity | g = (0, −9.81, 0) | ratio |");
    println!("|---|---|---|---|");
    let (w0, w1, p0, p1) = (wall(&without), wall(&with), plan(&without), plan(&with));
    println!(
        "| whole process (s) | {w0:.2} | {w1:.2} | {:.2}× |",
        w1 / w0
    );
    println!(
        "| planning, climb.json `time_s` (s) | {p0:.2} | {p1:.2} | {:.2}× |",
        p1 / p0
    );
}
