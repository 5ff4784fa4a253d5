//! Structure files as engineers write them (docs/climbing.md, "Nodes and
//! members"): members between nodes with box and I/H sections become the
//! boxes the model knows, named `NAME/top flange`, `NAME/bottom flange`,
//! `NAME/web`; every bad input is an error naming its key, never a panic
//! (also on random and mutated files); the shipped trusses are what their
//! files say.

use std::path::{Path, PathBuf};
use std::process::Command;

use hyrecro::Robot;
use hyrecro::climbing::{ClimbStructure, Face, FaceFrame};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A shipped structure's file read for its geometry alone: its gravity
/// dropped (the shipped robot holds none of them under the Earth's gravity:
/// docs/benchmarks.md, "Climbs under gravity").
fn geometric(mut s: ClimbStructure) -> ClimbStructure {
    s.beams = s.beams.with_gravity(None);
    s
}

fn manifest(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A two-member frame: a HEA 200 chord along x and a box post along y, the
/// start on the chord's top flange.
const FRAME: &str = r#"
name = "frame"
[[node]]
name = "a"
at = [0.0, 0.0, 0.0]
[[node]]
name = "b"
at = [200.0, 0.0, 0.0]
[[node]]
name = "c"
at = [200.0, 150.0, 0.0]
[[member]]
name = "chord"
from = "a"
to = "b"
section = "HEA 200"
[[member]]
name = "post"
from = "b"
to = "c"
section = { shape = "box", width = 10.0, depth = 12.0 }
[climb]
start.a = { beam = "chord/top flange", face = "+y", at = [0.0, -40.0], yaw_deg = 90.0 }
start.b = { beam = "chord/top flange", face = "+y", at = [0.0, 0.0], yaw_deg = 90.0 }
goal = { beam = "post" }
"#;

fn parse(text: &str) -> hyrecro::Result<ClimbStructure> {
    ClimbStructure::from_toml_str(text, "test", &Robot::default())
}

#[test]
fn an_i_member_is_two_flanges_and_a_web_along_it() {
    let s = parse(FRAME).unwrap();
    let names: Vec<&str> = s.beams.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "chord/top flange",
            "chord/bottom flange",
            "chord/web",
            "post"
        ]
    );
    let by = |n: &str| s.beams.iter().find(|b| b.name == n).unwrap();
    // HEA 200: h 19, b 20, t_f 1, t_w 0.65 cm (EN 10365).
    let top = FaceFrame::of(by("chord/top flange"), Face::PosY);
    assert!((top.centre - Vector3::new(100.0, 9.5, 0.0)).norm() < 1e-9);
    assert!((top.normal - Vector3::y()).norm() < 1e-12);
    assert_eq!(top.half, [10.0, 100.0], "(u, v) = (z, x) on a +y face");
    let inner = FaceFrame::of(by("chord/top flange"), Face::NegY);
    assert!(
        (inner.centre.y - 8.5).abs() < 1e-9,
        "the flange's inner face"
    );
    let web = by("chord/web");
    assert!((web.size - Vector3::new(200.0, 17.0, 0.65)).norm() < 1e-12);
    let bottom = FaceFrame::of(by("chord/bottom flange"), Face::NegY);
    assert!((bottom.centre.y + 9.5).abs() < 1e-9);
    // The post: along y, its depth (12) along x (up is parallel to it).
    let post = by("post");
    assert!((post.centre - Vector3::new(200.0, 75.0, 0.0)).norm() < 1e-9);
    let axes = post.rotation.matrix();
    assert!((axes.column(0) - Vector3::y()).norm() < 1e-12);
    assert!((axes.column(1) - Vector3::x()).norm() < 1e-12);
    assert!((post.size - Vector3::new(150.0, 12.0, 10.0)).norm() < 1e-12);
}

#[test]
fn roll_and_up_turn_the_section() {
    let rolled = FRAME.replace(
        "section = \"HEA 200\"",
        "section = \"HEA 200\"\nroll_deg = 90.0",
    );
    let s = parse(&rolled).unwrap();
    let top = FaceFrame::of(&s.beams[0], Face::PosY);
    // Rolled 90° about x: depth from y to z.
    assert!(
        (top.normal - Vector3::z()).norm() < 1e-12,
        "{:?}",
        top.normal
    );
    // With up = z the chord's depth is along z: its top flange's +y face
    // (the part's own frame) faces world +z, and the start stands on it.
    let up_z = FRAME.replace("name = \"frame\"", "name = \"frame\"\nup = [0.0, 0.0, 1.0]");
    let s = parse(&up_z).unwrap();
    let top = FaceFrame::of(&s.beams[0], Face::PosY);
    assert!(
        (top.normal - Vector3::z()).norm() < 1e-12,
        "{:?}",
        top.normal
    );
    assert!((top.centre - Vector3::new(100.0, 0.0, 9.5)).norm() < 1e-9);
}

/// Each (edit, key the error must name).
fn bad_files() -> Vec<(String, &'static str)> {
    let f = FRAME.to_string();
    vec![
        (f.replace("to = \"b\"", "to = \"x\""), "member[0].to"),
        (f.replace("from = \"b\"", "from = \"q\""), "member[1].from"),
        (f.replace("to = \"b\"", "to = \"a\""), "member[0].to"),
        (f.replace("name = \"c\"", "name = \"b\""), "node[2].name"),
        (f.replace("name = \"post\"", "name = \"chord\""), "member[1].name"),
        (f.replace("\"HEA 200\"", "\"HEA 201\""), "member[0].section"),
        (
            f.replace("width = 10.0, depth = 12.0", "width = 2.0, depth = 3.0"),
            "member[1].section",
        ),
        (
            f.replace("width = 10.0, depth = 12.0", "width = -1.0, depth = 12.0"),
            "member[1].section.width",
        ),
        (
            f.replace("shape = \"box\", width", "shape = \"T\", width"),
            "member[1].section.shape",
        ),
        (
            f.replace("depth = 12.0 }", "depth = 12.0, flange = 1.0 }"),
            "member[1].section.flange",
        ),
        (f.replace("[200.0, 150.0, 0.0]", "[200.0, 1e300, 0.0]"), "node[2].at"),
        (f.replace("[200.0, 150.0, 0.0]", "[200.0, 2e6, 0.0]"), "node[2].at"),
        (f.replace("[200.0, 150.0, 0.0]", "[200.0, nan, 0.0]"), "node[2].at"),
        (f.replace("name = \"frame\"", "name = \"frame\"\nup = [0.0, 0.0, 0.0]"), "up"),
        (
            f.replace("[climb]", "[[beam]]\nname = \"post\"\ncentre = [0.0, 300.0, 0.0]\nsize = [10.0, 10.0, 10.0]\n[climb]"),
            "member[1].name",
        ),
        (
            f.replace("[climb]", "[[beam]]\nname = \"big\"\ncentre = [0.0, 300.0, 0.0]\nsize = [1e300, 10.0, 10.0]\n[climb]"),
            "beam[0].size",
        ),
        (
            f.replace("[climb]", "[[beam]]\nname = \"c\"\ncentre = [0.0, 300.0, 0.0]\nsize = [10.0, 10.0, 10.0]\n[[beam]]\nname = \"c\"\ncentre = [0.0, 400.0, 0.0]\nsize = [10.0, 10.0, 10.0]\n[climb]"),
            "beam[1].name",
        ),
        (f.replace("chord/top flange\", face", "chord/flange\", face"), "climb.start.a.beam"),
        (f.replace("chord/top flange\", face", "chord\", face"), "climb.start.a.beam"),
    ]
}

#[test]
fn every_bad_structure_names_its_key() {
    for (text, key) in bad_files() {
        let e = parse(&text).expect_err(key).to_string();
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
    // A member named where a part is meant: its parts are listed.
    let member = FRAME.replace("chord/top flange\", face", "chord\", face");
    let e = parse(&member).unwrap_err().to_string();
    assert!(
        e.contains("chord/top flange, chord/bottom flange, chord/web"),
        "{e}"
    );
}

#[test]
fn the_command_refuses_bad_structures_and_lattices_with_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let run = |file: &Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_hyrecro"))
            .current_dir(dir.path())
            .args(["climb", "--quiet", "--structure"])
            .arg(file)
            .arg("--out")
            .arg(dir.path().join("climb.json"))
            .arg("--save")
            .arg(dir.path().join("climb.rrd"))
            .args(extra)
            .output()
            .unwrap()
    };
    for (k, (text, key)) in bad_files().into_iter().enumerate().step_by(4) {
        let file = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = run(&file, &[]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{key}: {err}");
        assert!(err.contains(key), "{key}: {err}");
    }
    // A lattice far too fine for memory: refused before any foothold is
    // made, naming the flag (not an abort on an 80 GB allocation).
    let good = dir.path().join("good.toml");
    std::fs::write(&good, FRAME).unwrap();
    let out = run(&good, &["--spacing", "1e-9"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--spacing") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(
        !dir.path().join("climb.json").exists(),
        "no half-written output"
    );
}

#[test]
fn the_shipped_trusses_are_what_their_files_say() {
    let robot = Robot::default();
    let bridge = geometric(
        ClimbStructure::from_file(&manifest("assets/structures/pratt_bridge.toml"), &robot)
            .unwrap(),
    );
    let text = std::fs::read_to_string(manifest("assets/structures/pratt_bridge.toml")).unwrap();
    let members = text.matches("[[member]]").count();
    assert!(members >= 150, "{members} members");
    let x =
        |f: fn(f64, f64) -> f64, init: f64| bridge.beams.iter().map(|b| b.centre.x).fold(init, f);
    assert!(
        x(f64::max, f64::MIN) - x(f64::min, f64::MAX) >= 1500.0,
        "a span of 15 m or more"
    );
    assert!(
        bridge.beams.iter().any(|b| b.name.ends_with("/web")),
        "I-sections"
    );
    let truss = geometric(
        ClimbStructure::from_file(
            &manifest("assets/structures/fox_schmit_72_bar.toml"),
            &robot,
        )
        .unwrap(),
    );
    assert_eq!(truss.beams.len(), 72);
    let top = truss
        .beams
        .iter()
        .map(|b| b.centre.y)
        .fold(f64::MIN, f64::max);
    assert!(
        (top - 4.0 * 60.0 * 2.54).abs() < 1e-9,
        "four storeys of 60 in: {top}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    /// Random bytes and mutated copies of a good file: an error or a
    /// structure, never a panic.
    #[test]
    fn random_and_mutated_structure_files_never_panic(
        cut in 0usize..FRAME.len(),
        insert in "[\\[\\]{}=,.\"0-9a-z eE+-]{0,12}",
        noise in proptest::collection::vec(any::<u8>(), 0..200),
        number in prop_oneof![Just(f64::NAN), Just(1e308), Just(-1e308), Just(0.0), Just(1e-300), any::<f64>()],
    ) {
        let robot = Robot::default();
        let mut mutated = FRAME.to_string();
        let at = (0..=cut).rev().find(|&i| mutated.is_char_boundary(i)).unwrap_or(0);
        mutated.insert_str(at, &insert);
        let _ = ClimbStructure::from_toml_str(&mutated, "fuzz", &robot);
        let numbered = FRAME.replacen("200.0", &format!("{number:e}"), 1 + cut % 3);
        let _ = ClimbStructure::from_toml_str(&numbered, "fuzz", &robot);
        let _ = ClimbStructure::from_toml_str(&String::from_utf8_lossy(&noise), "fuzz", &robot);
    }
}
