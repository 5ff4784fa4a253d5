//! The workspace engine's feasibility kernel (`kernel`, trig-free, cheapest
//! rejections first) against the reference path: the inverse kinematics of
//! `kinematics`, the exact limits of `leg`, and the boxes of
//! `collision::RobotBoxes`.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use nalgebra::{Matrix3, Vector3};

use super::kernel::{BranchSetup, wrap};
use crate::collision::{Obb, RobotBoxes};
use crate::kinematics::{Decision, InverseKinematics, wrap_angle};
use crate::structure::Structure;
use crate::{Robot, Scene};

/// Random decisions at random nodes of a scene (200 nodes per branch, 200
/// decisions each), half of them near the last feasible one found there:
/// the kernel and the reference agree on every one, and both outcomes
/// occur often. With `structure`, the scene's beams are obstacles.
fn kernel_agrees_with_reference(example: u8, with_structure: bool) {
    let robot = Robot::default();
    let scene = Scene::example(example).expect("embedded scene");
    let slice = &scene.slice;
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let structure = if with_structure {
        Structure::new(&slice.beams, &foot_a).unwrap()
    } else {
        Structure::none()
    };
    let mut closed = 0;
    let mut rng = SmallRng::seed_from_u64(u64::from(example));
    let (mut feasible, mut infeasible) = (0, 0);
    let ik0 = InverseKinematics::new(&robot, &slice.node_pose(0));
    for &branch in ik0.branches() {
        let setup = BranchSetup::new(&robot, slice.rotation.matrix(), branch, &structure);
        for _ in 0..200 {
            let i = rng.random_range(0..slice.grid.len());
            let pose = slice.node_pose(i);
            let problem = setup.node(&pose.translation.vector);
            let mut last_feasible: Option<Decision> = None;
            for _ in 0..200 {
                let dv = match (last_feasible, rng.random::<bool>()) {
                    (Some(a), true) => Decision {
                        phi1_b: a.phi1_b + rng.random_range(-0.2..0.2),
                        alpha_b: a.alpha_b + rng.random_range(-0.2..0.2),
                        psi_b: a.psi_b + rng.random_range(-2.0..2.0),
                    },
                    _ => Decision {
                        phi1_b: rng.random_range(-3.2..3.2),
                        alpha_b: rng.random_range(-3.2..3.2),
                        psi_b: rng.random_range(50.0..72.0),
                    },
                };
                let alone = InverseKinematics::new(&robot, &pose)
                    .branch(branch)
                    .solve(&dv)
                    .ok()
                    .filter(|q| q.check_limits(&robot).is_ok())
                    .filter(|q| !RobotBoxes::with_foot_b(&robot, &pose, q).interferes());
                let reference = alone.filter(|q| {
                    structure
                        .hits(&RobotBoxes::with_foot_b(&robot, &pose, q))
                        .is_empty()
                });
                closed += usize::from(alone.is_some() && reference.is_none());
                let ours = problem.feasible(&dv);
                assert_eq!(
                    ours,
                    reference.is_some(),
                    "example {example} {} node {i}: {dv:?}",
                    branch.label()
                );
                assert_eq!(problem.evaluate(&dv).is_some(), ours);
                if ours {
                    feasible += 1;
                    last_feasible = Some(dv);
                } else {
                    infeasible += 1;
                }
            }
        }
    }
    assert!(
        feasible > 2_000 && infeasible > 2_000,
        "{feasible} feasible, {infeasible} infeasible"
    );
    if with_structure && !structure.is_empty() {
        assert!(closed > 0, "the structure rules out some postures");
    }
}

#[test]
fn kernel_agrees_with_reference_on_example1() {
    kernel_agrees_with_reference(1, false);
    kernel_agrees_with_reference(1, true);
}

#[test]
fn kernel_agrees_with_reference_on_example2() {
    kernel_agrees_with_reference(2, false);
    kernel_agrees_with_reference(2, true);
}

#[test]
fn kernel_agrees_with_reference_on_the_four_branch_scene() {
    kernel_agrees_with_reference(3, false);
}

#[test]
fn the_fast_wrap_is_wrap_angle() {
    let mut rng = SmallRng::seed_from_u64(5);
    for _ in 0..100_000 {
        let a = rng.random_range(-40.0..40.0);
        assert!((wrap(a) - wrap_angle(a)).abs() < 1e-12, "{a}");
        assert!(wrap(a) > -std::f64::consts::PI && wrap(a) <= std::f64::consts::PI);
    }
}
