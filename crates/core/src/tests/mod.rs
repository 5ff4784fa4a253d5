//! White-box tests of the library: properties of the model's internals
//! (mechanisms and legs, interference, the broad phase, the certified
//! method's certificates, stances and footholds) that the public face does
//! not expose. Tests of what users run are in the repository's `tests/`.

mod broad_phase;
mod certified;
mod climbing;
mod interference;
mod kinematics;
mod structure;

use std::path::{Path, PathBuf};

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
