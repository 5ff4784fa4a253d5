//! The climb's proofs: what the certified method says of a foothold pair
//! (proved unreachable, or a witness the sampled test missed) is true,
//! with and without gravity.

use super::climbing::{check_climb, geometric, long_beam, manifest};
use crate::Robot;
use crate::climbing::{ClimbStructure, NoClimb, relative_pose};
use crate::kinematics::Pose;
use crate::structure::Structure;

/// The world poses of `s`'s footholds on a coarse lattice (30 cm, 180°).
fn coarse_footholds(robot: &Robot, s: &ClimbStructure) -> Vec<Pose> {
    use crate::climbing::{Lattice, candidate_footholds};
    let lattice = Lattice {
        spacing: 30.0,
        yaw_step_deg: 180.0,
        ..Lattice::default()
    };
    let holds = candidate_footholds(robot, s, &lattice);
    holds.iter().map(|h| h.pose(robot, &s.beams)).collect()
}

#[test]
fn proved_footholds_are_unreachable_and_reachable_ones_never_proved() {
    use crate::certify::CertifyOptions;
    use crate::climbing::{Reach, certify_reach, foothold_reach};
    use crate::workspace::reachable_at;
    let robot = Robot::default();
    let s = long_beam(&robot);
    let poses = coarse_footholds(&robot, &s);
    let options = CertifyOptions::default();
    let (mut proved, mut reachable) = (0, 0);
    for (j, target) in poses.iter().enumerate().skip(1).step_by(2) {
        let fixed = &poses[0];
        let sampled = foothold_reach(&robot, &s.beams, fixed, target, 500, j as u64);
        let seen = crate::climbing::seen_by(&robot, &s.beams, fixed);
        let certified = certify_reach(&robot, seen.as_ref(), fixed, target, &options);
        if sampled == Reach::Reachable {
            reachable += 1;
            assert_ne!(
                certified,
                Reach::Proved,
                "foothold {j}: a witness and a proof"
            );
        }
        if certified == Reach::Proved {
            proved += 1;
            let structure = crate::climbing::structure_in(&robot, fixed, &s.beams).unwrap();
            let rel = relative_pose(fixed, target);
            assert!(
                reachable_at(&robot, &structure, &rel, 20_000, 7).is_none(),
                "foothold {j}: proved, yet 20 000 draws find a posture"
            );
        }
    }
    assert!(
        proved > 0 && reachable > 0,
        "{proved} proved, {reachable} reachable"
    );
}

#[test]
fn certified_witnesses_reopen_steps_the_sampled_test_missed() {
    use crate::climbing::{ClimbOptions, ClimbOutcome, climb};
    let robot = Robot::default();
    // A short beam 140 cm beyond beam 1's end: near the limit of a step.
    let text = std::fs::read_to_string(manifest("assets/structures/example2.toml")).unwrap();
    let text = text.replace(
        "centre = [72.0, 45.0, 0.0]\nsize = [10.0, 100.0, 10.0]",
        "centre = [240.0, -7.0, 0.0]\nsize = [20.0, 10.0, 10.0]",
    );
    let s = geometric(ClimbStructure::from_toml_str(&text, "test", &robot).unwrap());
    let mut o = ClimbOptions::default();
    o.lattice.spacing = 20.0;
    o.lattice.yaw_step_deg = 180.0;
    // Few draws a pair, so that the sampled test misses the steps at the
    // limit of reach whatever the seeds.
    o.samples = 20;
    let with = climb(&robot, &s, &o).unwrap();
    o.proof_boxes = 0;
    let without = climb(&robot, &s, &o).unwrap();
    let ClimbOutcome::NoPath { reason } = &without.outcome else {
        panic!(
            "the sampled test alone finds no climb here: {:?}",
            without.outcome
        )
    };
    assert!(matches!(reason, NoClimb::NoRoute(_)), "{reason:?}");
    assert!(reason.to_string().contains("not proven"), "{reason}");
    assert_eq!(with.outcome, ClimbOutcome::Found, "{}", with.describe(&s));
    check_climb(&robot, &s, &with);
}

#[test]
fn certified_witnesses_under_gravity_hold_on_both_feet() {
    use crate::certify::{CertifyOptions, Verdict, certify_pose};
    use crate::climbing::seen_by;
    use crate::feasibility::posture_is_feasible;
    use crate::kinematics::InverseKinematics;
    // The shipped robot 20 times as strong: it holds some postures of the
    // long beam under the file's gravity, not all.
    let text = crate::robot::DEFAULT_ROBOT_TOML
        .replace("holding_force_n = 200.0", "holding_force_n = 4000.0")
        .replace("max_force_n = 100.0", "max_force_n = 2000.0")
        .replace("max_torque_nm = 4.1", "max_torque_nm = 82.0");
    let robot = Robot::from_toml_str(&text, "test").unwrap();
    let path = manifest("assets/structures/long_beam.toml");
    let s = ClimbStructure::from_file(&path, &robot).unwrap();
    assert!(s.beams.gravity().is_some(), "the file states its gravity");
    let poses = coarse_footholds(&robot, &s);
    let options = CertifyOptions::default();
    let fixed = &poses[0];
    let seen = seen_by(&robot, &s.beams, fixed).expect("the start foot on a face");
    let geometric = seen_by(&robot, &s.beams.clone().with_gravity(None), fixed).unwrap();
    let (mut witnesses, mut statics_fails) = (0, 0);
    for target in poses.iter().skip(1).step_by(3) {
        let rel = relative_pose(fixed, target);
        let ik = InverseKinematics::new(&robot, &rel);
        for &branch in ik.branches() {
            let posture = |structure: &Structure| match certify_pose(
                &robot, structure, &rel, branch, &options, false,
            )
            .0
            {
                Verdict::Reachable(dv) => Some(ik.branch(branch).solve(&dv).unwrap()),
                _ => None,
            };
            if let Some(q) = posture(&seen) {
                witnesses += 1;
                assert!(
                    posture_is_feasible(&robot, &seen, &q),
                    "a certified witness that does not hold: {q:?}"
                );
            }
            // The same search without gravity meets postures that do not
            // hold: the witness test above is not empty.
            if let Some(q) = posture(&geometric) {
                statics_fails += usize::from(!posture_is_feasible(&robot, &seen, &q));
            }
        }
    }
    assert!(
        witnesses > 0 && statics_fails > 0,
        "{witnesses} witnesses under gravity, {statics_fails} geometric ones that do not hold"
    );
}
