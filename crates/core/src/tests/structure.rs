//! The climbed structure as an obstacle and the hip as a body (paper Fig. 7).

use crate::collision::{Obb, Part, RobotBoxes};
use crate::structure::{PENETRATION_DEPTH, Structure};
use crate::workspace::NodeSet;
use crate::{Robot, Scene, Workspace, compute};
use nalgebra::{Matrix3, Vector3};

/// Independent penetration depth of two boxes: the smallest overlap of
/// their projections over the 15 candidate axes, each normalised (written
/// from scratch with vector algebra, not the crate's SAT).
fn overlap_depth(a: &Obb, b: &Obb) -> f64 {
    super::projection_overlaps(a, b, 1e-6)
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

fn in_beam(a: &Obb, beam: &Obb) -> bool {
    overlap_depth(a, beam) > PENETRATION_DEPTH
}

fn foot_a(robot: &Robot) -> Obb {
    Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity())
}

#[test]
fn a_foot_standing_on_a_face_does_not_collide_but_one_in_it_does() {
    let robot = Robot::default();
    let foot = foot_a(&robot);
    // Example 1's beam: its top face is the plane y = −foot_height.
    let top = -robot.collision.foot_height;
    let beam = |dy: f64, dx: f64| {
        Obb::cuboid(
            &Vector3::new(dx, top - 5.0 + dy, 0.0),
            &Vector3::new(10.0, 10.0, 10.0),
            &Matrix3::identity(),
        )
    };
    // Flush: the sole lies on the face.
    assert!(!foot.penetrates(&beam(0.0, 0.0), PENETRATION_DEPTH));
    // 1e-3 cm into the face.
    assert!(foot.penetrates(&beam(1e-3, 0.0), PENETRATION_DEPTH));
    // Beside the face (the beam moved 7 cm along x: 5 + 2 cm away from the sole's edge).
    assert!(!foot.penetrates(&beam(1e-3, 7.0 + 1e-3), PENETRATION_DEPTH));
    // The same answers from the independent depth.
    assert!(!in_beam(&foot, &beam(0.0, 0.0)));
    assert!(in_beam(&foot, &beam(1e-3, 0.0)));
    // A structure refuses a beam that holds foot A's box.
    let scene = Scene::example(1).unwrap();
    let mut beams = scene.slice.beams.clone();
    beams[0].centre.y += 0.5;
    let err = Structure::new(&beams, &foot).unwrap_err().to_string();
    assert!(err.contains("beam[0]") && err.contains("foot A"), "{err}");
    // The scenes' own beams are valid: foot A stands on beam 1.
    assert!(Structure::new(&scene.slice.beams, &foot).is_ok());
}

/// The example at `n`×`n`, with and without its structure (same seed).
fn with_and_without(example: u8, n: usize) -> (Workspace, Workspace) {
    let robot = Robot::default();
    let mut scene = Scene::example(example).unwrap();
    scene.slice.grid.axes[0].n = n;
    scene.slice.grid.axes[1].n = n;
    let with = compute(&robot, &scene.slice, &scene.options()).unwrap();
    let alone = compute(&robot, &scene.slice.without_structure(), &scene.options()).unwrap();
    (with, alone)
}

#[test]
fn every_witness_on_example2_clears_every_beam_by_an_independent_test() {
    let robot = Robot::default();
    let (with, _) = with_and_without(2, 120);
    assert_eq!(with.structure.len(), 2);
    let mut checked = 0;
    for (b, bw) in with.branches.iter().enumerate() {
        for i in bw.reachable.iter() {
            let q = with
                .witness_posture(&robot, b, i)
                .expect("the witness solves");
            let boxes = RobotBoxes::with_foot_b(&robot, &with.pose(i), &q);
            for part in Part::ALL {
                for beam in &with.slice.beams {
                    assert!(
                        !in_beam(boxes.part(part), &beam.obb()),
                        "node {i}: {} in {}",
                        part.name(),
                        beam.name
                    );
                }
            }
            assert!(!boxes.interferes(), "node {i}");
            checked += 1;
        }
    }
    assert!(checked > 5_000, "{checked}");
}

#[test]
fn closed_nodes_are_the_difference_of_the_runs_with_and_without_the_structure() {
    for example in [1, 2] {
        let (with, alone) = with_and_without(example, 101);
        let mut closed_total = 0;
        for (w, a) in with.branches.iter().zip(&alone.branches) {
            let difference = a.reachable.difference(&w.reachable);
            assert_eq!(w.closed_by_structure, difference, "example {example}");
            closed_total += difference.count();
            for i in w.closed_by_structure.iter() {
                assert!(w.closed_witness(i).is_some());
            }
            assert!(
                alone
                    .branches
                    .iter()
                    .all(|b| b.closed_by_structure.count() == 0)
            );
        }
        assert!(closed_total > 100, "example {example}: {closed_total}");
    }
}

/// A posture clear of the beams is a posture of the robot alone: among the
/// beams the robot reaches only nodes it reaches alone, so the search with
/// the structure looks nowhere else (`fast::Start::within`). Example 2 at
/// its own 200², where searching every node among the beams found 8 nodes
/// that the robot alone's search had missed, and a volume with a beam.
#[test]
fn among_the_beams_the_robot_reaches_only_nodes_it_reaches_alone() {
    let robot = Robot::default();
    let volume = super::asset_scene("example1_volume.toml", &[41, 26, 9]);
    for scene in [Scene::example(2).unwrap(), volume] {
        assert!(!scene.slice.beams.is_empty(), "{}", scene.name);
        let with = compute(&robot, &scene.slice, &scene.options()).unwrap();
        let alone = compute(&robot, &scene.slice.without_structure(), &scene.options()).unwrap();
        let mut closed = 0;
        for (w, a) in with.branches.iter().zip(&alone.branches) {
            let beyond = w.reachable.difference(&a.reachable);
            assert_eq!(
                beyond.count(),
                0,
                "{}: found only among the beams",
                scene.name
            );
            assert_eq!(w.closed_by_structure, a.reachable.difference(&w.reachable));
            closed += w.closed_by_structure.count();
        }
        assert!(closed > 0, "{}: the beams close nodes", scene.name);
    }
}

#[test]
fn example1s_beam_closes_the_nodes_with_foot_b_inside_it_and_none_with_a_clear_posture() {
    let robot = Robot::default();
    let (with, alone) = with_and_without(1, 101);
    let beam = with.slice.beams[0].obb();
    let grid = &with.slice.grid;
    let foot_b_inside = NodeSet::from_fn_par(grid.len(), |i| {
        let p = grid.position(i);
        in_beam(&Obb::foot(&robot, &p, &Matrix3::identity()), &beam)
    });
    for (w, a) in with.branches.iter().zip(&alone.branches) {
        let label = w.branch.label();
        // Every node the robot alone reaches with foot B inside the beam is closed.
        let inside = NodeSet::from_fn_par(grid.len(), |i| {
            a.reachable.contains(i) && foot_b_inside.contains(i)
        });
        assert!(inside.count() > 300, "{label}: {}", inside.count());
        assert_eq!(
            inside.difference(&w.closed_by_structure).count(),
            0,
            "{label}"
        );
        // And no closed node has a posture clear of the beam: the robot
        // alone's witness there has a box in it (the independent test).
        for i in w.closed_by_structure.iter() {
            let dv = w.closed_witness(i).unwrap();
            let q = crate::InverseKinematics::new(&robot, &with.pose(i))
                .branch(w.branch)
                .solve(&dv)
                .unwrap();
            let boxes = RobotBoxes::with_foot_b(&robot, &with.pose(i), &q);
            assert!(
                Part::ALL.iter().any(|&p| in_beam(boxes.part(p), &beam)),
                "{label} node {i}: closed, yet its posture clears the beam"
            );
        }
    }
}

#[test]
fn figure7_the_small_component_near_beam_2_shrinks_because_the_hip_hits_it() {
    let robot = Robot::default();
    let (with, alone) = with_and_without(2, 121);
    let grid = &with.slice.grid;
    let corner = |i: usize| {
        let p = grid.position(i);
        p.x > 50.0 && p.y > 50.0
    };
    let minus = 1; // σ2 = −1
    let count = |ws: &Workspace| {
        ws.branches[minus]
            .reachable
            .iter()
            .filter(|&i| corner(i))
            .count()
    };
    let (n_with, n_alone) = (count(&with), count(&alone));
    assert!(n_alone > 100, "{n_alone}");
    assert!(n_with * 4 < n_alone, "{n_with} of {n_alone} remain");
    // Some node there is closed by the hip alone in beam 2: the paper's
    // Fig. 7 ("the hip of the robot intersects the beams").
    let bw = &with.branches[minus];
    let hip_only = bw
        .closed_by_structure
        .iter()
        .filter(|&i| corner(i))
        .any(|i| {
            let dv = bw.closed_witness(i).unwrap();
            let q = crate::InverseKinematics::new(&robot, &with.pose(i))
                .branch(bw.branch)
                .solve(&dv)
                .unwrap();
            let hits = with
                .structure
                .hits(&RobotBoxes::with_foot_b(&robot, &with.pose(i), &q));
            !hits.is_empty()
                && hits
                    .iter()
                    .all(|h| h.part == Part::Hip && h.name == "beam 2")
        });
    assert!(hip_only);
}
