//! Structure files and stances: the shipped structures parse, their start
//! stances stand flush on their faces with a valid posture, and bad input
//! is an error naming the key.

use crate::Robot;
use crate::climbing::{ClimbStructure, Goal, NoClimb, postures_at, relative_pose};
use crate::collision::Obb;
use crate::motion::PoseSetOptions;
use crate::structure::Structure;
use crate::{forward, kinematics::Pose};
use nalgebra::{Matrix3, Vector3};

/// A shipped structure's file read for its geometry alone: its gravity
/// dropped (the shipped robot holds none of them under the Earth's gravity:
/// docs/benchmarks.md, "Climbs under gravity").
pub(super) fn geometric(mut s: ClimbStructure) -> ClimbStructure {
    s.beams = s.beams.with_gravity(None);
    s
}

pub(super) fn manifest(path: &str) -> std::path::PathBuf {
    super::repo_root().join(path)
}

fn same_pose(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-6
        && (a.rotation.matrix() - b.rotation.matrix()).abs().max() < 1e-9
}

#[test]
fn the_shipped_structures_start_flush_with_a_valid_posture() {
    let robot = Robot::default();
    for name in ["example2", "warren_truss", "tower", "long_beam"] {
        let path = manifest(&format!("assets/structures/{name}.toml"));
        let s = geometric(ClimbStructure::from_file(&path, &robot).unwrap());
        assert!(matches!(s.goal, Goal::Beam(_)), "{name}");
        let [a, b] = s.start;
        let (pa, pb) = (a.pose(&robot, &s.beams), b.pose(&robot, &s.beams));
        // Both soles flush on their faces: the structure seen from each
        // foot holds that foot on a face.
        let world = Structure::new(
            &s.beams,
            &Obb::foot(&robot, &pa.translation.vector, pa.rotation.matrix()),
        );
        let world = world.unwrap();
        for p in [&pa, &pb] {
            let foot = Obb::foot(&robot, &p.translation.vector, p.rotation.matrix());
            assert!(
                world.footing(&foot).is_some(),
                "{name}: a start foot is not flush"
            );
        }
        let set = postures_at(&robot, &s.beams, &pa, &b, &PoseSetOptions::default(), 1)
            .unwrap()
            .unwrap_or_else(|| panic!("{name}: no posture for the start stance"));
        let rel = relative_pose(&pa, &pb);
        assert!(
            set.iter()
                .all(|p| same_pose(&forward(&robot, &p.posture), &rel))
        );
    }
}

fn error_of(edit: &str, with: &str) -> String {
    let robot = Robot::default();
    let text = std::fs::read_to_string(manifest("assets/structures/example2.toml")).unwrap();
    assert!(text.contains(edit), "{edit}");
    let text = text.replace(edit, with);
    ClimbStructure::from_toml_str(&text, "test", &robot)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_structure_files_name_the_key() {
    let a = r#"start.a = { beam = "beam 1", face = "+y", at = [0.0, -20.0], yaw_deg = 90.0 }"#;
    let cases = [
        (
            r#"beam = "beam 1", face = "+y", at = [0.0, -20.0]"#,
            r#"beam = "beam 9", face = "+y", at = [0.0, -20.0]"#,
            "climb.start.a.beam",
        ),
        (
            r#"beam = "beam 1", face = "+y", at = [0.0, -20.0]"#,
            r#"beam = "beam 1", face = "+w", at = [0.0, -20.0]"#,
            "climb.start.a.face",
        ),
        (
            r#"at = [0.0, -20.0]"#,
            r#"at = [0.0, -59.0]"#,
            "climb.start.a.at",
        ),
        (
            r#"goal = { beam = "beam 2" }"#,
            r#"goal = { beam = "beam 3" }"#,
            "climb.goal.beam",
        ),
        (
            r#"goal = { beam = "beam 2" }"#,
            r#"goal = { beam = "beam 2", face = "-x" }"#,
            "climb.goal",
        ),
    ];
    assert!(
        std::fs::read_to_string(manifest("assets/structures/example2.toml"))
            .unwrap()
            .contains(a)
    );
    for (edit, with, key) in cases {
        let e = error_of(edit, with);
        assert!(e.contains(key), "{key}: {e}");
    }
    // A beam through the start foot.
    let e = error_of(
        "[climb]",
        "[[beam]]\nname = \"post\"\ncentre = [0.0, 2.0, 0.0]\nsize = [4.0, 10.0, 4.0]\n\n[climb]",
    );
    assert!(e.contains("climb.start.a") && e.contains("post"), "{e}");
    // Feet 0.5 cm apart: their soles overlap in every posture.
    let e = error_of(
        r#"start.b = { beam = "beam 1", face = "+y", at = [0.0, 20.0]"#,
        r#"start.b = { beam = "beam 1", face = "+y", at = [0.0, -19.5]"#,
    );
    assert!(
        e.contains("climb.start") && e.contains("no valid posture") && e.contains("foot_a/foot_b"),
        "{e}"
    );
    let _ = (Vector3::<f64>::zeros(), Matrix3::<f64>::identity());
}

#[test]
fn a_step_from_beam_1_onto_beam_2_is_valid_in_the_world() {
    use crate::climbing::{Face, Foothold, plan_step, world_pose};
    use crate::planning::{PosePlanOptions, StepKind};
    let robot = Robot::default();
    let s = geometric(
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap(),
    );
    let [a, b] = s.start;
    let onto = Foothold {
        beam: 1,
        face: Face::NegX,
        at: [-5.0, 0.0],
        yaw_deg: 0.0,
    };
    let options = PosePlanOptions::default();
    let planned = plan_step(&robot, &s.beams, &a, &b, &onto, &options).unwrap();
    let plan = &planned.plan;
    assert!(plan.is_found(), "{:?}", plan.outcome);
    let fixed = a.pose(&robot, &s.beams);
    let world = Structure::new(
        &s.beams,
        &Obb::foot(&robot, &fixed.translation.vector, fixed.rotation.matrix()),
    )
    .unwrap();
    let (from, to) = (b.pose(&robot, &s.beams), onto.pose(&robot, &s.beams));
    let first = world_pose(&robot, &fixed, &plan.steps[0].posture);
    let last = world_pose(&robot, &fixed, &plan.steps.last().unwrap().posture);
    assert!(same_pose(&first, &from) && same_pose(&last, &to));
    for (k, st) in plan.steps.iter().enumerate() {
        // The boxes in the world, from the posture alone.
        let boxes = crate::collision::RobotBoxes::new(&robot, &st.posture);
        assert!(!boxes.interferes(), "step {k}");
        assert!(st.posture.check_limits(&robot).is_ok(), "step {k}");
        let w = world_pose(&robot, &fixed, &st.posture);
        let foot = Obb::foot(&robot, &w.translation.vector, w.rotation.matrix());
        for (_, beam) in world.beams() {
            assert!(
                !foot.penetrates(beam, 1e-6),
                "step {k}: the moving foot in a beam"
            );
        }
    }
    assert!(plan.steps.iter().any(|s| s.kind == StepKind::Retreat));
    assert!(plan.steps.iter().any(|s| s.kind == StepKind::Approach));
}

/// Re-checks a found climb from the structure alone (see
/// docs/climbing.md): footholds at both ends of every step, limits, no
/// interference, no box in a beam, every joint within the bound between
/// samples, each step starting with the posture the previous ended with.
pub(super) fn check_climb(robot: &Robot, s: &ClimbStructure, c: &crate::climbing::Climb) {
    use crate::climbing::{Foot, swap_roles};
    use crate::motion::ContinuityBound;
    assert!(!c.steps.is_empty());
    let bound = ContinuityBound::default_step();
    let mut prev: Option<(Foot, crate::Posture)> = None;
    for (k, step) in c.steps.iter().enumerate() {
        let fixed = step.fixed.pose(robot, &s.beams);
        assert!(
            same_pose(&fixed, &step.fixed_pose),
            "step {k}: the fixed pose"
        );
        let world = Structure::new(
            &s.beams,
            &Obb::foot(robot, &fixed.translation.vector, fixed.rotation.matrix()),
        )
        .unwrap();
        let samples = &step.motion.steps;
        let (first, last) = (&samples[0].posture, &samples[samples.len() - 1].posture);
        let at = |q: &crate::Posture| fixed * forward(robot, q);
        assert!(
            same_pose(&at(first), &step.from.pose(robot, &s.beams)),
            "step {k} starts on its foothold"
        );
        assert!(
            same_pose(&at(last), &step.to.pose(robot, &s.beams)),
            "step {k} ends on its foothold"
        );
        for (i, w) in samples.windows(2).enumerate() {
            let d = bound.posture_distance(&w[0].posture, &w[1].posture);
            assert!(d <= 1.0 + 1e-9, "step {k}, sample {i}: jumps {d}");
        }
        for q in samples.iter().map(|x| &x.posture) {
            assert!(q.check_limits(robot).is_ok());
            let boxes = crate::collision::RobotBoxes::new(robot, q);
            assert!(!boxes.interferes());
            // The robot's boxes in the world, none inside a beam (the feet
            // flush on faces stand on them).
            for part in crate::collision::Part::ALL {
                let b = boxes.part(part);
                let moved = Obb {
                    centre: fixed.transform_point(&b.centre.into()).coords,
                    axes: fixed.rotation.matrix() * b.axes,
                    half_extents: b.half_extents,
                };
                for (_, beam) in world.beams() {
                    assert!(
                        !moved.penetrates(beam, 1e-6),
                        "step {k}: {part:?} in a beam"
                    );
                }
            }
        }
        // The next step starts with the posture this one ended with.
        let held = if step.moving == Foot::A {
            Foot::B
        } else {
            Foot::A
        };
        if let Some((p_held, q)) = prev {
            let expected = if p_held == held { q } else { swap_roles(&q) };
            assert!(
                bound.posture_distance(&expected, first) < 1e-9,
                "step {k} continues"
            );
        }
        prev = Some((held, *last));
    }
}

#[test]
fn the_climb_onto_beam_2_is_valid_step_by_step() {
    use crate::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    let s = geometric(
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap(),
    );
    let c = climb(&robot, &s, &ClimbOptions::default()).unwrap();
    assert_eq!(c.outcome, ClimbOutcome::Found);
    check_climb(&robot, &s, &c);
    let last = c.steps.last().unwrap();
    assert_eq!(s.beams[last.to.beam].name, "beam 2");
}

#[test]
fn a_goal_beyond_every_chain_of_footholds_is_proven_out_of_reach() {
    use crate::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    let text = std::fs::read_to_string(manifest("assets/structures/example2.toml")).unwrap();
    let far = "[[beam]]\nname = \"far\"\ncentre = [400.0, -7.0, 0.0]\nsize = [20.0, 10.0, 10.0]\n\n[climb]";
    let text = text.replace("[climb]", far).replace(
        r#"goal = { beam = "beam 2" }"#,
        r#"goal = { beam = "far" }"#,
    );
    let s = geometric(ClimbStructure::from_toml_str(&text, "test", &robot).unwrap());
    let c = climb(&robot, &s, &ClimbOptions::default()).unwrap();
    let ClimbOutcome::NoPath { reason } = &c.outcome else {
        panic!("{:?}", c.outcome)
    };
    assert!(matches!(reason, NoClimb::OutOfReach(_)), "{reason:?}");
    assert!(
        reason.to_string().starts_with("proven out of reach"),
        "{reason}"
    );
    assert_eq!(c.footholds_tried, 0, "decided before any emptiness test");
}

#[test]
fn a_goal_from_the_command_line_is_checked_like_the_files() {
    use crate::climbing::{Face, Foot};
    let robot = Robot::default();
    let s = geometric(
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap(),
    );
    assert_eq!(
        s.parse_goal("beam 2", &robot, "goal").unwrap(),
        Goal::Beam(1)
    );
    match s.parse_goal("B:beam 2:-x:-5,0:0", &robot, "goal").unwrap() {
        Goal::Foothold(Foot::B, h) => {
            assert_eq!((h.beam, h.face, h.at), (1, Face::NegX, [-5.0, 0.0]))
        }
        other => panic!("{other:?}"),
    }
    for (text, key) in [
        ("beam 9", "goal.beam"),
        ("C:beam 2:-x:-5,0", "goal.foot"),
        ("B:beam 2:-x:-5", "goal.at"),
        ("B:beam 2:-x:0,60", "goal.at"),
        ("B:beam 2", "goal"),
    ] {
        let e = s.parse_goal(text, &robot, "goal").unwrap_err().to_string();
        assert!(e.contains(&format!("`{key}`")), "{text}: {e}");
    }
}

/// A long beam with the start at one end and a cross beam beyond the
/// other (assets/structures/long_beam.toml): several steps on a coarse
/// lattice.
pub(super) fn long_beam(robot: &Robot) -> ClimbStructure {
    geometric(
        ClimbStructure::from_file(&manifest("assets/structures/long_beam.toml"), robot).unwrap(),
    )
}

/// The fewest steps by a plain breadth-first search over every stance of
/// the candidates, with no heuristic and no necessary condition but the
/// triangle inequality (pivots within 2·ψ_max + t), the pairs tested as
/// the climb tests them (same candidates, seeds, draws).
fn bfs_steps(
    robot: &Robot,
    s: &ClimbStructure,
    o: &crate::climbing::ClimbOptions,
) -> Option<usize> {
    use crate::climbing::{Reach, candidate_footholds, foothold_reach};
    use rayon::prelude::*;
    use std::collections::{HashMap, HashSet};
    let holds = candidate_footholds(robot, s, &o.lattice);
    let poses: Vec<Pose> = holds.iter().map(|h| h.pose(robot, &s.beams)).collect();
    let reach = 2.0 * crate::mechanism::leg_length_range(robot).hi + robot.geometry.t;
    let goal = |st: &[usize; 2]| st.iter().any(|&i| s.beams[holds[i].beam].name == "beam 2");
    let near = |i: usize, j: usize| {
        (poses[i].translation.vector - poses[j].translation.vector).norm() <= reach
    };
    let mut known: HashMap<(usize, usize), bool> = HashMap::new();
    let mut seen: HashSet<[usize; 2]> = HashSet::from([[0, 1]]);
    let n = holds.len();
    let mut layer = vec![[0usize, 1usize]];
    for depth in 0..=o.max_steps {
        if layer.iter().any(goal) {
            return Some(depth);
        }
        let moves: Vec<([usize; 2], usize, usize)> = layer
            .iter()
            .flat_map(|st| (0..2).flat_map(move |m| (0..n).map(move |j| (*st, m, j))))
            .filter(|&(st, m, j)| j != st[0] && j != st[1] && near(st[1 - m], j))
            .collect();
        let mut pairs: Vec<(usize, usize)> = moves
            .iter()
            .map(|&(st, m, j)| (st[1 - m].min(j), st[1 - m].max(j)))
            .filter(|k| !known.contains_key(k))
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let answers: Vec<bool> = pairs
            .par_iter()
            .map(|&(i, j)| {
                let (fixed, _, seed) = o.pair_test(holds[i], holds[j]);
                let (i, j) = if fixed == holds[i] { (i, j) } else { (j, i) };
                foothold_reach(robot, &s.beams, &poses[i], &poses[j], o.samples, seed)
                    == Reach::Reachable
            })
            .collect();
        known.extend(pairs.into_iter().zip(answers));
        let mut next = Vec::new();
        for (st, m, j) in moves {
            let key = (st[1 - m].min(j), st[1 - m].max(j));
            let mut to = st;
            to[m] = j;
            if known[&key] && seen.insert(to) {
                next.push(to);
            }
        }
        layer = next;
    }
    None
}

#[test]
fn the_climb_takes_the_fewest_steps_a_breadth_first_search_finds() {
    use crate::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    let s = long_beam(&robot);
    let mut o = ClimbOptions::default();
    o.lattice.spacing = 30.0;
    o.lattice.yaw_step_deg = 180.0;
    o.proof_boxes = 0;
    let c = climb(&robot, &s, &o).unwrap();
    assert_eq!(c.outcome, ClimbOutcome::Found, "{}", c.describe(&s));
    check_climb(&robot, &s, &c);
    let bfs = bfs_steps(&robot, &s, &o).expect("the BFS reaches beam 2");
    assert!(bfs >= 2, "the test needs a climb of several steps ({bfs})");
    assert_eq!(c.steps.len(), bfs, "A* against breadth-first");
}

#[test]
fn legs_do_not_move_one_foot_twice_in_a_row() {
    use crate::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    let path = manifest("assets/structures/warren_truss.toml");
    let s = geometric(ClimbStructure::from_file(&path, &robot).unwrap());
    // In legs from the start: each leg's first step may move the foot the
    // leg before moved last (two moves where one does, before the join).
    let legs = ClimbOptions {
        exact_pairs: 1,
        ..ClimbOptions::default()
    };
    let c = climb(&robot, &s, &legs).unwrap();
    assert_eq!(c.outcome, ClimbOutcome::Found, "{}", c.describe(&s));
    assert!(c.legs > 1, "the climb ran in legs ({})", c.legs);
    check_climb(&robot, &s, &c);
    for (i, w) in c.steps.windows(2).enumerate() {
        assert_ne!(
            w[0].moving,
            w[1].moving,
            "steps {i} and {} move one foot",
            i + 1
        );
    }
    let whole = climb(&robot, &s, &ClimbOptions::default()).unwrap();
    assert_eq!(
        c.steps.len(),
        whole.steps.len(),
        "as few steps as the whole search"
    );
}
