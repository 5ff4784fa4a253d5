//! The certified method (`docs/certified.md`): no node it proves unreachable
//! is reachable by Monte Carlo (seeds 1–20, n_t = 5000 and 50 000) or by the
//! fast method, and every certificate survives a re-check that does not
//! share the search code.

use crate::certify::{CertifyOptions, DecisionBox, IntervalNode, Verdict, Violation, certify_pose};
use crate::decision::{Constraint, first_failure};
use crate::kinematics::Decision;
use crate::{Method, Options, Robot, Scene, Workspace, compute};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// A scene at a coarse grid (with its structure).
fn scene(example: u8, nx: usize, ny: usize) -> Scene {
    let mut s = Scene::example(example).unwrap();
    s.slice.grid.axes[0].n = nx;
    s.slice.grid.axes[1].n = ny;
    s
}

fn run(robot: &Robot, scene: &Scene, method: Method, samples: usize, seed: u64) -> Workspace {
    let options = Options {
        method,
        samples,
        seed,
        branch_change_samples: 0,
        ..Options::default()
    };
    compute(robot, &scene.slice, &options).unwrap()
}

fn compact() -> Robot {
    Robot::from_file(&super::repo_root().join("assets/robot/compact75.toml")).unwrap()
}

/// The certified run's proved-unreachable nodes per branch.
fn proved(ws: &Workspace) -> Vec<Vec<usize>> {
    ws.branches
        .iter()
        .map(|b| {
            (0..ws.slice.grid.len())
                .filter(|&i| !b.reachable.contains(i) && !b.undecided.contains(i))
                .collect()
        })
        .collect()
}

/// No contradiction: Monte Carlo (seeds 1–20, two budgets) and the fast
/// method never reach a node the certified method proved unreachable; the
/// certified run reaches everything the fast one does.
fn assert_no_contradiction(robot: &Robot, scene: &Scene) {
    let certified = run(robot, scene, Method::Certified, 5000, 1);
    let proved = proved(&certified);
    let total: usize = proved.iter().map(Vec::len).sum();
    assert!(total > 0, "{}: nothing proved", scene.name);
    for b in &certified.branches {
        let p = b.proof.expect("the certified method reports its proofs");
        assert_eq!(
            p.unreachable + p.undecided + b.reachable.count(),
            certified.slice.grid.len()
        );
        assert_eq!(p.undecided, b.undecided.count());
    }
    let fast = run(robot, scene, Method::Fast, 5000, 1);
    for (k, b) in fast.branches.iter().enumerate() {
        for &i in &proved[k] {
            assert!(
                !b.reachable.contains(i),
                "{}: fast reaches proved node {i}",
                scene.name
            );
        }
        assert!(
            b.reachable
                .difference(&certified.branches[k].reachable)
                .count()
                == 0
        );
    }
    for samples in [5000, 50_000] {
        for seed in 1..=20 {
            let mc = run(robot, scene, Method::MonteCarlo, samples, seed);
            for (k, b) in mc.branches.iter().enumerate() {
                for &i in &proved[k] {
                    assert!(
                        !b.reachable.contains(i),
                        "{}: Monte Carlo (n_t {samples}, seed {seed}) reaches node {i}, proved unreachable on {}",
                        scene.name,
                        b.branch.label()
                    );
                }
            }
        }
    }
}

#[test]
fn no_contradiction_on_example_1() {
    assert_no_contradiction(&Robot::default(), &scene(1, 11, 7));
}

#[test]
fn no_contradiction_on_example_2() {
    assert_no_contradiction(&Robot::default(), &scene(2, 11, 7));
}

#[test]
fn no_contradiction_on_the_case_1_scene() {
    assert_no_contradiction(&Robot::default(), &scene(3, 21, 13));
}

#[test]
fn no_contradiction_on_a_second_design() {
    let robot = compact();
    assert_no_contradiction(&robot, &scene(1, 11, 7));
    assert_no_contradiction(&robot, &scene(3, 15, 9));
}

/// The reference path's first failing constraint, as a rank comparable
/// with a leaf's claim: a point may fail an earlier constraint of the
/// chain (then the claimed quantity does not exist there), never only a
/// later one.
fn rank(c: &Constraint) -> u8 {
    match c {
        Constraint::Feasible => 0,
        Constraint::LegBAngles => 1,
        Constraint::LegBLength => 2,
        Constraint::HipReach => 3,
        Constraint::LegAAngles => 4,
        Constraint::LegALength => 5,
        Constraint::Collision(_) => 6,
        Constraint::Beam(..) => 7,
        other => panic!("a constraint this test does not rank: {other:?}"),
    }
}

fn claimed_rank(v: &Violation) -> u8 {
    match v {
        Violation::Phi2B => 1,
        Violation::LegB => 2,
        Violation::HipReach => 3,
        Violation::Phi1A | Violation::Phi2A => 4,
        Violation::LegA => 5,
        Violation::Pair(_) => 6,
        Violation::Beam(_) | Violation::Feet => 7,
    }
}

fn decision(b: &DecisionBox, parallel: bool, f: [f64; 3], alpha_b: f64) -> Decision {
    let at = |iv: &crate::certify::Iv, t: f64| iv.lo + (iv.hi - iv.lo) * t;
    let phi1_b = at(&b.phi1_b, f[0]);
    Decision {
        phi1_b,
        psi_b: at(&b.psi_b, f[2]),
        alpha_b: if parallel {
            phi1_b + at(&b.phi2_b, f[1])
        } else {
            alpha_b
        },
    }
}

/// Re-checks the certificates of the unreachable nodes next to reachable
/// ones: the leaves tile the domain (their volumes add up to it, and random
/// points of it fall in some leaf), each leaf's constraint is violated on
/// it when evaluated again (interval, without the search), and at its
/// corners, centre and random points the reference path (closed-form IK,
/// limits, boxes: no interval code) finds the point infeasible, failing the
/// claimed constraint or an earlier one.
#[test]
fn certificates_survive_an_independent_recheck() {
    let robot = Robot::default();
    let mut rng = SmallRng::seed_from_u64(3);
    let (mut checked, mut leaves_checked) = (0, 0);
    for (example, nx, ny) in [(1, 11, 7), (3, 21, 13)] {
        let scene = scene(example, nx, ny);
        let ws = run(&robot, &scene, Method::Fast, 5000, 1);
        let grid = &ws.slice.grid;
        for b in &ws.branches {
            let fringe: Vec<usize> = (0..grid.len())
                .filter(|&i| !b.reachable.contains(i))
                .filter(|&i| {
                    grid.find_map_neighbour(i, |n| b.reachable.contains(n).then_some(()))
                        .is_some()
                })
                .take(3)
                .collect();
            for i in fringe {
                let pose = ws.pose(i);
                let options = CertifyOptions::default();
                let (verdict, leaves) =
                    certify_pose(&robot, &ws.structure, &pose, b.branch, &options, true);
                let Verdict::Unreachable { .. } = verdict else {
                    continue;
                };
                let node = IntervalNode::new(
                    &robot,
                    &ws.structure,
                    pose.rotation.matrix(),
                    &pose.translation.vector,
                    b.branch,
                );
                let parallel = node.is_parallel();
                let domain = node.domain();
                let volume: f64 = leaves.iter().map(|(l, _)| l.volume(parallel)).sum();
                let whole = domain.volume(parallel);
                assert!(
                    (volume - whole).abs() <= 1e-9 * whole,
                    "leaves cover {volume} of {whole}"
                );
                let at = |iv: &crate::certify::Iv, t: f64| iv.lo + (iv.hi - iv.lo) * t;
                for _ in 0..300 {
                    let f: [f64; 3] = [rng.random(), rng.random(), rng.random()];
                    let x = [
                        at(&domain.phi1_b, f[0]),
                        at(&domain.phi2_b, f[1]),
                        at(&domain.psi_b, f[2]),
                    ];
                    let inside = leaves.iter().any(|(l, _)| {
                        l.phi1_b.contains(x[0]) && l.phi2_b.contains(x[1]) && l.psi_b.contains(x[2])
                    });
                    assert!(inside, "a point of the domain in no leaf: {x:?}");
                }
                let alpha_b = crate::kinematics::InverseKinematics::new(&robot, &pose)
                    .branch(b.branch)
                    .fixed_alpha_b()
                    .unwrap_or(0.0);
                checked += 1;
                leaves_checked += leaves.len();
                for (leaf, claim) in &leaves {
                    if leaves.len() == 1 && node.node_violation() == Some(*claim) {
                        // The whole node: the feet meet, or foot B is in a beam.
                    } else {
                        match node.prune(leaf) {
                            Err(_) => {}
                            // A slab the narrowing of ψB cut off: leg B's
                            // range meets it on its shared face only.
                            Ok(rest) => assert!(
                                *claim == Violation::LegB
                                    && rest.psi_b.lo == rest.psi_b.hi
                                    && (rest.psi_b.lo == leaf.psi_b.lo
                                        || rest.psi_b.hi == leaf.psi_b.hi),
                                "leaf {leaf:?} ({claim:?}) not violated again: {rest:?}"
                            ),
                        }
                    }
                    let mut points: Vec<[f64; 3]> = vec![[0.5, 0.5, 0.5]];
                    for c in 0..8 {
                        let e = |bit: usize| if c >> bit & 1 == 1 { 1.0 - 1e-9 } else { 1e-9 };
                        points.push([e(0), e(1), e(2)]);
                    }
                    points.push([rng.random(), rng.random(), rng.random()]);
                    for f in points {
                        let dv = decision(leaf, parallel, f, alpha_b);
                        let c = first_failure(&robot, &ws.structure, &pose, b.branch, &dv);
                        assert!(
                            c != Constraint::Feasible && rank(&c) <= claimed_rank(claim),
                            "{}: leaf {leaf:?} claims {claim:?}, the reference finds {c:?} at {dv:?}",
                            scene.name
                        );
                    }
                }
            }
        }
    }
    assert!(checked >= 8, "only {checked} certificates re-checked");
    eprintln!("{checked} certificates, {leaves_checked} leaves re-checked");
    assert!(
        leaves_checked >= 1000,
        "only {leaves_checked} leaves re-checked"
    );
}

/// The interference tests on their own (the bodies' crossing, common
/// points, the per-axis test, the axes through a beam): random decision boxes of 0.5–8° (and cm) at
/// random positions of Examples 1 and 2 (R = I exactly; Rz(90°) as
/// re-orthonormalised, not exactly a turn) and of the case-1 scene.
/// Wherever a box is claimed to make a pair of the robot's boxes meet, the
/// reference path (parry's boxes, no interval code) finds at random points
/// of the box that pair or an earlier one meeting, or an earlier constraint
/// failing — never a feasible point nor only a later pair; the same for a
/// box claimed in a beam (the scenes' structures).
#[test]
fn claimed_interference_is_confirmed_by_the_reference() {
    let robot = Robot::default();
    let mut rng = SmallRng::seed_from_u64(5);
    for example in [1, 2, 3] {
        let s = Scene::example(example).unwrap();
        let slice = s.slice;
        let foot_a = crate::collision::Obb::foot(
            &robot,
            &nalgebra::Vector3::zeros(),
            &nalgebra::Matrix3::identity(),
        );
        let structure = crate::structure::Structure::new(&slice.beams, &foot_a).unwrap();
        let rotation = slice.rotation.matrix();
        let parallel = crate::kinematics::planes_parallel(rotation);
        let z = slice.grid.axes[2].value(0);
        let (mut claimed, mut in_beams) = ([0usize; 6], 0);
        // Case 1 has one decision variable fewer and fewer boxes survive
        // to the pair tests: more draws.
        let draws = if parallel { 40_000 } else { 200_000 };
        for _ in 0..draws {
            let p = nalgebra::Vector3::new(
                rng.random_range(-60.0..60.0),
                rng.random_range(-40.0..60.0),
                z,
            );
            let branches = crate::Branch::all(crate::kinematics::Case::of_rotation(rotation));
            let branch = branches[rng.random_range(0..branches.len())];
            let node = IntervalNode::new(&robot, &structure, rotation, &p, branch);
            let half: f64 = rng.random_range(0.25..4.0);
            let around = |c: f64, h: f64| crate::certify::Iv::new(c - h, c + h);
            let b = DecisionBox {
                phi1_b: around(
                    rng.random_range(-85.0f64..85.0).to_radians(),
                    half.to_radians(),
                ),
                phi2_b: if parallel {
                    around(
                        rng.random_range(-85.0f64..85.0).to_radians(),
                        half.to_radians(),
                    )
                } else {
                    crate::certify::Iv::point(0.0)
                },
                psi_b: around(rng.random_range(56.0..67.0), half),
            };
            // The claim as a test on the reference's answer.
            let accepts: Box<dyn Fn(&Constraint) -> bool> = match node.violated(&b) {
                Some(Violation::Pair(pair)) => {
                    let k = pair.0 as usize;
                    claimed[k] += 1;
                    Box::new(move |c| {
                        !matches!(c, Constraint::Collision(j) if *j > k) && rank(c) <= 6
                    })
                }
                Some(Violation::Beam(k)) => {
                    in_beams += 1;
                    Box::new(move |c| !matches!(c, Constraint::Beam(_, j) if *j > k))
                }
                _ => continue,
            };
            let pose = slice.pose_at(&p);
            let alpha_b = crate::InverseKinematics::new(&robot, &pose)
                .branch(branch)
                .fixed_alpha_b()
                .unwrap_or(0.0);
            for _ in 0..8 {
                let f = [rng.random(), rng.random(), rng.random()];
                let dv = decision(&b, parallel, f, alpha_b);
                let found = first_failure(&robot, &structure, &pose, branch, &dv);
                assert!(
                    rank(&found) >= 1 && accepts(&found),
                    "Example {example}, p {p:?}, {branch:?}, box {b:?}: claim {:?}, reference {found:?}",
                    node.violated(&b)
                );
            }
        }
        assert!(
            claimed[3] > 100 && (example == 3 || in_beams > 100),
            "Example {example}: only {claimed:?} boxes claimed per pair, {in_beams} in a beam"
        );
    }
}
