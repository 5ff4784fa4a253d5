//! Volumes and stacks are searched plane by plane (`docs/fast-method.md`,
//! "Volumes and stacks"): each plane as the 2D slice at its p_z and
//! orientation, starting from the witnesses of the plane before it. The
//! first plane is that slice exactly; every other plane holds (nearly)
//! every node its slice holds, and its witnesses are valid.

mod common;

use common::assert_witnesses_valid;
use hyrecro::kinematics::{Decision, d, wrap_angle};
use hyrecro::workspace::{Axis, Sweep};
use hyrecro::{Method, Options, Robot, Scene, Workspace, compute};
use nalgebra::{Rotation3, Vector3};

/// Example `n` at `nx`×`ny`, the robot alone.
fn scene(n: u8, nx: usize, ny: usize) -> Scene {
    let mut s = Scene::example(n).unwrap();
    s.slice = s.slice.without_structure();
    s.slice.grid.axes[0].n = nx;
    s.slice.grid.axes[1].n = ny;
    s
}

fn fast(scene: &Scene) -> Workspace {
    let mut o = Options::default();
    o.method = Method::Fast;
    compute(&Robot::default(), &scene.slice, &o).unwrap()
}

/// Compares plane `plane` (its nodes start at `start` in `ws`) with the
/// plain slice's workspace `single`: returns (nodes of the slice the plane
/// misses, nodes of the slice, nodes the plane finds beyond it), summed
/// over the branches.
fn against_slice(ws: &Workspace, start: usize, single: &Workspace) -> (usize, usize, usize) {
    let n = single.slice.grid.len();
    let (mut missed, mut total, mut extra) = (0, 0, 0);
    for (a, b) in single.branches.iter().zip(&ws.branches) {
        assert_eq!(a.branch, b.branch);
        for i in 0..n {
            match (a.reachable.contains(i), b.reachable.contains(start + i)) {
                (true, false) => missed += 1,
                (false, true) => extra += 1,
                _ => {}
            }
            total += usize::from(a.reachable.contains(i));
        }
    }
    (missed, total, extra)
}

/// The first plane is the slice bit for bit (the same witnesses).
fn assert_same_plane(ws: &Workspace, start: usize, single: &Workspace, what: &str) {
    for (a, b) in single.branches.iter().zip(&ws.branches) {
        for i in 0..single.slice.grid.len() {
            assert_eq!(
                a.witnesses.get(i),
                b.witnesses.get(start + i),
                "{what}, node {i}"
            );
        }
    }
}

/// Plane `what` of `ws` (nodes from `start`) against its slice's workspace
/// `single`: bit for bit when it is the first plane, else at most 1 % of
/// the slice's nodes missed. Returns [`against_slice`]'s counts.
fn assert_plane_holds_slice(
    ws: &Workspace,
    start: usize,
    single: &Workspace,
    what: &str,
) -> (usize, usize, usize) {
    if start == 0 {
        assert_same_plane(ws, 0, single, what);
    }
    let (m, t, e) = against_slice(ws, start, single);
    assert!(m * 100 <= t, "{what}: {m} of the slice's {t} nodes missed");
    (m, t, e)
}

/// A volume of Example 1 (p_z ∈ [−14, 14] cm, 9 planes): plane 0 is the
/// slice at p_z = −14 exactly; every plane misses at most 1 % of its
/// slice's nodes; the witnesses are valid in 3D.
#[test]
fn a_volume_holds_the_slice_of_every_plane() {
    let mut volume = scene(1, 41, 26);
    volume.slice.grid.axes[2] = Axis {
        min: -14.0,
        max: 14.0,
        n: 9,
    };
    let ws = fast(&volume);
    assert_witnesses_valid(&ws);
    let plane_len = 41 * 26;
    let (mut missed, mut total, mut extra) = (0, 0, 0);
    for iz in 0..9 {
        let mut single = volume.clone();
        single.slice.grid.axes[2] = Axis::fixed(volume.slice.grid.axes[2].value(iz));
        let single = fast(&single);
        let what = format!("plane {iz}");
        let (m, t, e) = assert_plane_holds_slice(&ws, iz * plane_len, &single, &what);
        (missed, total, extra) = (missed + m, total + t, extra + e);
    }
    assert!(total > 9 * 1000, "the volume reaches something: {total}");
    println!("volume: {missed} of {total} slice nodes missed, {extra} found beyond them");
}

/// A stack over a full turn: its first layer is the plain slice at R_0
/// bit for bit, the others hold their slices' nodes (at most 1 % missed);
/// the last layer neighbours the first; every witness is valid at its
/// layer's orientation, and the outputs carry the layer and γ.
#[test]
fn a_full_turn_stack_holds_its_slices_and_wraps() {
    let plain = scene(1, 21, 11);
    let mut stacked = plain.clone();
    let sweep = Sweep::new(Vector3::z(), -180.0, 180.0, 8, "sweep").unwrap();
    stacked.slice = stacked.slice.with_sweep(Some(sweep));
    let ws = fast(&stacked);
    let grid = ws.slice.grid;
    assert_eq!((grid.layers, grid.wrap), (8, true));
    assert_eq!(ws.slice.gamma_deg(4), 0.0);
    let n = grid.layer_len();
    for k in [0, 4, 7] {
        let mut at_k = plain.clone();
        at_k.slice.rotation = ws.slice.layer_rotation(k);
        let single = fast(&at_k);
        assert_plane_holds_slice(&ws, k * n, &single, &format!("layer {k}"));
    }
    // Layer 0 neighbours layer 7.
    let mut layers = Vec::new();
    grid.for_each_neighbour(5 + 21 * 5, true, |n| layers.push(grid.layer(n)));
    assert!(layers.contains(&7) && layers.contains(&1), "{layers:?}");
    assert_witnesses_valid(&ws);
    let dir = tempfile::tempdir().unwrap();
    let mut tables = hyrecro::workspace::Tables::default();
    (tables.parquet, tables.csv) = (false, true);
    hyrecro::workspace::write_all(dir.path(), &ws, &Robot::default(), "stack", tables).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("nodes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 21 * 11 * 8 * 2);
    for r in &rows {
        let iw: usize = r[16].parse().unwrap();
        let gamma: f64 = r[17].parse().unwrap();
        assert_eq!(gamma, -180.0 + 45.0 * iw as f64);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["sweep"]["layers"], 8);
    assert_eq!(summary["sweep"]["wraps"], true);
    assert_eq!(summary["branch_changes"]["count"], 0);
}

/// A decision carried to a turn of foot B about its own z axis keeps leg
/// B's body axis and the hip axis where they were in {A}; carried to the
/// same orientation it is itself; carried to a tilted one its axes are
/// turned into the new plane of leg B (the closest unit vectors in it).
#[test]
fn a_carried_decision_keeps_leg_b_and_the_hip_where_they_were() {
    let from = Rotation3::from_euler_angles(0.3, -0.2, 0.7);
    let about_own_z = from * Rotation3::from_axis_angle(&Vector3::z_axis(), 0.35);
    let tilted = Rotation3::from_euler_angles(0.9, 0.4, -0.1);
    let close = |a: f64, b: f64| wrap_angle(a - b).abs() < 1e-12;
    for k in 0..50 {
        let x = f64::from(k);
        let dv = Decision {
            phi1_b: (0.37 * x).sin() * 1.5,
            psi_b: 54.0 + x * 0.3,
            alpha_b: (0.91 * x).cos() * 3.0,
        };
        let same = dv.carried(from.matrix(), from.matrix());
        assert!(close(same.phi1_b, dv.phi1_b) && close(same.alpha_b, dv.alpha_b));
        assert_eq!(same.psi_b, dv.psi_b);
        for (to, exact) in [(about_own_z, true), (tilted, false)] {
            let c = dv.carried(from.matrix(), to.matrix());
            assert_eq!(c.psi_b, dv.psi_b);
            for (before, after) in [(dv.phi1_b, c.phi1_b), (dv.alpha_b, c.alpha_b)] {
                let axis = from * d(before);
                let normal = to * Vector3::z();
                let in_plane = (axis - normal * normal.dot(&axis)).normalize();
                let carried = to * d(after);
                assert!(
                    (carried - in_plane).norm() < 1e-9,
                    "{k}: {carried} ≠ {in_plane}"
                );
                if exact {
                    assert!((carried - axis).norm() < 1e-9, "{k}: turned about z");
                }
            }
        }
    }
}
