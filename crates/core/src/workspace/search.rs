//! The fast method's search at one (node, branch): the neighbours'
//! witnesses, a local search around them, and a stratified search of leg
//! B's angle box matched to Monte Carlo's budget (`docs/fast-method.md`).
//!
//! Decision variables are (φ1B, ψB) in case 1 and (φ1B, αB, ψB) in case 2
//! (radians, cm). Every candidate is tested with the kernel,
//! [`NodeProblem::feasible`], which applies the cheapest rejections first.

use std::f64::consts::PI;

use rand::Rng;
use rand::rngs::SmallRng;

use crate::feasibility::Witness;
use crate::feasibility::kernel::{FrameCache, NodeProblem, Phi1, Phi2};
use crate::feasibility::sampling::{PsiDraw, round_decision};
use crate::kinematics::{Decision, wrap_angle};

/// Budgets and radii of the fast method's search at one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LocalSearch {
    /// Candidates drawn around the neighbours' witnesses.
    pub local_samples: usize,
    /// The stratified search of leg B's angle box afterwards (`None`: none).
    pub lattice: Option<Lattice>,
    /// Largest perturbation of φ1B and αB around a witness (rad).
    pub angle_radius: f64,
    /// Largest perturbation of ψB around a witness (cm).
    pub psi_radius: f64,
}

/// Radii of the local search (deg), cycled through per anchor, each capped
/// by [`LocalSearch::angle_radius`]; ψB windows scale with them.
const RADII_DEG: [f64; 4] = [2.0, 6.0, 18.0, 54.0];

/// Every `NEAR_EVERY`-th local candidate draws ψB near the anchor's ψB; the
/// others try the ends of the narrowed ψB interval, then a uniform ψB.
const NEAR_EVERY: usize = 4;

/// The local search: `local_samples` angle pairs around the anchors in
/// turn — φ1B and φ2B perturbed uniformly within a radius cycling through
/// [`RADII_DEG`], projected onto the faces of leg B's angle box when they
/// leave it (R_σ often shrinks onto a face near the workspace edge) — each
/// completed by ψB drawn near the anchor's ψB, or at both ends of every
/// piece of the narrowed interval and once uniformly ([`PsiDraw::Ends`]):
/// at the ends a constraint is active, and near the edge of the workspace
/// R_σ is often a sliver along one.
fn local_search(
    problem: &NodeProblem,
    anchors: &[Decision],
    search: &LocalSearch,
    rng: &mut SmallRng,
) -> Option<Decision> {
    if anchors.is_empty() {
        return None;
    }
    let face = problem.face();
    (0..search.local_samples).find_map(|k| {
        let a = anchors[k % anchors.len()];
        let level = (k / anchors.len()) % RADII_DEG.len();
        let radius = RADII_DEG[level].to_radians().min(search.angle_radius);
        let scale = radius / search.angle_radius;
        let phi1_b = (a.phi1_b + rng.random_range(-radius..=radius)).clamp(-face, face);
        let alpha_b = match problem.fixed_alpha_b() {
            Some(fixed) => fixed,
            None => {
                let phi2_b = wrap_angle(a.alpha_b - a.phi1_b) + rng.random_range(-radius..=radius);
                phi1_b + phi2_b.clamp(-face, face)
            }
        };
        let draw = if k % NEAR_EVERY == 0 {
            PsiDraw::Near {
                centre: a.psi_b,
                radius: search.psi_radius * scale,
            }
        } else {
            PsiDraw::Ends
        };
        problem.try_angles(phi1_b, alpha_b, draw, rng)
    })
}

/// The continuation step of the fast method: the first of the neighbours'
/// witnesses `anchors` that is feasible at this node, if any.
pub(crate) fn exact_anchor(problem: &NodeProblem, anchors: &[Decision]) -> Option<Witness> {
    let mut cache = FrameCache::default();
    anchors
        .iter()
        .find_map(|a| exact_anchor_cached(problem, a, &mut cache))
}

/// [`exact_anchor`] for a single anchor, reusing `cache` across nodes.
pub(crate) fn exact_anchor_cached(
    problem: &NodeProblem,
    anchor: &Decision,
    cache: &mut FrameCache,
) -> Option<Witness> {
    let dv = round_decision(problem.normalise(*anchor));
    problem
        .feasible_cached(&dv, cache)
        .then(|| Witness::new(&dv))
}

/// The fast method's test of one (node, branch): the neighbours' witnesses
/// `anchors` first, then the distinct witnesses `farther()` returns (of
/// nodes a few steps away), then the local search around the neighbours'
/// witnesses ([`local_search`]), then the stratified search of
/// [`stratified_search`].
pub(crate) fn fast_node(
    problem: &NodeProblem,
    anchors: &[Decision],
    farther: impl FnOnce() -> Vec<Decision>,
    search: &LocalSearch,
    rng: &mut SmallRng,
) -> Option<Witness> {
    if problem.blocked() {
        return None;
    }
    if let Some(w) = exact_anchor(problem, anchors) {
        return Some(w);
    }
    if search.local_samples > 0 {
        if let Some(w) = exact_anchor(problem, &farther()) {
            return Some(w);
        }
        // Witnesses are copied from node to node: search around each
        // distinct one. (Searching around the farther ones as well, or
        // instead, finds fewer of Monte Carlo's nodes for the same budget.)
        let mut near: Vec<Decision> = Vec::with_capacity(anchors.len());
        for a in anchors {
            if !near.contains(a) {
                near.push(*a);
            }
        }
        if let Some(dv) = local_search(problem, &near, search, rng) {
            return Some(Witness::new(&dv));
        }
    }
    let lattice = search.lattice.as_ref()?;
    stratified_search(problem, lattice, rng).map(|dv| Witness::new(&dv))
}

/// The cells of a lattice over leg B's angle box that make a search with
/// one full-length ψB draw per cell as likely as the paper's Monte Carlo
/// with `samples` draws to hit R_σ: `samples` times the share of Monte
/// Carlo's angle box that leg B's angle box covers, (φ_max/π)² in case 2
/// ((φ1B, αB) ∈ [−π, π]² against (φ1B, φ2B) ∈ [−φ_max, φ_max]²) and φ_max/π
/// in case 1.
pub(crate) fn equivalent_cells(samples: usize, phi_max: f64, parallel: bool) -> f64 {
    let share = (phi_max / PI).min(1.0);
    let share = if parallel { share * share } else { share };
    samples as f64 * share
}

/// Plan of a [`stratified_search`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lattice {
    /// Cells per axis of leg B's angle box (φ1B, and φ2B in case 2).
    pub per_axis: usize,
    /// Monte Carlo's budget as [`equivalent_cells`].
    pub equivalent_cells: f64,
}

impl Lattice {
    /// A lattice of about `cells` cells (a square one in case 2) matching
    /// Monte Carlo's budget `equivalent_cells`.
    pub(crate) fn new(cells: f64, equivalent_cells: f64, parallel: bool) -> Self {
        let per_axis = if parallel { cells.sqrt() } else { cells };
        Lattice {
            per_axis: (per_axis.ceil() as usize).max(1),
            equivalent_cells,
        }
    }

    /// Expected ψB draws at a point whose narrowed interval is as long as
    /// Monte Carlo's ψB range.
    fn weight(&self, parallel: bool) -> f64 {
        let cells = if parallel {
            (self.per_axis * self.per_axis) as f64
        } else {
            self.per_axis as f64
        };
        self.equivalent_cells / cells
    }
}

/// Stratified search of leg B's angle box, (φ1B, φ2B) ∈ [−φ_max, φ_max]² in
/// case 2 (φ1B alone in case 1), cut into a lattice of equal cells: one
/// point per cell, uniform in it, completed by ψB draws uniform in the
/// narrowed interval J of leg B, the hip and leg A's necessary conditions,
/// which holds every feasible ψB and lies within Monte Carlo's ψB range W.
/// A point gets `weight`·|J|/W draws in expectation, with `weight` =
/// [`equivalent_cells`] / cells: the candidates then have at least Monte
/// Carlo's density everywhere in the region where R_σ can lie, so the
/// expected number of feasible candidates is at least that of Monte Carlo's
/// n_t draws, whatever the lattice size; the lattice only sets how evenly
/// the candidates spread.
///
/// The faces of the box (a joint at its limit) get one point per cell edge
/// and at least one draw each: near the edge of the workspace R_σ often
/// shrinks onto a face, a sliver that sampling by area rarely hits. In case
/// 2 the point of cell (i, j) is (φ1B_i, φ2B_j), φ1B_i uniform in column i
/// and φ2B_j uniform in row j, so the trigonometry of a lattice costs 2m
/// sine-cosine pairs, not 2m². The first feasible candidate is returned.
pub(crate) fn stratified_search(
    problem: &NodeProblem,
    lattice: &Lattice,
    rng: &mut SmallRng,
) -> Option<Decision> {
    if problem.blocked() {
        return None;
    }
    let phi_max = problem.phi_max();
    let face = problem.face();
    let m = lattice.per_axis;
    let step = 2.0 * phi_max / m as f64;
    let jittered = |k: usize, rng: &mut SmallRng| {
        (-phi_max + (k as f64 + rng.random::<f64>()) * step).clamp(-face, face)
    };
    match problem.fixed_alpha_b() {
        Some(alpha_b) => {
            let weight = lattice.weight(false);
            // φ1B at its limits, then φ2B = αB − φ1B at its limits.
            let faces = [-face, face, alpha_b - face, alpha_b + face];
            let points: Vec<f64> = (0..m).map(|i| jittered(i, rng)).collect();
            faces
                .iter()
                .find_map(|&phi1_b| problem.try_angles(phi1_b, alpha_b, PsiDraw::Uniform, rng))
                .or_else(|| {
                    points
                        .iter()
                        .find_map(|&phi1_b| problem.try_point(phi1_b, alpha_b, weight, rng))
                })
        }
        None => {
            let weight = lattice.weight(true);
            let columns: Vec<_> = (0..m).map(|i| problem.phi1(jittered(i, rng))).collect();
            let rows: Vec<_> = (0..m).map(|j| problem.phi2(jittered(j, rng))).collect();
            let face_columns = [problem.phi1(-face), problem.phi1(face)];
            let face_rows = [problem.phi2(-face), problem.phi2(face)];
            let sweep =
                |ones: &[Phi1], twos: &[Phi2], weight: f64, min: u32, rng: &mut SmallRng| {
                    ones.iter().find_map(|one| {
                        twos.iter()
                            .find_map(|two| problem.try_cell(one, two, weight, min, rng))
                    })
                };
            sweep(&face_columns, &rows, 1.0, 1, rng)
                .or_else(|| sweep(&columns, &face_rows, 1.0, 1, rng))
                .or_else(|| sweep(&columns, &rows, weight, 0, rng))
        }
    }
}
