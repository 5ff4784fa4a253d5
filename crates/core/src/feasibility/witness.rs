//! Witnesses: for each (node, branch) found reachable, the decision
//! variables of one feasible posture, stored in f32 (12 bytes).

use crate::kinematics::Decision;

/// The decision variables of a feasible posture as stored: φ1B (rad),
/// ψB (cm), αB (rad), each rounded to f32. The posture re-solved from the
/// stored values is exactly the one the kernel checked (candidates are
/// rounded before their last check).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Witness {
    phi1_b: f32,
    psi_b: f32,
    alpha_b: f32,
}

impl Witness {
    /// The witness of `dv` (each variable rounded to f32).
    pub(crate) fn new(dv: &Decision) -> Self {
        Witness {
            phi1_b: dv.phi1_b as f32,
            psi_b: dv.psi_b as f32,
            alpha_b: dv.alpha_b as f32,
        }
    }

    /// The decision variables, exactly as stored (φ1B, αB in rad, ψB in cm).
    pub(crate) fn decision(&self) -> Decision {
        Decision {
            phi1_b: f64::from(self.phi1_b),
            psi_b: f64::from(self.psi_b),
            alpha_b: f64::from(self.alpha_b),
        }
    }
}

/// One branch's witnesses over a grid: a [`Witness`] or nothing per node,
/// 12 bytes a node.
#[derive(Debug, Clone)]
pub struct Witnesses {
    /// Per node (φ1B, ψB, αB); NaN φ1B marks "no witness" (private).
    values: Vec<[f32; 3]>,
}

const NONE: [f32; 3] = [f32::NAN; 3];

impl Witnesses {
    /// No witness at any of `len` nodes.
    pub(crate) fn new(len: usize) -> Self {
        Witnesses {
            values: vec![NONE; len],
        }
    }

    /// Number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.values.len()
    }

    /// The witness of node `i`, if the node was found reachable.
    #[inline]
    pub fn get(&self, i: usize) -> Option<Witness> {
        let [phi1_b, psi_b, alpha_b] = self.values[i];
        (!phi1_b.is_nan()).then_some(Witness {
            phi1_b,
            psi_b,
            alpha_b,
        })
    }

    /// Whether node `i` has a witness.
    #[inline]
    pub(crate) fn contains(&self, i: usize) -> bool {
        !self.values[i][0].is_nan()
    }

    /// Stores the witness of node `i`.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, w: Witness) {
        self.values[i] = [w.phi1_b, w.psi_b, w.alpha_b];
    }

    /// Removes the witnesses of the nodes where `drop` holds.
    pub(crate) fn remove_where(&mut self, drop: impl Fn(usize) -> bool) {
        for (i, v) in self.values.iter_mut().enumerate() {
            if drop(i) {
                *v = NONE;
            }
        }
    }

    /// The column {f(i) : i < len}, evaluated in parallel (rayon).
    pub(crate) fn from_par_fn(len: usize, f: impl Fn(usize) -> Option<Witness> + Sync) -> Self {
        use rayon::prelude::*;
        Witnesses {
            values: (0..len)
                .into_par_iter()
                .map(|i| f(i).map_or(NONE, |w| [w.phi1_b, w.psi_b, w.alpha_b]))
                .collect(),
        }
    }
}

impl PartialEq for Witnesses {
    /// Equal when the same nodes have witnesses and the stored values are
    /// bit-for-bit the same.
    fn eq(&self, other: &Self) -> bool {
        self.values.len() == other.values.len()
            && self
                .values
                .iter()
                .zip(&other.values)
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits))
    }
}
