//! What the recordings show: the paper's figures as 2D views, 3D workspaces
//! as surfaces, and the IK solutions of one pose — decoded with the SDK's
//! own decoder and compared with the library's results.

mod common;

use std::path::Path;
use std::process::Command;

use common::{RecordingSummary, read_recording};
use hyrecro::decision::{DecisionGrid, decision_space};
use hyrecro::logging::surface::surfaces;
use hyrecro::{Robot, Scene, compute};

fn run(args: &[&str], out: &Path) -> RecordingSummary {
    let status = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(args)
        .args(["--quiet", "--save"])
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success(), "{args:?}");
    read_recording(out)
}

/// The class identifiers of the blueprint's views, e.g. ["2D", "2D", "3D", …].
fn view_classes(rec: &RecordingSummary) -> Vec<String> {
    rec.blueprint
        .entities
        .values()
        .filter_map(|e| e.strings.get("ViewBlueprint:class_identifier"))
        .flatten()
        .cloned()
        .collect()
}

fn positions(rec: &RecordingSummary, path: &str, component: &str) -> usize {
    rec.store
        .entities
        .get(path)
        .and_then(|e| e.instances.get(component))
        .copied()
        .unwrap_or(0)
}

#[test]
fn the_main_job_draws_one_2d_view_per_branch_and_the_trace_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let rec = run(
        &["--grid", "120x100", "--inspect-barriers", "3"],
        &dir.path().join("m.rrd"),
    );
    let robot = Robot::default();
    let mut scene = Scene::example(1).unwrap();
    scene.slice.grid.axes[0].n = 120;
    scene.slice.grid.axes[1].n = 100;
    let ws = compute(&robot, &scene.slice, &scene.options()).unwrap();
    let classes = view_classes(&rec);
    assert_eq!(
        classes.iter().filter(|c| *c == "2D").count(),
        ws.branches.len(),
        "{classes:?}"
    );
    for bw in &ws.branches {
        let base = format!("slice/{}/plane", bw.branch.path());
        assert_eq!(
            positions(&rec, &format!("{base}/reachable"), "Points2D:positions"),
            bw.reachable.count()
        );
        assert_eq!(
            positions(&rec, &format!("{base}/barrier"), "Points2D:positions"),
            bw.barrier.count()
        );
        assert_eq!(
            positions(
                &rec,
                &format!("{base}/closed_by_structure"),
                "Points2D:positions"
            ),
            bw.closed_by_structure.count()
        );
        // The mirror that puts p_y up.
        assert!(
            rec.store.entities[&base]
                .instances
                .contains_key("Transform3D:scale")
        );
    }
    let trace = &rec.store.entities["slice/sigma2_pos/plane/trace"];
    assert!(trace.timelines.contains("step") && trace.temporal_rows > 100);
    assert!(
        rec.store.entities["slice/sigma2_pos/plane/foot_b"]
            .timelines
            .contains("step")
    );
    // R_σ where the trajectory blocks, and at a barrier node.
    assert!(
        rec.store
            .entities
            .keys()
            .any(|k| k.starts_with("decision/0/"))
    );
    assert!(
        rec.store
            .entities
            .keys()
            .any(|k| k.starts_with("decision/1/"))
    );
    assert!(!rec.store.timelines["solution"].is_empty());
    // It opens on the Fig. 5 trajectory: the time panel on `step` (the
    // scene's [plan] finds no path in the plane and must not take it).
    let panel_timelines: Vec<&String> = rec
        .blueprint
        .entities
        .values()
        .flat_map(|e| e.strings.iter())
        .filter(|(k, _)| k.to_lowercase().contains("timeline"))
        .flat_map(|(_, v)| v.iter())
        .collect();
    assert_eq!(panel_timelines, ["step"], "time panel");
    // Every 3D view has a camera.
    let eyes = rec
        .blueprint
        .entities
        .iter()
        .filter(|(k, _)| k.ends_with("EyeControls3D"))
        .count();
    assert_eq!(eyes, classes.iter().filter(|c| *c == "3D").count());
}

const SCENE_3D: &str = r#"
name = "small volume"
[orientation]
matrix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
[grid]
x = { min = -80.0, max = 80.0, n = 40 }
y = { min = -50.0, max = 50.0, n = 25 }
z = { min = -15.0, max = 15.0, n = 9 }
"#;

#[test]
fn a_3d_slice_is_drawn_as_surfaces_with_its_layers_on_a_timeline() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("volume.toml");
    std::fs::write(&scene_path, SCENE_3D).unwrap();
    let scene_arg = scene_path.to_str().unwrap();
    let rec = run(
        &["run", "--scene", scene_arg, "--inspect-barriers", "0"],
        &dir.path().join("v.rrd"),
    );
    let robot = Robot::default();
    let scene = Scene::from_file(&scene_path).unwrap();
    let ws = compute(&robot, &scene.slice, &scene.options()).unwrap();
    let mut barrier_triangles = 0;
    for bw in &ws.branches {
        let s = surfaces(&ws.slice.grid, &bw.reachable, &bw.barrier).unwrap();
        let base = format!("world/workspace/{}", bw.branch.path());
        assert_eq!(
            positions(
                &rec,
                &format!("{base}/boundary_surface"),
                "Mesh3D:vertex_positions"
            ),
            s.boundary.positions.len()
        );
        assert!(!s.boundary.is_empty());
        assert_eq!(
            positions(
                &rec,
                &format!("{base}/barrier_surface"),
                "Mesh3D:vertex_positions"
            ),
            s.barrier.positions.len()
        );
        barrier_triangles += s.barrier.triangles.len();
        // No block of interior points by default.
        assert!(
            !rec.store
                .entities
                .contains_key(&format!("{base}/reachable"))
        );
    }
    assert!(barrier_triangles > 0, "Example 1's barriers are surfaces");
    assert_eq!(rec.store.timelines["layer"].len(), 9);
    assert!(
        rec.store.entities["slice/sigma2_pos/plane/reachable"]
            .timelines
            .contains("layer")
    );
    // With --points the interior is there too.
    let rec = run(
        &[
            "run",
            "--scene",
            scene_arg,
            "--inspect-barriers",
            "0",
            "--points",
        ],
        &dir.path().join("p.rrd"),
    );
    assert_eq!(
        positions(
            &rec,
            "world/workspace/sigma2_pos/reachable",
            "Points3D:positions"
        ),
        ws.branches[0].reachable.count()
    );
}

#[test]
fn node_shows_r_sigma_per_branch_empty_where_the_node_is_unreachable() {
    let dir = tempfile::tempdir().unwrap();
    let robot = Robot::default();
    let scene = Scene::example(1).unwrap();
    let foot_a = hyrecro::collision::Obb::foot(
        &robot,
        &nalgebra::Vector3::zeros(),
        &nalgebra::Matrix3::identity(),
    );
    let structure = hyrecro::structure::Structure::new(&scene.slice.beams, &foot_a).unwrap();
    let grid = DecisionGrid::new(8.0, 16).unwrap();
    let args = |at: &str| {
        vec![
            "node".to_string(),
            "--grid".into(),
            "41x26".into(),
            "--at".into(),
            at.into(),
            "--angle-step".into(),
            "8".into(),
            "--psi-levels".into(),
            "16".into(),
        ]
    };
    for (at, p, reachable) in [("30,20", [30.0, 20.0], true), ("0,0", [0.0, 0.0], false)] {
        let a = args(at);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let rec = run(&a, &dir.path().join(format!("n{}.rrd", p[0])));
        let pose = scene
            .slice
            .pose_at(&nalgebra::Vector3::new(p[0], p[1], 0.0));
        let mut total = 0;
        for &branch in hyrecro::Branch::all(hyrecro::kinematics::Case::Two) {
            let space = decision_space(&robot, &structure, &pose, branch, grid);
            let expected = space.feasible().count();
            let path = format!("decision/0/{}/feasible", branch.path());
            assert_eq!(
                positions(&rec, &path, "Points3D:positions"),
                expected,
                "{at}"
            );
            // Every grid point is drawn, under one constraint or another.
            let drawn: usize = rec
                .store
                .entities
                .iter()
                .filter(|(k, _)| {
                    k.starts_with(&format!("decision/0/{}/", branch.path()))
                        && !k.contains("axes")
                        && !k.ends_with("current")
                })
                .map(|(_, e)| e.instances.get("Points3D:positions").copied().unwrap_or(0))
                .sum();
            assert_eq!(drawn, space.points.len(), "{at}");
            total += expected;
        }
        assert_eq!(total > 0, reachable, "{at}: {total} feasible points");
    }
}

/// `hyrecro plan` on the lifted Example 1: the recording opens on the plan
/// (timeline `step`), its route and robot, the branch changes as their own
/// cloud, the straight line beside it; plan.json agrees.
#[test]
fn a_plan_is_recorded_with_its_route_robot_and_branch_changes() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/example1_lift.toml"
    );
    let rec = run(
        &[
            "plan",
            "--scene",
            scene,
            "--grid",
            "41x26x9",
            "--out",
            json.to_str().unwrap(),
        ],
        &dir.path().join("p.rrd"),
    );
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(plan["status"], "found", "{plan}");
    let steps = plan["steps"].as_array().unwrap().len();
    assert_eq!(rec.store.timelines["step"].len(), steps);
    let robot = &rec.store.entities["world/plan/robot/foot_b"];
    assert!(robot.timelines.contains("step"));
    assert!(
        positions(&rec, "world/plan/route", "LineStrips3D:strips") >= 2,
        "one strip per branch"
    );
    assert!(positions(&rec, "world/workspace/branch_changes", "Points3D:positions") > 100);
    assert!(rec.store.entities.contains_key("world/trajectory/trace"));
    let panel_timelines: Vec<&String> = rec
        .blueprint
        .entities
        .values()
        .flat_map(|e| e.strings.iter())
        .filter(|(k, _)| k.to_lowercase().contains("timeline"))
        .flat_map(|(_, v)| v.iter())
        .collect();
    assert_eq!(panel_timelines, ["step"]);
}
