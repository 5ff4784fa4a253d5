//! The main job's .rrd, read back with the SDK's own decoder.

mod common;

use std::process::Command;

use common::read_recording;
use hyrecro::motion::FollowerOptions;
use hyrecro::trajectory;
use hyrecro::{Robot, Scene, compute};

#[test]
fn main_job_recording_holds_the_engines_results() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("example1.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args(["--grid", "120x100", "--inspect-barriers", "5", "--save"])
        .arg(&path)
        .output()
        .unwrap();
    common::assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("wrote") && stdout.contains("rerun "),
        "{stdout}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "only the .rrd remains: {leftovers:?}");

    // The same computation in-process.
    let robot = Robot::default();
    let mut scene = Scene::example(1).unwrap();
    scene.slice.grid.axes[0].n = 120;
    scene.slice.grid.axes[1].n = 100;
    let ws = compute(&robot, &scene.slice, &scene.options()).unwrap();
    let request = scene.trajectory.as_ref().unwrap();
    let traj = trajectory::attempt(&robot, &ws, request, &FollowerOptions::default());
    assert!(traj.is_blocked());

    let read = read_recording(&path);
    let rec = &read.store;
    assert!(read.blueprint_messages > 0, "a default layout is shipped");
    let world = &rec.entities["world"];
    assert!(
        world.instances.contains_key("ViewCoordinates:xyz"),
        "{:?}",
        world.instances
    );
    for bw in &ws.branches {
        let base = format!("world/workspace/{}", bw.branch.path());
        let count = |leaf: &str| {
            let e = &rec.entities[&format!("{base}/{leaf}")];
            assert!(
                e.static_rows > 0 && e.temporal_rows == 0,
                "{base}/{leaf} is static"
            );
            e.instances["Points3D:positions"]
        };
        assert_eq!(count("reachable"), bw.reachable.count());
        assert_eq!(count("barrier"), bw.barrier.count());
        assert_eq!(count("boundary"), bw.boundary.count() - bw.barrier.count());
        assert_eq!(
            rec.entities[&format!("{base}/reachable")].instances["Points3D:class_ids"],
            bw.reachable.count()
        );
        // Foot A stands on Example 1's beam: the nodes it closes, as their own cloud.
        assert!(bw.closed_by_structure.count() > 1000);
        assert_eq!(count("closed_by_structure"), bw.closed_by_structure.count());
    }
    for part in [
        "foot_a",
        "body_a",
        "foot_b",
        "body_b",
        "hip",
        "actuators",
        "hip_axes",
    ] {
        let e = &rec.entities[&format!("world/trajectory/robot/{part}")];
        assert!(e.timelines.contains("step"), "{part}");
        let e = &rec.entities[&format!("world/inspection/robot/{part}")];
        assert!(e.timelines.contains("barrier"), "{part}");
    }
    assert_eq!(
        rec.entities["world/trajectory/robot/actuators"].instances["LineStrips3D:strips"],
        8
    );
    // The hip is a box now, and the postures the beam forbids are on their own timeline.
    assert!(
        rec.entities["world/trajectory/robot/hip"]
            .instances
            .contains_key("Boxes3D:half_sizes")
    );
    for part in ["hip", "foot_b", "body_b"] {
        let e = &rec.entities[&format!("world/structure/robot/{part}")];
        assert!(e.timelines.contains("structure"), "{part}");
    }
    assert!(!rec.timelines["structure"].is_empty());
    assert_eq!(rec.timelines["step"].len(), traj.steps.len());
    assert_eq!(rec.timelines["barrier"].len(), 5);
    for name in ["u1_a", "v2_b"] {
        assert!(
            rec.entities
                .contains_key(&format!("plots/actuators/{name}"))
        );
    }
    assert!(rec.entities["plots/separation"].timelines.contains("step"));
    let events = &rec.entities["events"].texts;
    let hyrecro::trajectory::Outcome::Blocked { step, reason, .. } = &traj.outcome else {
        unreachable!()
    };
    assert!(
        events
            .iter()
            .any(|t| t.starts_with(&format!("step {step}: {reason}"))),
        "{events:?}"
    );
    assert!(reason.starts_with("blocked"));
    assert!(rec.entities["summary"].texts[0].contains("Example 1"));
    assert!(rec.entities.contains_key("world/scene/beams"));
}
