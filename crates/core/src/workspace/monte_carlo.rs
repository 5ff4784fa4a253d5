//! The paper's emptiness test (Section 3): up to n_t independent uniform
//! samples of the decision variables per (node, branch).

use std::f64::consts::PI;

use rand::Rng;
use rand::rngs::SmallRng;

use super::{Options, Progress, Slice};
use crate::feasibility::BranchSetup;
use crate::feasibility::kernel::NodeProblem;
use crate::feasibility::sampling::round_decision;
use crate::feasibility::{Witness, Witnesses};
use crate::interval::Interval;
use crate::kinematics::Decision;
use crate::random::{Stream, rng};

/// The Monte Carlo test of one (node, branch): up to `samples` independent
/// draws, φ1B and αB uniform in [−180°, 180°], ψB uniform in `psi_range`;
/// the first feasible draw (rounded to f32) is the witness.
pub(crate) fn monte_carlo_node(
    problem: &NodeProblem,
    psi_range: Interval,
    samples: usize,
    rng: &mut SmallRng,
) -> Option<Witness> {
    for _ in 0..samples {
        let phi1_b = rng.random_range(-PI..=PI);
        let alpha_b = match problem.fixed_alpha_b() {
            Some(a) => a,
            None => rng.random_range(-PI..=PI),
        };
        let psi_b = rng.random_range(psi_range.lo..=psi_range.hi);
        let dv = round_decision(Decision {
            phi1_b,
            psi_b,
            alpha_b,
        });
        if problem.feasible(&dv) {
            return Some(Witness::new(&problem.normalise(dv)));
        }
    }
    None
}

/// Monte Carlo over every node of the slice for the branch of index `b`
/// (`setups`: one per layer of the slice),
/// rayon over nodes, each node with its own generator. A node whose
/// `initial` witness is feasible keeps it without sampling; one the initial
/// run (fewer constraints, the same draws) did not reach is unreachable.
pub(crate) fn monte_carlo_branch(
    setups: &[BranchSetup],
    slice: &Slice,
    b: usize,
    options: &Options,
    initial: Option<&Witnesses>,
    progress: &dyn Progress,
) -> Witnesses {
    let psi_range = setups[0].psi_range();
    let stream = Stream::Search {
        branch: b,
        attempt: 0,
    };
    Witnesses::from_par_fn(slice.grid.len(), |i| {
        // More constraints than the initial run's on the same draws: a
        // node it did not reach stays unreached.
        if initial.is_some_and(|w| !w.contains(i)) {
            progress.advance(1);
            return None;
        }
        let problem = setups[slice.grid.layer(i)].node(&slice.grid.position(i));
        let w = initial
            .and_then(|w| w.get(i))
            .filter(|w| problem.feasible(&w.decision()))
            .or_else(|| {
                let mut rng = rng(options.seed, i, stream);
                monte_carlo_node(&problem, psi_range, options.samples, &mut rng)
            });
        progress.advance(1);
        w
    })
}
