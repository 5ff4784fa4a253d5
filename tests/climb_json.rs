//! climb.json re-checked by an evaluation that shares no code with the
//! planner: `hyrecro climb` is run, its JSON read as plain values, and
//! every claim recomputed from the structure's beams, the robot and FK —
//! the footholds' poses from the face geometry of docs/climbing.md, soles
//! flush and wholly on their faces, every sample's feet against FK, the
//! fixed foot still, every joint within 10° / 1 cm between samples, and
//! each step starting where the previous one ended.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{pose_of, posture_of};

use hyrecro::Robot;
use hyrecro::climbing::ClimbStructure;
use hyrecro::collision::{Obb, Part, RobotBoxes};
use hyrecro::kinematics::{Pose, Posture, forward};
use hyrecro::statics::{StaticsParams, Support};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde_json::Value;

fn manifest(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn assert_same(a: &Pose, b: &Pose, what: &str) {
    let d = (a.translation.vector - b.translation.vector).norm();
    let r = (a.rotation.matrix() - b.rotation.matrix()).abs().max();
    assert!(d < 1e-6 && r < 1e-9, "{what}: {d} cm, {r} apart");
}

/// The face point, outward normal n and in-plane axes (u, v) with the
/// half extents along them, by the table of docs/climbing.md.
fn face(s: &ClimbStructure, beam: &str, face: &str) -> (Vector3<f64>, [Vector3<f64>; 3], [f64; 2]) {
    let b = s
        .beams
        .iter()
        .find(|b| b.name == beam)
        .expect("a beam of the file");
    let r = *b.rotation.matrix();
    let axis = match &face[1..] {
        "x" => 0,
        "y" => 1,
        _ => 2,
    };
    let sign = if face.starts_with('+') { 1.0 } else { -1.0 };
    let (ku, kv) = [(1, 2), (2, 0), (0, 1)][axis];
    let n = r.column(axis) * sign;
    let centre = b.centre + n * (0.5 * b.size[axis]);
    let (u, v) = (r.column(ku).into_owned(), r.column(kv).into_owned());
    (centre, [n, u, v], [0.5 * b.size[ku], 0.5 * b.size[kv]])
}

/// The foot's world pose on a foothold record, from the face geometry;
/// asserts the sole flush and wholly on the face.
fn foothold_pose(robot: &Robot, s: &ClimbStructure, h: &Value) -> Pose {
    let (centre, [n, u, v], half) =
        face(s, h["beam"].as_str().unwrap(), h["face"].as_str().unwrap());
    let at = [h["at"][0].as_f64().unwrap(), h["at"][1].as_f64().unwrap()];
    let yaw = h["yaw_deg"].as_f64().unwrap().to_radians();
    let point = centre + u * at[0] + v * at[1];
    let x = u * yaw.cos() + n.cross(&u) * yaw.sin();
    let axes = Matrix3::from_columns(&[x, n, x.cross(&n)]);
    let origin = point + n * robot.collision.foot_height;
    for (sx, sz) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let corner = point
            + x * (sx * 0.5 * robot.geometry.p)
            + axes.column(2) * (sz * 0.5 * robot.collision.foot_depth);
        let d = corner - centre;
        assert!(d.dot(&n).abs() < 1e-6, "sole off the face plane");
        assert!(
            d.dot(&u).abs() <= half[0] + 1e-6 && d.dot(&v).abs() <= half[1] + 1e-6,
            "sole corner off the face {h}"
        );
    }
    Pose::from_parts(origin.into(), Rotation3::from_matrix_unchecked(axes))
}

/// An angle difference wrapped to (−180°, 180°].
fn wrapped(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

fn check_continuity(a: &Value, b: &Value, what: &str) {
    for k in ["phi1_a", "phi2_a", "theta_a", "phi1_b", "phi2_b", "theta_b"] {
        let d = wrapped(b[k].as_f64().unwrap() - a[k].as_f64().unwrap()).abs();
        assert!(d <= 10.0 + 1e-9, "{what}: {k} jumps {d}°");
    }
    for k in ["psi_a", "psi_b"] {
        let d = (b[k].as_f64().unwrap() - a[k].as_f64().unwrap()).abs();
        assert!(d <= 1.0 + 1e-9, "{what}: {k} jumps {d} cm");
    }
}

/// No robot box inside a beam, but the feet flush on their faces.
fn check_clear(robot: &Robot, s: &ClimbStructure, fixed: &Pose, q: &Posture, what: &str) {
    let boxes = RobotBoxes::new(robot, q);
    assert!(!boxes.interferes(), "{what}: the legs interfere");
    for part in Part::ALL {
        let b = boxes.part(part);
        let moved = Obb {
            centre: fixed.transform_point(&b.centre.into()).coords,
            axes: fixed.rotation.matrix() * b.axes,
            half_extents: b.half_extents,
        };
        for beam in s.beams.iter().filter(|b| b.collide) {
            assert!(
                !moved.penetrates(&beam.obb(), 1e-6),
                "{what}: {part:?} in {}",
                beam.name
            );
        }
    }
}

/// Under gravity `g` (world frame), posture `q` holds with support on the
/// foot at `fixed`: k*, recomputed from the file, meets the safety factor
/// and equals the file's `load_factor`; without gravity the file's is null.
fn check_statics(
    robot: &Robot,
    g: Option<Vector3<f64>>,
    fixed: &Pose,
    q: &Posture,
    written: &Value,
    what: &str,
) {
    let Some(g) = g else {
        assert!(written.is_null(), "{what}: a load factor without gravity");
        return;
    };
    let support = Support {
        gravity: fixed.rotation.inverse() * g,
        params: StaticsParams::of(robot).unwrap(),
    };
    let k = support.load_factor(robot, q).value();
    assert!(
        k >= support.params.safety_factor,
        "{what}: k* = {k} below the safety factor"
    );
    let written = written.as_f64().unwrap();
    assert!(
        (k - written).abs() <= 1e-6 * k,
        "{what}: k* {k} vs the file's {written}"
    );
}

/// Runs `hyrecro climb` and re-checks its climb.json; returns its steps.
fn climb_and_check(structure: &Path, extra: &[&str]) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("climb.json");
    let status = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(["climb", "--quiet", "--structure"])
        .arg(structure)
        .arg("--out")
        .arg(&out)
        .arg("--save")
        .arg(dir.path().join("climb.rrd"))
        .args(extra)
        .status()
        .unwrap();
    assert!(status.success());
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(json["status"], "found", "{}", json["reason"]);
    let robot = match extra.iter().position(|a| *a == "--robot") {
        Some(k) => Robot::from_file(Path::new(extra[k + 1])).unwrap(),
        None => Robot::default(),
    };
    let gravity = json["gravity"]
        .as_array()
        .map(|g| Vector3::from_iterator(g.iter().map(|x| x.as_f64().unwrap())));
    let s = ClimbStructure::from_file(structure, &robot).unwrap();
    let steps = json["steps"].as_array().unwrap();
    let mut previous: Option<&Value> = None;
    for (k, step) in steps.iter().enumerate() {
        let moving = step["moving"].as_str().unwrap();
        let (mover, holder) = if moving == "A" {
            ("foot_a", "foot_b")
        } else {
            ("foot_b", "foot_a")
        };
        let fixed = pose_of(&step["fixed_pose"]);
        let (from, to) = (
            foothold_pose(&robot, &s, &step["from"]),
            foothold_pose(&robot, &s, &step["to"]),
        );
        assert_same(
            &pose_of(&step["to"]["pose"]),
            &to,
            &format!("step {k}: the foothold reached"),
        );
        let samples = step["motion"].as_array().unwrap();
        for (i, m) in samples.iter().enumerate() {
            let what = format!("step {k}, sample {i}");
            let q = posture_of(&m["posture"]);
            assert!(q.check_limits(&robot).is_ok(), "{what}: limits");
            assert_same(
                &pose_of(&m[holder]),
                &fixed,
                &format!("{what}: the fixed foot"),
            );
            assert_same(
                &(fixed * forward(&robot, &q)),
                &pose_of(&m[mover]),
                &format!("{what}: FK"),
            );
            check_clear(&robot, &s, &fixed, &q, &what);
            check_statics(&robot, gravity, &fixed, &q, &m["load_factor"], &what);
        }
        for (i, w) in samples.windows(2).enumerate() {
            check_continuity(
                &w[0]["posture"],
                &w[1]["posture"],
                &format!("step {k}, sample {i}"),
            );
        }
        let (first, last) = (&samples[0], &samples[samples.len() - 1]);
        assert_same(
            &pose_of(&first[mover]),
            &from,
            &format!("step {k} leaves its foothold"),
        );
        assert_same(
            &pose_of(&last[mover]),
            &to,
            &format!("step {k} reaches its foothold"),
        );
        if let Some(prev) = previous {
            // The same physical posture: both feet where they were.
            for foot in ["foot_a", "foot_b"] {
                assert_same(
                    &pose_of(&prev[foot]),
                    &pose_of(&first[foot]),
                    &format!("step {k} continues"),
                );
            }
        }
        previous = Some(last);
    }
    steps.len()
}

#[test]
fn climb_json_of_the_perpendicular_beams_rechecks() {
    assert!(
        climb_and_check(
            &manifest("assets/structures/example2.toml"),
            &["--no-gravity"]
        ) >= 1
    );
}

#[test]
fn climb_json_of_a_long_beam_with_role_swaps_rechecks() {
    let path = manifest("assets/structures/long_beam.toml");
    let steps = climb_and_check(
        &path,
        &["--spacing", "30", "--yaw-step", "180", "--no-gravity"],
    );
    assert!(steps >= 3, "{steps} steps");
}

#[test]
fn climb_json_of_the_72_bar_truss_bottom_to_top_rechecks() {
    let path = manifest("assets/structures/fox_schmit_72_bar.toml");
    let steps = climb_and_check(&path, &["--no-gravity"]);
    assert!(steps >= 4, "{steps} steps up 6 m");
}

#[test]
fn climb_json_of_the_bridge_end_to_end_rechecks() {
    // The shipped Pratt span, along its top chord (18 m): planned in legs.
    let path = manifest("assets/structures/pratt_bridge.toml");
    let steps = climb_and_check(&path, &["--no-gravity"]);
    assert!(steps >= 12, "{steps} steps along 18 m");
}

#[test]
fn climb_json_of_a_tour_rechecks() {
    // A deck and three posts, visited as a tour: the chain of steps holds
    // across the legs (each leg starts where the previous ended).
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tour.toml");
    let mut text = String::from(
        "name = \"tour\"\n[[beam]]\nname = \"deck\"\ncentre = [150.0, -7.0, 0.0]\nsize = [500.0, 10.0, 10.0]\n",
    );
    for (k, (x, z)) in [(-80.0, 30.0), (380.0, -30.0), (150.0, -30.0)]
        .iter()
        .enumerate()
    {
        text += &format!(
            "[[beam]]\nname = \"post {k}\"\ncentre = [{x:.1}, 20.0, {z:.1}]\nsize = [10.0, 50.0, 10.0]\n"
        );
    }
    text += "[climb]\nstart.a = { beam = \"deck\", face = \"+y\", at = [0.0, -20.0], yaw_deg = 90.0 }\n";
    text += "start.b = { beam = \"deck\", face = \"+y\", at = [0.0, 20.0], yaw_deg = 90.0 }\n";
    text += "goals = [{ beam = \"post 0\" }, { beam = \"post 1\" }, { beam = \"post 2\" }]\n";
    std::fs::write(&file, text).unwrap();
    let steps = climb_and_check(&file, &["--spacing", "20", "--yaw-step", "180"]);
    assert!(steps >= 3, "{steps} steps for three posts");
}

#[test]
fn climb_json_under_gravity_holds_at_every_sample() {
    let dir = tempfile::tempdir().unwrap();
    let robot = common::strong_robot(dir.path());
    let path = manifest("assets/structures/long_beam.toml");
    let extra = ["--robot", robot.to_str().unwrap(), "--gravity", "0,-9.81,0"];
    assert!(climb_and_check(&path, &extra) >= 3);
}

#[test]
fn a_bad_goal_flag_is_named_as_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (goal, key) in [
        ("B:beam 2:-x:-5", "`--goal.at`"),
        ("beam 9", "`--goal.beam`"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
            .args(["climb", "--quiet", "--no-gravity", "--structure"])
            .arg(manifest("assets/structures/example2.toml"))
            .args(["--goal", goal, "--out"])
            .arg(dir.path().join("climb.json"))
            .arg("--save")
            .arg(dir.path().join("climb.rrd"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{goal}: {stderr}");
        assert!(stderr.contains(key), "{goal}: {stderr}");
        assert!(!dir.path().join("climb.json").exists(), "nothing written");
    }
}
