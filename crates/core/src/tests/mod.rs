//! White-box tests of the library: properties of the model's internals
//! (mechanisms and legs, interference, the broad phase, the certified
//! method's certificates, stances and footholds) that the public face does
//! not expose. Tests of what users run are in the repository's `tests/`.

mod broad_phase;
mod certified;
mod climbing;
mod interference;
mod kinematics;
mod proofs;
mod structure;

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::collision::Obb;

/// The repository's root (the core crate is `crates/core`).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A shipped scene (`assets/scenes/FILE`) with its grid set to `nodes`.
fn asset_scene(file: &str, nodes: &[usize]) -> crate::Scene {
    let mut scene = crate::Scene::from_file(&repo_root().join("assets/scenes").join(file)).unwrap();
    for (axis, &n) in scene.slice.grid.axes.iter_mut().zip(nodes) {
        axis.n = n;
    }
    scene
}

/// The overlaps (cm) of two boxes' projections on the 15 candidate
/// separating axes, written from scratch with vector algebra (not the
/// crate's SAT): each box's three axes and their cross products longer than
/// `parallel`, normalised. An axis with a negative overlap separates them.
fn projection_overlaps(a: &Obb, b: &Obb, parallel: f64) -> Vec<f64> {
    let axes_a: Vec<Vector3<f64>> = (0..3).map(|k| a.axes.column(k).into_owned()).collect();
    let axes_b: Vec<Vector3<f64>> = (0..3).map(|k| b.axes.column(k).into_owned()).collect();
    let mut axes = axes_a.clone();
    axes.extend(axes_b.iter().cloned());
    for u in &axes_a {
        for v in &axes_b {
            let c = u.cross(v);
            if c.norm() > parallel {
                axes.push(c.normalize());
            }
        }
    }
    let d = b.centre - a.centre;
    let radius = |o: &Obb, own: &[Vector3<f64>], n: &Vector3<f64>| -> f64 {
        (0..3)
            .map(|k| o.half_extents[k] * own[k].dot(n).abs())
            .sum()
    };
    axes.iter()
        .map(|n| radius(a, &axes_a, n) + radius(b, &axes_b, n) - d.dot(n).abs())
        .collect()
}
