//! A climb's recording follows the robot (docs/viewer.md, "Climbs"): the
//! follow view tracks a camera logged at every motion sample, which stands
//! within 3 m of the hip, looks at it, and has the step's next foothold in
//! its field of view; the `step` timeline has one entry per step.

mod common;

use common::{pose_of, posture_of};

use std::process::Command;

use hyrecro::Robot;
use hyrecro::collision::{Part, RobotBoxes};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;

#[test]
fn the_follow_camera_frames_the_hip_and_the_next_foothold_on_the_tower() {
    check_follow("tower.toml");
}

#[test]
fn the_follow_camera_frames_the_hip_and_the_next_foothold_on_the_72_bar_truss() {
    check_follow("fox_schmit_72_bar.toml");
}

fn check_follow(file: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (json, rrd) = (dir.path().join("climb.json"), dir.path().join("climb.rrd"));
    let structure = format!("{}/assets/structures/{file}", env!("CARGO_MANIFEST_DIR"));
    let structure = structure.as_str();
    let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args([
            "climb",
            "--quiet",
            "--no-gravity",
            "--structure",
            structure,
            "--out",
        ])
        .arg(&json)
        .arg("--save")
        .arg(&rrd)
        .output()
        .unwrap();
    common::assert_success(&out);
    let climb: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let steps = climb["steps"].as_array().unwrap();
    let robot = Robot::default();
    // The hip, the next foothold and the robot's box corners at every
    // sample, in recording order.
    let mut expected: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::new();
    let mut corners: Vec<Vec<Vector3<f64>>> = Vec::new();
    for step in steps {
        let fixed = pose_of(&step["fixed_pose"]);
        let next = pose_of(&step["to"]["pose"]).translation.vector;
        for m in step["motion"].as_array().unwrap() {
            let boxes = RobotBoxes::new(&robot, &posture_of(&m["posture"]));
            let hip = boxes.part(Part::Hip).centre;
            expected.push((fixed.transform_point(&hip.into()).coords, next));
            let mut all = Vec::new();
            for part in Part::ALL {
                let b = boxes.part(part);
                for corner in 0..8 {
                    let sign = |bit: usize| if corner & bit == 0 { -1.0 } else { 1.0 };
                    let local =
                        Vector3::new(sign(1), sign(2), sign(4)).component_mul(&b.half_extents);
                    let p = b.centre + b.axes * local;
                    all.push(fixed.transform_point(&p.into()).coords);
                }
            }
            corners.push(all);
        }
    }
    let eyes = common::f32_rows(
        &rrd,
        "world/climb/follow",
        "Transform3D:translation",
        "climb",
    );
    let turns = common::f32_rows(
        &rrd,
        "world/climb/follow",
        "Transform3D:quaternion",
        "climb",
    );
    assert_eq!(eyes.len(), expected.len(), "a camera pose per sample");
    assert_eq!(turns.len(), expected.len());
    let fov = (hyrecro::logging::FOLLOW_FOV_DEG.to_radians() * 0.5).tan();
    let mut smallest = f64::INFINITY;
    for k in (0..expected.len()).step_by(7) {
        let (hip, next) = expected[k];
        assert_eq!(eyes[k].0, k as i64, "sample {k} on timeline climb");
        let eye = Vector3::from_fn(|i, _| f64::from(eyes[k].1[i]));
        let q = &turns[k].1;
        let r = UnitQuaternion::from_quaternion(Quaternion::new(
            f64::from(q[3]),
            f64::from(q[0]),
            f64::from(q[1]),
            f64::from(q[2]),
        ));
        let d = hip - eye;
        assert!(
            d.norm() <= 300.0,
            "sample {k}: the eye {:.0} cm from the hip",
            d.norm()
        );
        // RDF: the camera's z axis is its line of sight.
        let forward = r * Vector3::z();
        assert!(
            forward.dot(&d.normalize()) > 0.9999,
            "sample {k}: looks at the hip"
        );
        let c = r.inverse() * (next - eye);
        assert!(c.z > 0.0, "sample {k}: the next foothold before the camera");
        assert!(
            (c.y / c.z).abs() <= fov && (c.x / c.z).abs() <= 1.6 * fov,
            "sample {k}: the next foothold in view ({:.2}, {:.2} of {fov:.2})",
            c.x / c.z,
            c.y / c.z
        );
        // The robot fills a clear part of the view: its boxes span at
        // least a tenth of the image's height or width (the camera backs
        // off to frame a far next foothold as well; the smallest share is
        // printed).
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &corners[k] {
            let c = r.inverse() * (p - eye);
            let image = [c.x / c.z / (1.6 * fov), c.y / c.z / fov];
            for i in 0..2 {
                lo[i] = lo[i].min(image[i]);
                hi[i] = hi[i].max(image[i]);
            }
        }
        let span = (0.5 * (hi[0] - lo[0])).max(0.5 * (hi[1] - lo[1]));
        assert!(
            span >= 0.1,
            "sample {k}: the robot spans {span:.2} of the view"
        );
        smallest = smallest.min(span);
    }
    eprintln!("{file}: the robot spans at least {smallest:.2} of the follow view");
    let summary = common::read_recording(&rrd);
    assert_eq!(
        summary.store.timelines["step"].len(),
        steps.len(),
        "one entry per step on timeline `step`"
    );
    let tracked = summary
        .blueprint
        .entities
        .values()
        .flat_map(|e| {
            e.strings
                .get("EyeControls3D:tracking_entity")
                .into_iter()
                .flatten()
        })
        .any(|p| p.trim_start_matches('/') == "world/climb/follow");
    assert!(tracked, "a view tracks the follow camera");
}
