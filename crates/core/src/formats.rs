//! The model's values as files write them (`hyrecro fk`/`ik`, plan.json,
//! and every later JSON output): angles in degrees, lengths in cm,
//! rotations as the rows of their matrix. One home for these forms, so that
//! every file spells a posture, a pose and a branch the same way.

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use crate::kinematics::{Branch, Posture};

/// A posture as files write it: the eight intermediate coordinates of
/// [`Posture`], angles in degrees, lengths in cm (`hyrecro fk`'s input).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PostureRecord {
    /// φ1A (degrees).
    pub phi1_a: f64,
    /// φ2A (degrees).
    pub phi2_a: f64,
    /// ψA (cm).
    pub psi_a: f64,
    /// θA (degrees).
    pub theta_a: f64,
    /// φ1B (degrees).
    pub phi1_b: f64,
    /// φ2B (degrees).
    pub phi2_b: f64,
    /// ψB (cm).
    pub psi_b: f64,
    /// θB (degrees).
    pub theta_b: f64,
}

impl From<&Posture> for PostureRecord {
    fn from(q: &Posture) -> Self {
        PostureRecord {
            phi1_a: q.phi1_a.to_degrees(),
            phi2_a: q.phi2_a.to_degrees(),
            psi_a: q.psi_a,
            theta_a: q.theta_a.to_degrees(),
            phi1_b: q.phi1_b.to_degrees(),
            phi2_b: q.phi2_b.to_degrees(),
            psi_b: q.psi_b,
            theta_b: q.theta_b.to_degrees(),
        }
    }
}

impl PostureRecord {
    /// The posture (radians, cm).
    pub fn to_posture(&self) -> Posture {
        Posture {
            phi1_a: self.phi1_a.to_radians(),
            phi2_a: self.phi2_a.to_radians(),
            psi_a: self.psi_a,
            theta_a: self.theta_a.to_radians(),
            phi1_b: self.phi1_b.to_radians(),
            phi2_b: self.phi2_b.to_radians(),
            psi_b: self.psi_b,
            theta_b: self.theta_b.to_radians(),
        }
    }
}

/// A branch as files write it: σ1 (0 in case 2, where it does not exist)
/// and σ2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct BranchRecord {
    /// σ1 = sign sin(θA − θB) ∈ {−1, 1}, 0 in case 2.
    pub sigma1: i8,
    /// σ2 = sign cos θA ∈ {−1, 1}.
    pub sigma2: i8,
}

impl From<Branch> for BranchRecord {
    fn from(b: Branch) -> Self {
        BranchRecord {
            sigma1: b.sigma1_or_zero(),
            sigma2: b.sigma2(),
        }
    }
}

/// The rows of a rotation matrix, with no negative zero (−0.0 written as
/// 0.0).
pub fn rotation_rows(r: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)] + 0.0))
}
