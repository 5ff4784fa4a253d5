//! Structure files and stances: the shipped structures parse, their start
//! stances stand flush on their faces with a valid posture, and bad input
//! is an error naming the key.

use hyrecro::Robot;
use hyrecro::climbing::{ClimbStructure, Goal, postures_at, relative_pose};
use hyrecro::collision::Obb;
use hyrecro::motion::PoseSetOptions;
use hyrecro::structure::Structure;
use hyrecro::{forward, kinematics::Pose};
use nalgebra::{Matrix3, Vector3};

fn manifest(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn same_pose(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() < 1e-6
        && (a.rotation.matrix() - b.rotation.matrix()).abs().max() < 1e-9
}

#[test]
fn the_shipped_structures_start_flush_with_a_valid_posture() {
    let robot = Robot::default();
    for name in ["example2", "warren_truss", "tower"] {
        let path = manifest(&format!("assets/structures/{name}.toml"));
        let s = ClimbStructure::from_file(&path, &robot).unwrap();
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
    let _ = (Vector3::<f64>::zeros(), Matrix3::<f64>::identity());
}

#[test]
fn a_step_from_beam_1_onto_beam_2_is_valid_in_the_world() {
    use hyrecro::climbing::{Face, Foothold, plan_step, world_pose};
    use hyrecro::planning::{PosePlanOptions, StepKind};
    let robot = Robot::default();
    let s =
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap();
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
        let boxes = hyrecro::collision::RobotBoxes::new(&robot, &st.posture);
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

#[test]
fn the_climb_onto_beam_2_is_valid_step_by_step() {
    use hyrecro::climbing::{ClimbOptions, ClimbOutcome, Foot, climb, swap_roles};
    use hyrecro::motion::ContinuityBound;
    let robot = Robot::default();
    let s =
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap();
    let c = climb(&robot, &s, &ClimbOptions::default()).unwrap();
    assert_eq!(c.outcome, ClimbOutcome::Found);
    assert!(!c.steps.is_empty());
    let bound = ContinuityBound::default_step();
    let mut prev: Option<(Foot, hyrecro::Posture)> = None;
    for (k, step) in c.steps.iter().enumerate() {
        let fixed = step.fixed.pose(&robot, &s.beams);
        assert!(
            same_pose(&fixed, &step.fixed_pose),
            "step {k}: the fixed pose"
        );
        let world = Structure::new(
            &s.beams,
            &Obb::foot(&robot, &fixed.translation.vector, fixed.rotation.matrix()),
        )
        .unwrap();
        let samples = &step.motion.steps;
        let (first, last) = (&samples[0].posture, &samples[samples.len() - 1].posture);
        let at = |q: &hyrecro::Posture| fixed * forward(&robot, q);
        assert!(
            same_pose(&at(first), &step.from.pose(&robot, &s.beams)),
            "step {k} starts on its foothold"
        );
        assert!(
            same_pose(&at(last), &step.to.pose(&robot, &s.beams)),
            "step {k} ends on its foothold"
        );
        for (i, w) in samples.windows(2).enumerate() {
            let d = bound.posture_distance(&w[0].posture, &w[1].posture);
            assert!(d <= 1.0 + 1e-9, "step {k}, sample {i}: jumps {d}");
        }
        for q in samples.iter().map(|x| &x.posture) {
            assert!(q.check_limits(&robot).is_ok());
            let boxes = hyrecro::collision::RobotBoxes::new(&robot, q);
            assert!(!boxes.interferes());
            // The robot's boxes in the world, none inside a beam (the feet
            // flush on faces stand on them).
            for part in hyrecro::collision::Part::ALL {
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
    let last = c.steps.last().unwrap();
    assert_eq!(s.beams[last.to.beam].name, "beam 2");
}

#[test]
fn a_goal_beyond_every_chain_of_footholds_is_proven_out_of_reach() {
    use hyrecro::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    let text = std::fs::read_to_string(manifest("assets/structures/example2.toml")).unwrap();
    let far = "[[beam]]\nname = \"far\"\ncentre = [400.0, -7.0, 0.0]\nsize = [20.0, 10.0, 10.0]\n\n[climb]";
    let text = text.replace("[climb]", far).replace(
        r#"goal = { beam = "beam 2" }"#,
        r#"goal = { beam = "far" }"#,
    );
    let s = ClimbStructure::from_toml_str(&text, "test", &robot).unwrap();
    let c = climb(&robot, &s, &ClimbOptions::default()).unwrap();
    let ClimbOutcome::NoPath { reason } = &c.outcome else {
        panic!("{:?}", c.outcome)
    };
    assert!(reason.starts_with("proven out of reach"), "{reason}");
    assert_eq!(c.footholds_tried, 0, "decided before any emptiness test");
}

#[test]
fn a_goal_from_the_command_line_is_checked_like_the_files() {
    use hyrecro::climbing::{Face, Foot};
    let robot = Robot::default();
    let s =
        ClimbStructure::from_file(&manifest("assets/structures/example2.toml"), &robot).unwrap();
    assert_eq!(s.parse_goal("beam 2", &robot).unwrap(), Goal::Beam(1));
    match s.parse_goal("B:beam 2:-x:-5,0:0", &robot).unwrap() {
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
        let e = s.parse_goal(text, &robot).unwrap_err().to_string();
        assert!(e.contains(&format!("`{key}`")), "{text}: {e}");
    }
}
