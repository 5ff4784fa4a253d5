//! The structure's broad phase (a BVH over the beams) against a linear scan:
//! on random structures of up to a few hundred beams and random boxes and
//! points, every query returns exactly the beams the scan finds, in the same
//! order; and the posture test among many beams equals the reference test.

use crate::collision::Obb;
use crate::feasibility::{assess_in, posture_is_feasible};
use crate::kinematics::Posture;
use crate::structure::{Beam, BeamSet, PENETRATION_DEPTH, Structure};
use crate::{Robot, Scene};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

fn rotation(rng: &mut SmallRng) -> Rotation3<f64> {
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    Rotation3::from_scaled_axis(axis * rng.random_range(0.0..3.0))
}

/// `n` beams in a cube of `extent` cm, some axis-aligned, some turned, a
/// tenth not colliding.
fn random_beams(rng: &mut SmallRng, n: usize, extent: f64) -> Vec<Beam> {
    (0..n)
        .map(|k| Beam {
            name: format!("b{k}"),
            centre: Vector3::from_fn(|_, _| rng.random_range(-extent..extent)),
            size: Vector3::from_fn(|_, _| rng.random_range(2.0..60.0)),
            rotation: if rng.random_bool(0.5) {
                Rotation3::identity()
            } else {
                rotation(rng)
            },
            collide: rng.random_bool(0.9),
            support: false,
        })
        .collect()
}

fn random_box(rng: &mut SmallRng, extent: f64) -> Obb {
    let c = Vector3::from_fn(|_, _| rng.random_range(-extent..extent));
    let size = Vector3::from_fn(|_, _| rng.random_range(1.0..30.0));
    Obb::cuboid(&c, &size, rotation(rng).matrix())
}

#[test]
fn the_broad_phase_finds_exactly_the_beams_a_linear_scan_finds() {
    let mut rng = SmallRng::seed_from_u64(7);
    for trial in 0..20 {
        let n = [1, 5, 40, 300][trial % 4];
        let extent = [50.0, 200.0, 600.0][trial % 3];
        let beams = random_beams(&mut rng, n, extent);
        let colliding: Vec<(String, Obb)> = beams
            .iter()
            .filter(|b| b.collide)
            .map(|b| (b.name.clone(), b.obb()))
            .collect();
        let structure = Structure::of_boxes(colliding.clone());
        let set = BeamSet::new(beams.clone());
        for _ in 0..200 {
            let p = Vector3::from_fn(|_, _| rng.random_range(-extent..extent));
            let r = rng.random_range(0.0..150.0);
            let scan: Vec<u32> = (0..colliding.len() as u32)
                .filter(|&k| colliding[k as usize].1.distance_to_point(&p) <= r)
                .collect();
            assert_eq!(structure.near(&p, r), scan, "near, trial {trial}");
            let scan_all: Vec<u32> = (0..beams.len() as u32)
                .filter(|&k| beams[k as usize].obb().distance_to_point(&p) <= r)
                .collect();
            assert_eq!(set.near(&p, r), scan_all, "world near, trial {trial}");
            let b = random_box(&mut rng, extent);
            let first =
                (0..colliding.len()).find(|&k| b.penetrates(&colliding[k].1, PENETRATION_DEPTH));
            assert_eq!(
                structure.penetrated_by(&b),
                first,
                "penetrated_by, trial {trial}"
            );
            let all: Vec<u32> = (0..beams.len() as u32)
                .filter(|&k| {
                    let beam = &beams[k as usize];
                    beam.collide && b.penetrates(&beam.obb(), PENETRATION_DEPTH)
                })
                .collect();
            assert_eq!(
                set.penetrated_by(&b),
                all,
                "world penetrated_by, trial {trial}"
            );
        }
    }
}

#[test]
fn among_hundreds_of_beams_the_posture_test_is_the_reference_test() {
    // Example 2's beams and 400 more around the robot: the fast posture test
    // (through the broad phase) and the reference (every box, every beam,
    // with reports) agree on random postures, feasible ones among them.
    let robot = Robot::default();
    let mut rng = SmallRng::seed_from_u64(3);
    let mut beams = Scene::example(2).unwrap().slice.beams;
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    for b in random_beams(&mut rng, 400, 150.0) {
        if !foot_a.penetrates(&b.obb(), PENETRATION_DEPTH) {
            beams.push(b);
        }
    }
    let structure = Structure::new(&beams, &foot_a).unwrap();
    assert!(structure.len() > 300, "{} beams", structure.len());
    let m = robot.phi_max();
    let (mut feasible, mut hit) = (0, 0);
    for _ in 0..3000 {
        let q = Posture {
            phi1_a: rng.random_range(-m..m),
            phi2_a: rng.random_range(-m..m),
            psi_a: rng.random_range(52.0..70.0),
            theta_a: rng.random_range(-3.2..3.2),
            phi1_b: rng.random_range(-m..m),
            phi2_b: rng.random_range(-m..m),
            psi_b: rng.random_range(52.0..70.0),
            theta_b: rng.random_range(-3.2..3.2),
        };
        let reference = assess_in(&robot, &q, &structure);
        let fast = posture_is_feasible(&robot, &structure, &q);
        assert_eq!(fast, reference.is_feasible(), "{q:?}");
        feasible += usize::from(fast);
        hit += usize::from(!reference.structure.is_empty());
    }
    assert!(
        feasible > 0 && hit > 0,
        "{feasible} feasible, {hit} in a beam"
    );
}

#[test]
fn a_workspace_among_hundreds_of_beams_has_only_valid_witnesses_clear_of_them() {
    // Example 2's slice (41×26) with 200 more beams scattered over the
    // reach: the engine (no cap on beams any more) keeps only witnesses
    // clear of every beam, checked by the reference test beam by beam.
    let robot = Robot::default();
    let mut scene = Scene::example(2).unwrap();
    scene.slice.grid.axes[0].n = 41;
    scene.slice.grid.axes[1].n = 26;
    let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
    let mut rng = SmallRng::seed_from_u64(11);
    for mut b in random_beams(&mut rng, 200, 160.0) {
        b.size /= 3.0;
        b.name = format!("extra {}", b.name);
        if !foot_a.penetrates(&b.obb(), PENETRATION_DEPTH) {
            scene.slice.beams.push(b);
        }
    }
    let ws = crate::compute(&robot, &scene.slice, &scene.options()).unwrap();
    assert!(ws.structure.len() > 150, "{} beams", ws.structure.len());
    let mut reachable = 0;
    for (b, bw) in ws.branches.iter().enumerate() {
        for i in bw.reachable.iter() {
            let q = ws.witness_posture(&robot, b, i).expect("witness solves");
            let a = assess_in(&robot, &q, &ws.structure);
            assert!(a.is_feasible(), "node {i}: {:?}", a.structure);
            reachable += 1;
        }
    }
    assert!(reachable > 0, "some node stays reachable");
}
