//! Code shared by the integration tests: reading an `.rrd` recording back
//! (which entities it holds, on which timelines, with how many instances
//! and which texts) with the SDK's own decoder, an error's full message,
//! and the check that a command succeeded, and the check that a workspace's
//! witnesses are valid postures.

#![allow(dead_code)] // each test binary uses its own part

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Output;

use rerun::external::arrow::array::{Array, StringArray};
use rerun::log::{Chunk, LogMsg};

/// What a recording holds for one entity path.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EntitySummary {
    /// Rows logged as static data.
    pub static_rows: usize,
    /// Rows logged on some timeline.
    pub temporal_rows: usize,
    /// Timelines the entity was logged on (besides static).
    pub timelines: BTreeSet<String>,
    /// Instances in the last row of each component, e.g. `Points3D:positions` → 23750.
    pub instances: BTreeMap<String, usize>,
    /// Every text of `TextLog:text` / `TextDocument:text`, in file order.
    pub texts: Vec<String>,
    /// Every string value of every component, by component, in file order.
    pub strings: BTreeMap<String, Vec<String>>,
}

/// What a recording holds: its recording store and its blueprint.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingSummary {
    /// The recording store.
    pub store: Store,
    /// Messages in the blueprint store (the default layout).
    pub blueprint_messages: usize,
    /// The blueprint store's entities (views, containers, panels).
    pub blueprint: Store,
}

/// The entities and timelines of one store.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Store {
    /// Entities by path (without the leading `/`).
    pub entities: BTreeMap<String, EntitySummary>,
    /// Distinct time values per timeline.
    pub timelines: BTreeMap<String, BTreeSet<i64>>,
}

/// An error and its causes, as the `hyrecro` binary prints them.
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text += &format!(": {s}");
        source = s.source();
    }
    text
}

/// Decodes an `.rrd` file with the SDK's own decoder; panics (failing the
/// test) on a file that does not decode.
pub fn read_recording(path: &Path) -> RecordingSummary {
    let file = std::fs::File::open(path).expect("the recording opens");
    let reader = std::io::BufReader::new(file);
    let mut summary = RecordingSummary::default();
    for msg in re_log_encoding::DecoderApp::decode_lazy(reader) {
        let msg = msg.expect("the recording decodes");
        let LogMsg::ArrowMsg(store, arrow) = msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        if store.is_blueprint() {
            summary.blueprint_messages += 1;
            add_chunk(&mut summary.blueprint, &chunk);
            continue;
        }
        add_chunk(&mut summary.store, &chunk);
    }
    summary
}

fn add_chunk(summary: &mut Store, chunk: &Chunk) {
    let path = chunk.entity_path().to_string();
    let entity = summary
        .entities
        .entry(path.trim_start_matches('/').to_string())
        .or_default();
    if chunk.is_static() {
        entity.static_rows += chunk.num_rows();
    } else {
        entity.temporal_rows += chunk.num_rows();
    }
    for (name, column) in chunk.timelines() {
        entity.timelines.insert(name.to_string());
        summary
            .timelines
            .entry(name.to_string())
            .or_default()
            .extend(column.times_raw().iter().copied());
    }
    for column in chunk.components().values() {
        let name = column.descriptor.component.to_string();
        let list = &column.list_array;
        if list.is_empty() {
            continue;
        }
        entity
            .instances
            .insert(name.clone(), list.value_length(list.len() - 1) as usize);
        if let Some(strings) = list.values().as_any().downcast_ref::<StringArray>() {
            let values = (0..strings.len()).map(|k| strings.value(k).to_string());
            if name.ends_with(":text") {
                entity.texts.extend(values.clone());
            }
            entity
                .strings
                .entry(name.clone())
                .or_default()
                .extend(values);
        }
    }
}

/// Asserts that a command exited successfully, showing its stderr if not.
pub fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every witness re-solves to a posture whose FK is the node's pose, within
/// limits and without interference, on the branch it is stored for.
pub fn assert_witnesses_valid(ws: &hyrecro::Workspace) {
    let robot = hyrecro::Robot::default();
    for (b, bw) in ws.branches.iter().enumerate() {
        for i in bw.reachable.iter() {
            let q = ws.witness_posture(&robot, b, i).expect("witness solves");
            let pose = hyrecro::forward(&robot, &q);
            let target = ws.pose(i);
            let err = (pose.translation.vector - target.translation.vector)
                .abs()
                .max()
                + (pose.rotation.matrix() - target.rotation.matrix())
                    .abs()
                    .max();
            assert!(err < 1e-9, "node {i}: FK error {err}");
            let a = hyrecro::assess(&robot, &q);
            assert!(a.limits.is_ok(), "node {i}: {:?}", a.limits);
            assert!(
                !a.interference.interferes(),
                "node {i}: {:?}",
                a.interference
            );
            assert_eq!(hyrecro::Branch::of_posture(&q, ws.case), bw.branch);
        }
    }
}

/// The scene `assets/scenes/FILE` with `nodes` nodes along its first axes
/// (p_x, then p_y, then p_z; the others as the file has them).
pub fn asset_scene(file: &str, nodes: &[usize]) -> hyrecro::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(file);
    let mut scene = hyrecro::Scene::from_file(&path).unwrap();
    for (axis, &n) in scene.slice.grid.axes.iter_mut().zip(nodes) {
        axis.n = n;
    }
    scene
}

/// The rows of `component` (a fixed-size list of f32, e.g.
/// `Transform3D:translation`) logged to `entity` on `timeline`, as (time,
/// values) in file order.
pub fn f32_rows(
    path: &Path,
    entity: &str,
    component: &str,
    timeline: &str,
) -> Vec<(i64, Vec<f32>)> {
    use rerun::external::arrow::array::{FixedSizeListArray, Float32Array};
    let file = std::fs::File::open(path).expect("the recording opens");
    let mut out = Vec::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("the recording decodes") else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        if store.is_blueprint() || chunk.entity_path().to_string().trim_start_matches('/') != entity
        {
            continue;
        }
        let Some(times) = chunk
            .timelines()
            .iter()
            .find(|(n, _)| n.as_str() == timeline)
            .map(|(_, c)| c.times_raw().to_vec())
        else {
            continue;
        };
        for column in chunk.components().values() {
            if column.descriptor.component.as_str() != component {
                continue;
            }
            let list = &column.list_array;
            for (row, &t) in times.iter().enumerate() {
                if list.is_null(row) {
                    continue;
                }
                let cell = list.value(row);
                let fixed = cell
                    .as_any()
                    .downcast_ref::<FixedSizeListArray>()
                    .expect("fixed-size lists");
                let values = fixed
                    .values()
                    .as_any()
                    .downcast_ref::<Float32Array>()
                    .expect("f32 values");
                out.push((t, values.values().to_vec()));
            }
        }
    }
    out
}

/// climb.json's and plan.json's pose record (`position` cm, `rotation` rows).
pub fn pose_of(v: &serde_json::Value) -> hyrecro::kinematics::Pose {
    let p: Vec<f64> = serde_json::from_value(v["position"].clone()).unwrap();
    let rows: Vec<Vec<f64>> = serde_json::from_value(v["rotation"].clone()).unwrap();
    let m = nalgebra::Matrix3::from_fn(|i, j| rows[i][j]);
    hyrecro::kinematics::Pose::from_parts(
        nalgebra::Translation3::new(p[0], p[1], p[2]),
        nalgebra::Rotation3::from_matrix_unchecked(m),
    )
}

/// climb.json's posture record (degrees, cm) as a posture.
pub fn posture_of(v: &serde_json::Value) -> hyrecro::kinematics::Posture {
    let f = |k: &str| v[k].as_f64().unwrap();
    hyrecro::kinematics::Posture {
        phi1_a: f("phi1_a").to_radians(),
        phi2_a: f("phi2_a").to_radians(),
        psi_a: f("psi_a"),
        theta_a: f("theta_a").to_radians(),
        phi1_b: f("phi1_b").to_radians(),
        phi2_b: f("phi2_b").to_radians(),
        psi_b: f("psi_b"),
        theta_b: f("theta_b").to_radians(),
    }
}

/// The shipped robot with its magnet's pull, its actuators' force and its
/// hip motors' torque all `f` times the shipped ones, written to `dir`.
pub fn robot_times(dir: &Path, f: f64) -> std::path::PathBuf {
    let scale = |text: String, key: &str, value: f64| {
        let shipped = format!("{key} = {value:?}");
        assert!(
            text.contains(&shipped),
            "the shipped robot states {shipped}"
        );
        text.replace(&shipped, &format!("{key} = {:?}", value * f))
    };
    let text = hyrecro::robot::DEFAULT_ROBOT_TOML.to_string();
    let text = scale(text, "holding_force_n", 200.0);
    let text = scale(text, "max_force_n", 100.0);
    let text = scale(text, "max_torque_nm", 4.1);
    let path = dir.join(format!("robot_times_{f}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The shipped robot with a ten times stronger magnet and hip motors and
/// twenty times stronger actuators, written to `dir`: it holds under the
/// Earth's gravity where the shipped one cannot (docs/benchmarks.md,
/// "Climbs under gravity").
pub fn strong_robot(dir: &Path) -> std::path::PathBuf {
    let text = hyrecro::robot::DEFAULT_ROBOT_TOML
        .replace("holding_force_n = 200.0", "holding_force_n = 2000.0")
        .replace("max_force_n = 100.0", "max_force_n = 2000.0")
        .replace("max_torque_nm = 4.1", "max_torque_nm = 41.0");
    let path = dir.join("strong.toml");
    std::fs::write(&path, text).unwrap();
    path
}
