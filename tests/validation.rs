//! Every validation error of the robot and scene files names the field and the reason.

mod common;

use common::chain;
use hyrecro::robot::DEFAULT_ROBOT_TOML;
use hyrecro::scene::EXAMPLE1_TOML;
use hyrecro::{Robot, Scene};

fn robot_err(from: &str, to: &str) -> String {
    assert!(DEFAULT_ROBOT_TOML.contains(from), "{from}");
    let text = DEFAULT_ROBOT_TOML.replacen(from, to, 1);
    chain(&Robot::from_toml_str(&text, "test.toml").unwrap_err())
}

#[test]
fn default_robot_is_the_papers() {
    let r = Robot::default();
    assert_eq!(
        (r.geometry.b, r.geometry.h, r.geometry.p, r.geometry.t),
        (4.0, 16.0, 4.0, 15.6)
    );
    assert_eq!((r.actuators.p0, r.actuators.stroke), (19.0, 7.5));
    assert_eq!(r.limits.phi_max_deg, 90.0);
}

#[test]
fn non_positive_lengths_name_the_field() {
    for (from, to, field) in [
        ("b = 4.0", "b = 0.0", "geometry.b"),
        ("h = 16.0", "h = -16.0", "geometry.h"),
        ("p = 4.0", "p = -1.0", "geometry.p"),
        ("t = 15.6", "t = 0.0", "geometry.t"),
        (
            "foot_height = 2.0",
            "foot_height = -2.0",
            "collision.foot_height",
        ),
        (
            "foot_depth = 4.0",
            "foot_depth = 0.0",
            "collision.foot_depth",
        ),
        (
            "body_width = 4.0",
            "body_width = -4.0",
            "collision.body_width",
        ),
        (
            "body_depth = 4.0",
            "body_depth = 0.0",
            "collision.body_depth",
        ),
    ] {
        let e = robot_err(from, to);
        assert!(e.contains(field) && e.contains("must be > 0"), "{e}");
    }
}

#[test]
fn actuator_limits_are_checked() {
    let e = robot_err("p0 = 19.0", "p0 = 0.0");
    assert!(e.contains("actuators.p0") && e.contains("> 0"), "{e}");
    let e = robot_err("p0 = 19.0", "p0 = 3.0");
    assert!(e.contains("actuators.p0") && e.contains("(b + p)/2"), "{e}");
    let e = robot_err("stroke = 7.5", "stroke = 0.0");
    assert!(e.contains("actuators.stroke") && e.contains("> 0"), "{e}");
    let e = robot_err("stroke = 7.5", "stroke = nan");
    assert!(
        e.contains("actuators.stroke") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn phi_max_must_lie_in_0_180() {
    for bad in ["0.0", "-10.0", "180.5", "inf"] {
        let e = robot_err("phi_max_deg = 90.0", &format!("phi_max_deg = {bad}"));
        assert!(
            e.contains("limits.phi_max_deg") && e.contains("(0°, 180°]"),
            "{e}"
        );
    }
    let r = Robot::from_toml_str(
        &DEFAULT_ROBOT_TOML.replace("phi_max_deg = 90.0", "phi_max_deg = 180.0"),
        "t",
    );
    assert!(r.is_ok());
}

#[test]
fn unknown_and_missing_keys_are_errors() {
    let e = robot_err("t = 15.6", "t = 15.6\nwidth = 3.0");
    assert!(e.contains("unknown field") && e.contains("width"), "{e}");
    let e = robot_err("t = 15.6", "");
    assert!(e.contains("missing field") && e.contains("`t`"), "{e}");
    let e = robot_err("[limits]", "[limitz]");
    assert!(e.contains("limitz"), "{e}");
    let e = chain(&Robot::from_toml_str("name = [", "bad.toml").unwrap_err());
    assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
}

fn scene_err(from: &str, to: &str) -> String {
    assert!(EXAMPLE1_TOML.contains(from), "{from}");
    chain(&Scene::from_toml_str(&EXAMPLE1_TOML.replacen(from, to, 1), "scene.toml").unwrap_err())
}

#[test]
fn scene_errors_name_the_field() {
    let e = scene_err(
        "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]",
        "[[1.0, 0.1, 0.0], [0.0, 1.0, 0.0]",
    );
    assert!(
        e.contains("orientation.matrix") && e.contains("not orthonormal"),
        "{e}"
    );
    let e = scene_err("[0.0, 0.0, 1.0]]", "[0.0, 0.0, -1.0]]");
    assert!(
        e.contains("orientation.matrix") && e.contains("determinant"),
        "{e}"
    );
    let e = scene_err("n = 200 }\ny", "n = 1 }\ny");
    assert!(e.contains("grid.x.n"), "{e}");
    let e = scene_err("max = 80.0", "max = -90.0");
    assert!(e.contains("grid.x.max"), "{e}");
    let e = scene_err("z = { value = 0.0 }", "z = { value = 0.0, n = 3 }");
    assert!(e.contains("grid.z"), "{e}");
    let e = scene_err("samples = 5000", "samples = 0");
    assert!(e.contains("search.samples"), "{e}");
    let e = scene_err("step = 0.5", "step = -0.5");
    assert!(e.contains("trajectory.step"), "{e}");
    let e = scene_err("sigma2 = 1", "sigma2 = 2");
    assert!(e.contains("trajectory.sigma2"), "{e}");
    let e = scene_err("size = [180.0, 10.0, 10.0]", "size = [180.0, -10.0, 10.0]");
    assert!(e.contains("beam[0].size"), "{e}");
    let e = scene_err("[search]", "[serch]");
    assert!(e.contains("serch"), "{e}");
    // The method is read as the engine's type: a library user gets the
    // error for a misspelt method too.
    let e = scene_err("method = \"fast\"", "method = \"fsat\"");
    assert!(
        e.contains("scene.toml") && e.contains("fsat") && e.contains("monte-carlo"),
        "{e}"
    );
}

#[test]
fn embedded_scenes_are_valid() {
    for n in 1..=3 {
        let s = Scene::example(n).unwrap();
        assert!(s.slice.grid.len() == 200 * 200, "{}", s.name);
    }
    // The library names the value (the command line names its flag).
    let e = Scene::example(4).unwrap_err().to_string();
    assert!(e.contains("`example`") && e.contains('4'), "{e}");
}
