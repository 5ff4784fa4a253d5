//! The engine's emptiness test at one pose of foot B, off any grid: the
//! stratified search of the fast method at Monte Carlo's budget, branch by
//! branch (what a grid node gets where no neighbour's witness continues).

use rand::SeedableRng;
use rand::rngs::SmallRng;

use super::search::{Lattice, equivalent_cells, stratified_search};
use crate::feasibility::BranchSetup;
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose};
use crate::robot::Robot;
use crate::structure::Structure;

/// Cells of the stratified lattice per Monte Carlo-equivalent cell (as the
/// fast method's).
const COARSENING: f64 = 9.0;

/// A branch and decision variables at which foot B's pose `pose` (in {A})
/// has a feasible posture among `structure`'s beams, found by the
/// stratified search with the budget of `samples` Monte Carlo draws per
/// branch, seeded by `seed`; `None` when the search finds none on any
/// branch (R_σ empty for every σ, up to the search's budget).
pub fn reachable_at(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    samples: usize,
    seed: u64,
) -> Option<(Branch, Decision)> {
    let ik = InverseKinematics::new(robot, pose);
    let position = pose.translation.vector;
    ik.branches().iter().enumerate().find_map(|(k, &branch)| {
        let setup = BranchSetup::new(robot, pose.rotation.matrix(), branch, structure);
        let problem = setup.node(&position);
        let parallel = setup.is_parallel();
        let equivalent = equivalent_cells(samples, robot.phi_max(), parallel);
        let lattice = Lattice::new(equivalent / COARSENING, equivalent, parallel);
        let mut rng =
            SmallRng::seed_from_u64(seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        stratified_search(&problem, &lattice, &mut rng).map(|d| (branch, d))
    })
}
