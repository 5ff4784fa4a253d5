//! A slice of the workspace (`docs/model.md`, "Workspace by inverse
//! kinematics"): foot B's orientation — fixed, or a stack of orientations —
//! a grid of its positions in {A}, and the beams of the structure. Lengths
//! in cm, angles in radians (γ of a stack in degrees).

use nalgebra::{Rotation3, Vector3};

use crate::error::Result;
use crate::kinematics::{Case, Pose};
use crate::structure::Beam;
use crate::workspace::grid::Grid;
use crate::workspace::stack::Sweep;

/// A slice of the workspace: fixed orientation of foot B (or a stack of
/// orientations), a grid of positions, and the structure the robot climbs.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// Orientation ᴬR_B of foot B, the same at every node (R_0 of a stack).
    pub rotation: Rotation3<f64>,
    /// The orientation stack, if the slice sweeps its orientation; the
    /// grid then has its layers (`grid.layers == sweep.n`).
    pub sweep: Option<Sweep>,
    /// Grid of positions of foot B in {A} (cm).
    pub grid: Grid,
    /// The beams of the structure; those with `collide` are obstacles.
    pub beams: Vec<Beam>,
    /// Gravity g in {A} (m/s²), `None` for none (the paper's figures):
    /// with it every posture must also hold statically.
    pub gravity: Option<Vector3<f64>>,
}

impl Slice {
    /// The pose of foot B at position `p` (cm, in {A}) with the slice's
    /// orientation (layer 0 of a stack).
    pub fn pose_at(&self, p: &Vector3<f64>) -> Pose {
        self.pose_in(p, 0)
    }

    /// The pose of foot B at position `p` (cm, in {A}) in layer `k`.
    pub(crate) fn pose_in(&self, p: &Vector3<f64>, k: usize) -> Pose {
        Pose::from_parts((*p).into(), self.layer_rotation(k))
    }

    /// The pose of foot B at grid node `i`.
    pub fn node_pose(&self, i: usize) -> Pose {
        self.pose_in(&self.grid.position(i), self.grid.layer(i))
    }

    /// The orientation of layer `k`: R_k = Rot(axis, γ_k)·R_0 (R_0 without a
    /// sweep).
    pub fn layer_rotation(&self, k: usize) -> Rotation3<f64> {
        match &self.sweep {
            Some(s) => s.rotation(&self.rotation, k),
            None => self.rotation,
        }
    }

    /// The orientation at γ (degrees): Rot(axis, γ)·R_0, R_0 without a
    /// sweep.
    pub fn rotation_at(&self, gamma_deg: f64) -> Rotation3<f64> {
        match &self.sweep {
            Some(s) => s.rotation_at(&self.rotation, gamma_deg),
            None => self.rotation,
        }
    }

    /// The change of γ (degrees) from `from` to `to`, the shorter way round
    /// a 360° sweep.
    pub(crate) fn gamma_change(&self, from: f64, to: f64) -> f64 {
        self.sweep
            .as_ref()
            .map_or(to - from, |s| s.gamma_change(from, to))
    }

    /// γ (degrees) brought into [from, from + 360°) on a full-turn sweep;
    /// unchanged otherwise.
    pub(crate) fn normalise_gamma(&self, gamma_deg: f64) -> f64 {
        match &self.sweep {
            Some(s) if s.wraps() => s.from_deg + (gamma_deg - s.from_deg).rem_euclid(360.0),
            _ => gamma_deg,
        }
    }

    /// γ of layer `k` (degrees; 0 without a sweep).
    pub fn gamma_deg(&self, k: usize) -> f64 {
        self.sweep.as_ref().map_or(0.0, |s| s.gamma_deg(k))
    }

    /// Every layer's orientation.
    pub(crate) fn rotations(&self) -> Vec<Rotation3<f64>> {
        (0..self.grid.layers)
            .map(|k| self.layer_rotation(k))
            .collect()
    }

    /// The slice's IK case; refuses a stack whose layers mix the cases,
    /// naming the layers.
    pub fn case(&self) -> Result<Case> {
        crate::workspace::stack::common_case(&self.rotations(), "orientation.sweep")
    }

    /// The same slice swept as `sweep` says (`None`: a plain slice).
    pub fn with_sweep(&self, sweep: Option<Sweep>) -> Slice {
        let mut out = self.clone();
        out.grid.layers = sweep.map_or(1, |s| s.n);
        out.grid.wrap = sweep.is_some_and(|s| s.wraps() && s.n > 1);
        out.sweep = sweep;
        out
    }

    /// Whether some beam is an obstacle.
    pub fn has_structure(&self) -> bool {
        self.beams.iter().any(|b| b.collide)
    }

    /// The same slice for the robot alone: every beam drawn, none collides
    /// (the paper's figures; `--no-structure`).
    pub fn without_structure(&self) -> Slice {
        let mut alone = self.clone();
        for b in &mut alone.beams {
            b.collide = false;
        }
        alone
    }
}

impl Slice {
    /// The slice as plain JSON (rotation rows, stack, grid, beams), every
    /// field by name: its identity in cache keys and sweep hashes. Written
    /// by destructuring, so a field added to the slice cannot be left out.
    pub(crate) fn identity(&self) -> serde_json::Value {
        let Slice {
            rotation,
            sweep,
            grid,
            beams,
            gravity,
        } = self;
        let rows: [[f64; 3]; 3] = rotation.matrix().transpose().into();
        let mut identity = serde_json::json!({
            "rotation": rows,
            "sweep": sweep.as_ref().map(Sweep::identity),
            "grid": grid,
            "beams": beams.iter().map(Beam::identity).collect::<Vec<_>>(),
        });
        // Without gravity the identity (and every cache key) is as before.
        if let Some(g) = gravity {
            identity["gravity"] = serde_json::json!([g.x, g.y, g.z]);
        }
        identity
    }
}
