//! The IK solutions of one pose: the decision space of each branch on a
//! fine grid, every point labelled by the first constraint it fails
//! (`hyrecro node`). The feasible points are R_σ; a node is reachable on a
//! branch iff R_σ is not empty (`docs/model.md`).

use crate::collision::RobotBoxes;
use crate::error::{Error, Result};
pub use crate::feasibility::Constraint;
pub(crate) use crate::feasibility::first_failure;
use crate::interval::Interval;
use crate::kinematics::{Branch, Case, Decision, InverseKinematics, Pose, Posture};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::structure::Structure;

/// How finely the decision space is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DecisionGrid {
    /// Step of φ1B and αB over [−180°, 180°) (degrees).
    pub angle_step_deg: f64,
    /// Levels of ψB over the range of any leg length.
    pub psi_levels: usize,
}

impl DecisionGrid {
    /// A validated grid: the angle step in (0°, 90°] and at least two ψB
    /// levels; the error names the field and the value.
    pub fn new(angle_step_deg: f64, psi_levels: usize) -> Result<DecisionGrid> {
        if !(angle_step_deg.is_finite() && angle_step_deg > 0.0 && angle_step_deg <= 90.0) {
            return Err(Error::invalid(
                "angle_step_deg",
                format!("{angle_step_deg}: a step in (0°, 90°]"),
            ));
        }
        if psi_levels < 2 {
            return Err(Error::invalid(
                "psi_levels",
                format!("{psi_levels}: at least 2 levels of ψB (its two ends)"),
            ));
        }
        Ok(DecisionGrid {
            angle_step_deg,
            psi_levels,
        })
    }

    /// The grid of `hyrecro node`: in case 1 (φ1B, ψB) every 1° and at 61
    /// levels (22 000 points); in case 2 (φ1B, αB, ψB) every 4° and at 31
    /// levels (250 000 points).
    pub fn fine(case: Case) -> DecisionGrid {
        if case == Case::Two {
            DecisionGrid {
                angle_step_deg: 4.0,
                psi_levels: 31,
            }
        } else {
            DecisionGrid {
                angle_step_deg: 1.0,
                psi_levels: 61,
            }
        }
    }
    /// A coarser grid for the main job's recording (it stays small).
    pub const COARSE: DecisionGrid = DecisionGrid {
        angle_step_deg: 6.0,
        psi_levels: 21,
    };
}

/// One branch's decision space at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct DecisionSpace {
    /// The branch.
    pub branch: Branch,
    /// True in case 2, where αB is a decision variable (else it is fixed).
    pub parallel: bool,
    /// The range of ψB sampled (cm): the range of any leg length.
    pub psi_range: Interval,
    /// Every grid point with the first constraint it fails.
    pub points: Vec<(Decision, Constraint)>,
}

impl DecisionSpace {
    /// The feasible points (R_σ on the grid).
    pub fn feasible(&self) -> impl Iterator<Item = &Decision> {
        self.points
            .iter()
            .filter(|(_, c)| *c == Constraint::Feasible)
            .map(|(d, _)| d)
    }
}

/// Under the structure's gravity, the point of `space` at `pose` whose
/// posture has the largest load factor among those that meet every other
/// constraint (feasible, or failing statics only), with that posture and
/// its load factor; `None` without gravity or without such a point.
pub fn best_load_factor(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    space: &DecisionSpace,
) -> Option<(Posture, crate::statics::LoadFactor)> {
    let support = structure.support()?;
    let ik = InverseKinematics::new(robot, pose).branch(space.branch);
    space
        .points
        .iter()
        .filter(|(_, c)| matches!(c, Constraint::Feasible | Constraint::Statics(_)))
        .filter_map(|(dv, _)| ik.solve(dv).ok())
        .map(|q| (q, support.load_factor(robot, &q)))
        .max_by(|a, b| a.1.value().total_cmp(&b.1.value()))
}

/// The decision space of `branch` at `pose` on `grid`: φ1B (and αB in case
/// 2) every `angle_step_deg` over [−180°, 180°), ψB at `psi_levels` levels
/// over the range of any leg length, each point classified by
/// `first_failure`. Computed in parallel.
pub fn decision_space(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    branch: Branch,
    grid: DecisionGrid,
) -> DecisionSpace {
    use rayon::prelude::*;
    let ik = InverseKinematics::new(robot, pose);
    let parallel = ik.case() == Case::Two;
    let fixed = ik.branch(branch).fixed_alpha_b();
    let psi_range = leg_length_range(robot);
    let steps = (360.0 / grid.angle_step_deg).round() as usize;
    let angle = |k: usize| (-180.0 + k as f64 * 360.0 / steps as f64).to_radians();
    let alphas: Vec<f64> = match fixed {
        Some(a) => vec![a],
        None => (0..steps).map(angle).collect(),
    };
    let levels = grid.psi_levels.max(2);
    let psis: Vec<f64> = (0..levels)
        .map(|k| psi_range.lo + psi_range.width() * k as f64 / (levels - 1) as f64)
        .collect();
    let points = (0..steps)
        .into_par_iter()
        .flat_map_iter(|i| {
            let phi1_b = angle(i);
            let mut out = Vec::with_capacity(alphas.len() * psis.len());
            for &alpha_b in &alphas {
                for &psi_b in &psis {
                    let dv = Decision {
                        phi1_b,
                        psi_b,
                        alpha_b,
                    };
                    out.push((dv, first_failure(robot, structure, pose, branch, &dv)));
                }
            }
            out
        })
        .collect();
    DecisionSpace {
        branch,
        parallel,
        psi_range,
        points,
    }
}

/// Up to `n` feasible points spread evenly through `space`'s feasible set
/// (grid order), with their postures.
pub(crate) fn spread_solutions(
    robot: &Robot,
    pose: &Pose,
    space: &DecisionSpace,
    n: usize,
) -> Vec<(Decision, Posture)> {
    let all: Vec<&Decision> = space.feasible().collect();
    if all.is_empty() || n == 0 {
        return Vec::new();
    }
    let ik = InverseKinematics::new(robot, pose).branch(space.branch);
    let picks: Vec<usize> = if all.len() <= n {
        (0..all.len()).collect()
    } else {
        (0..n).map(|k| k * all.len() / n).collect()
    };
    picks
        .into_iter()
        .filter_map(|k| ik.solve(all[k]).ok().map(|q| (*all[k], q)))
        .collect()
}

/// A feasible posture of a pose, with what the viewer shows of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Index of its space in [`PoseSolutions::spaces`].
    pub space: usize,
    /// Its decision variables.
    pub decision: Decision,
    /// The posture.
    pub posture: Posture,
    /// The smallest separation of the robot's own boxes (cm).
    pub min_separation: f64,
}

/// Every branch's decision space at one pose, and a spread of its feasible
/// postures: "the IK solutions of one pose".
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSolutions {
    /// What the pose is, for titles (e.g. "the blocked step (−19.5, 20)").
    pub title: String,
    /// The pose of foot B in {A}.
    pub pose: Pose,
    /// The structure the spaces were computed against.
    pub structure: Structure,
    /// One space per branch asked for.
    pub spaces: Vec<DecisionSpace>,
    /// Up to `per_branch` feasible postures per space, spread through R_σ.
    pub solutions: Vec<Solution>,
}

/// The decision spaces of `branches` at `pose` on `grid`, with up to
/// `per_branch` feasible postures each.
pub fn pose_solutions(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    branches: &[Branch],
    grid: DecisionGrid,
    per_branch: usize,
    title: impl Into<String>,
) -> PoseSolutions {
    let spaces: Vec<DecisionSpace> = branches
        .iter()
        .map(|&b| decision_space(robot, structure, pose, b, grid))
        .collect();
    let solutions = spaces
        .iter()
        .enumerate()
        .flat_map(|(k, space)| {
            spread_solutions(robot, pose, space, per_branch)
                .into_iter()
                .map(move |(decision, posture)| (k, decision, posture))
        })
        .map(|(space, decision, posture)| Solution {
            space,
            decision,
            min_separation: RobotBoxes::with_foot_b(robot, pose, &posture)
                .report()
                .min_separation,
            posture,
        })
        .collect();
    PoseSolutions {
        title: title.into(),
        pose: *pose,
        structure: structure.clone(),
        spaces,
        solutions,
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::Scene;
    use crate::feasibility::BranchSetup;

    /// The decision space's feasible points are exactly those the kernel
    /// accepts, and R_σ is empty where no branch reaches.
    #[test]
    fn the_decision_space_agrees_with_the_kernel_point_by_point() {
        let robot = Robot::default();
        for example in [1, 3] {
            let scene = Scene::example(example).unwrap();
            let foot_a = crate::collision::Obb::foot(
                &robot,
                &Vector3::zeros(),
                &nalgebra::Matrix3::identity(),
            );
            let structure = Structure::new(&scene.slice.beams, &foot_a).unwrap();
            let at = if example == 1 {
                Vector3::new(30.0, 20.0, 0.0)
            } else {
                Vector3::new(10.0, 40.0, -40.0)
            };
            let pose = scene.slice.pose_at(&at);
            let grid = DecisionGrid {
                angle_step_deg: 8.0,
                psi_levels: 16,
            };
            let mut feasible_somewhere = false;
            for &branch in Branch::all(scene.slice.case().unwrap()) {
                let space = decision_space(&robot, &structure, &pose, branch, grid);
                let setup =
                    BranchSetup::new(&robot, scene.slice.rotation.matrix(), branch, &structure);
                let problem = setup.node(&at);
                for (dv, c) in &space.points {
                    assert_eq!(
                        *c == Constraint::Feasible,
                        problem.feasible(dv),
                        "example {example} {} {dv:?}: {c:?}",
                        branch.label()
                    );
                }
                feasible_somewhere |= space.feasible().next().is_some();
            }
            assert!(feasible_somewhere, "example {example}");
            // Foot B on foot A: nothing is feasible on any branch.
            let void = scene
                .slice
                .pose_at(&Vector3::new(0.0, 0.0, scene.slice.grid.axes[2].min));
            if example == 1 {
                for &branch in Branch::all(Case::Two) {
                    let space = decision_space(&robot, &structure, &void, branch, grid);
                    assert_eq!(space.feasible().count(), 0);
                }
            }
        }
    }
}
