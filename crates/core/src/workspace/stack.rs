//! Orientation stacks (`docs/model.md`, "Stacks and branch changes"): a
//! slice whose orientation sweeps about an axis of frame {A}, layer k at
//! R_k = Rot(axis, γ_k)·R_0, computed as one grid with γ as an extra axis.

use nalgebra::{Rotation3, Unit, Vector3};

use crate::error::{Error, Result};
use crate::kinematics::{Case, planes_parallel};

/// A sweep of foot B's orientation: γ from `from_deg` to `to_deg` in `n`
/// layers about `axis` (frame {A}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// The axis, a unit vector of frame {A}.
    pub axis: Unit<Vector3<f64>>,
    /// First angle (degrees).
    pub from_deg: f64,
    /// Last angle (degrees), or the end of a full turn.
    pub to_deg: f64,
    /// Layers.
    pub n: usize,
}

/// Sweeps this close to 360° (degrees) are full turns.
const FULL_TURN_SLACK: f64 = 1e-9;

impl Sweep {
    /// A validated sweep; the error names `field` (`orientation.sweep`,
    /// `--sweep`).
    pub fn new(
        axis: Vector3<f64>,
        from_deg: f64,
        to_deg: f64,
        n: usize,
        field: &str,
    ) -> Result<Self> {
        if !(axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-9) {
            return Err(Error::invalid(
                format!("{field}.axis"),
                "must be \"x\", \"y\", \"z\" or a non-zero vector [x, y, z]",
            ));
        }
        if !(from_deg.is_finite() && to_deg.is_finite()) || to_deg <= from_deg {
            return Err(Error::invalid(
                format!("{field}.to"),
                format!("{to_deg}° must be a finite angle greater than from = {from_deg}°"),
            ));
        }
        if to_deg - from_deg > 360.0 + FULL_TURN_SLACK {
            return Err(Error::invalid(
                format!("{field}.to"),
                format!(
                    "the sweep covers {}°, more than a full turn",
                    to_deg - from_deg
                ),
            ));
        }
        if n < 1 {
            return Err(Error::invalid(format!("{field}.n"), "at least one layer"));
        }
        Ok(Sweep {
            axis: Unit::new_normalize(axis),
            from_deg,
            to_deg,
            n,
        })
    }

    /// The axis named `x`, `y` or `z`.
    pub fn named_axis(name: &str) -> Option<Vector3<f64>> {
        match name {
            "x" => Some(Vector3::x()),
            "y" => Some(Vector3::y()),
            "z" => Some(Vector3::z()),
            _ => None,
        }
    }

    /// The axis as a user writes it: `x`, `y`, `z`, or its components.
    pub(crate) fn axis_label(&self) -> String {
        for (name, v) in [
            ("x", Vector3::x()),
            ("y", Vector3::y()),
            ("z", Vector3::z()),
        ] {
            if (self.axis.into_inner() - v).norm() < 1e-12 {
                return name.to_string();
            }
        }
        let a = self.axis;
        format!("[{:.3}, {:.3}, {:.3}]", a.x, a.y, a.z)
    }

    /// Whether the sweep covers a full turn: then its n layers are evenly
    /// spaced without the end point, and the last neighbours the first.
    pub(crate) fn wraps(&self) -> bool {
        (self.to_deg - self.from_deg - 360.0).abs() <= FULL_TURN_SLACK
    }

    /// γ of layer `k` (degrees): linspace(from, to, n), or n values without
    /// the end point over a full turn.
    pub fn gamma_deg(&self, k: usize) -> f64 {
        if self.n == 1 {
            return self.from_deg;
        }
        let span = self.to_deg - self.from_deg;
        let steps = if self.wraps() { self.n } else { self.n - 1 };
        self.from_deg + span * k as f64 / steps as f64
    }

    /// The spacing of the layers (degrees).
    pub(crate) fn step_deg(&self) -> f64 {
        if self.n <= 1 {
            0.0
        } else {
            self.gamma_deg(1) - self.gamma_deg(0)
        }
    }

    /// The layer nearest to γ (degrees), wrapping over a full turn.
    pub fn nearest_layer(&self, gamma_deg: f64) -> usize {
        if self.n <= 1 {
            return 0;
        }
        let f = (gamma_deg - self.from_deg) / self.step_deg();
        if self.wraps() {
            (f.round().rem_euclid(self.n as f64)) as usize
        } else {
            f.round().clamp(0.0, (self.n - 1) as f64) as usize
        }
    }

    /// R_k = Rot(axis, γ_k)·R_0.
    pub(crate) fn rotation(&self, base: &Rotation3<f64>, k: usize) -> Rotation3<f64> {
        self.rotation_at(base, self.gamma_deg(k))
    }

    /// Rot(axis, γ)·R_0 at any γ (degrees): the orientation between layers.
    pub(crate) fn rotation_at(&self, base: &Rotation3<f64>, gamma_deg: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&self.axis, gamma_deg.to_radians()) * base
    }

    /// The signed change of γ (degrees) from `from` to `to`: the shorter
    /// way round over a full turn.
    pub(crate) fn gamma_change(&self, from: f64, to: f64) -> f64 {
        let d = to - from;
        if self.wraps() {
            (d + 180.0).rem_euclid(360.0) - 180.0
        } else {
            d
        }
    }
}

/// Checks that every layer of `rotations` is in the same IK case; returns
/// it (true: case 2). The error names the layers in the minority case.
pub(crate) fn common_case(rotations: &[Rotation3<f64>], field: &str) -> Result<Case> {
    let cases: Vec<bool> = rotations
        .iter()
        .map(|r| planes_parallel(r.matrix()))
        .collect();
    let parallel = cases.iter().filter(|&&c| c).count();
    if parallel == 0 || parallel == cases.len() {
        return Ok(if parallel > 0 { Case::Two } else { Case::One });
    }
    let minority = parallel * 2 <= cases.len();
    let layers: Vec<String> = cases
        .iter()
        .enumerate()
        .filter(|(_, c)| **c == minority)
        .map(|(k, _)| k.to_string())
        .collect();
    Err(Error::invalid(
        field,
        format!(
            "layers {} are in case {} (r33² {} 1) and the others in case {}: a stack must stay in one IK case (the branches differ between them); sweep a range that avoids these angles",
            layers.join(", "),
            if minority { 2 } else { 1 },
            if minority { "=" } else { "≠" },
            if minority { 1 } else { 2 }
        ),
    ))
}

impl Sweep {
    /// The stack as plain JSON (axis, from, to, n): its identity in cache
    /// keys and sweep hashes (every field, by destructuring).
    pub(crate) fn identity(&self) -> serde_json::Value {
        let Sweep {
            axis,
            from_deg,
            to_deg,
            n,
        } = self;
        let axis: [f64; 3] = axis.into_inner().into();
        serde_json::json!({"axis": axis, "from_deg": from_deg, "to_deg": to_deg, "n": n})
    }
}
