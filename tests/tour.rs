//! Tours (`[climb] goals = [...]`, docs/climbing.md "Tours"): the order the
//! tour takes has as few steps as a brute force over every order, each
//! leg planned by the same per-leg planner from where the previous ended;
//! climb.json gives the order and each step's leg; a file with both `goal`
//! and `goals` is refused.

use std::collections::HashMap;

use hyrecro::Robot;
use hyrecro::climbing::{ClimbOptions, ClimbOutcome, ClimbStructure, Foot, climb, climb_from};
use hyrecro::kinematics::Posture;

/// A 500 cm deck and five posts beside it, at both ends and between.
const DECK: &str = r#"
name = "deck with posts"
[[beam]]
name = "deck"
centre = [150.0, -7.0, 0.0]
size = [500.0, 10.0, 10.0]
[[beam]]
name = "post 0"
centre = [-80.0, 20.0, 30.0]
size = [10.0, 50.0, 10.0]
[[beam]]
name = "post 1"
centre = [380.0, 20.0, -30.0]
size = [10.0, 50.0, 10.0]
[[beam]]
name = "post 2"
centre = [250.0, 20.0, 30.0]
size = [10.0, 50.0, 10.0]
[[beam]]
name = "post 3"
centre = [30.0, 20.0, -30.0]
size = [10.0, 50.0, 10.0]
[[beam]]
name = "post 4"
centre = [150.0, 20.0, -30.0]
size = [10.0, 50.0, 10.0]
[climb]
start.a = { beam = "deck", face = "+y", at = [0.0, -20.0], yaw_deg = 90.0 }
start.b = { beam = "deck", face = "+y", at = [0.0, 20.0], yaw_deg = 90.0 }
goals = [{ beam = "post 0" }, { beam = "post 1" }, { beam = "post 2" }, { beam = "post 3" }, { beam = "post 4" }]
"#;

fn options() -> ClimbOptions {
    let mut o = ClimbOptions::default();
    o.lattice.spacing = 20.0;
    o.lattice.yaw_step_deg = 180.0;
    o.proof_boxes = 0;
    o
}

type Stand = ([hyrecro::climbing::Foothold; 2], Option<(Foot, Posture)>);

/// Every order, depth first; each prefix's legs planned once.
fn brute_force(
    robot: &Robot,
    s: &ClimbStructure,
    o: &ClimbOptions,
    stand: Stand,
    left: Vec<usize>,
    memo: &mut HashMap<Vec<usize>, Option<(usize, Stand)>>,
    prefix: Vec<usize>,
) -> Option<usize> {
    if left.is_empty() {
        return Some(0);
    }
    let mut best: Option<usize> = None;
    for &g in &left {
        let mut key = prefix.clone();
        key.push(g);
        let leg = *memo.entry(key.clone()).or_insert_with(|| {
            let leg_s = ClimbStructure {
                start: stand.0,
                goal: s.tour[g].clone(),
                tour: Vec::new(),
                ..s.clone()
            };
            let c = climb_from(robot, &leg_s, o, stand.1).unwrap();
            (c.outcome == ClimbOutcome::Found).then(|| {
                let mut holds = stand.0;
                let mut posture = stand.1;
                for st in &c.steps {
                    let (i, holder) = match st.moving {
                        Foot::A => (0, Foot::B),
                        Foot::B => (1, Foot::A),
                    };
                    holds[i] = st.to;
                    posture = Some((holder, st.motion.steps.last().unwrap().posture));
                }
                (c.steps.len(), (holds, posture))
            })
        });
        let Some((steps, next)) = leg else { continue };
        let rest: Vec<usize> = left.iter().copied().filter(|&k| k != g).collect();
        if let Some(more) = brute_force(robot, s, o, next, rest, memo, key) {
            best = Some(best.map_or(steps + more, |b| b.min(steps + more)));
        }
    }
    best
}

/// The most steps of a complete order among the legs the brute force planned.
fn worst_order(
    robot: &Robot,
    s: &ClimbStructure,
    o: &ClimbOptions,
    memo: &HashMap<Vec<usize>, Option<(usize, Stand)>>,
) -> usize {
    let _ = (robot, s, o);
    let mut worst = 0;
    for (key, leg) in memo {
        if key.len() == 5 && leg.is_some() {
            let total: usize = (1..=5)
                .map(|n| memo[&key[..n].to_vec()].as_ref().map_or(0, |l| l.0))
                .sum();
            worst = worst.max(total);
        }
    }
    worst
}

#[test]
fn a_tour_takes_as_few_steps_as_every_order_tried() {
    let robot = Robot::default();
    let s = ClimbStructure::from_toml_str(DECK, "test", &robot).unwrap();
    assert_eq!(s.tour.len(), 5);
    let o = options();
    let tour = climb(&robot, &s, &o).unwrap();
    assert_eq!(tour.outcome, ClimbOutcome::Found, "{}", tour.describe(&s));
    let mut order = tour.goals_order.clone();
    order.sort_unstable();
    assert_eq!(order, [0, 1, 2, 3, 4], "every goal once");
    // Each leg ends with a foot on its goal, in the order given (a leg of
    // no steps: a foot already stands on it).
    let mut holds = s.start;
    let mut k = 0;
    for (leg, &g) in tour.goals_order.iter().enumerate() {
        for st in tour.steps.iter().filter(|st| st.leg == leg) {
            holds[usize::from(st.moving == Foot::B)] = st.to;
            k += 1;
        }
        let hyrecro::climbing::Goal::Beam(b) = s.tour[g] else {
            panic!()
        };
        assert!(
            holds.iter().any(|h| h.beam == b),
            "leg {leg} ends on goal {g}"
        );
    }
    assert_eq!(k, tour.steps.len());
    let mut memo = HashMap::new();
    let best = brute_force(
        &robot,
        &s,
        &o,
        (s.start, None),
        (0..5).collect(),
        &mut memo,
        vec![],
    )
    .expect("some order visits every post");
    assert_eq!(tour.steps.len(), best, "the tour against every order");
    // Orders differ here, so the comparison can fail: the worst order takes
    // more steps than the best.
    let worst = worst_order(&robot, &s, &o, &memo);
    assert!(
        worst > best,
        "every order takes {best} steps: the test tells nothing"
    );
}

#[test]
fn a_file_with_goal_and_goals_is_refused_and_climb_json_gives_the_order() {
    let robot = Robot::default();
    let both = DECK.replace("goals = [", "goal = { beam = \"post 0\" }\ngoals = [");
    let e = ClimbStructure::from_toml_str(&both, "test", &robot)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`climb.goals`"), "{e}");
    let bad = DECK.replace("{ beam = \"post 2\" }", "{ beam = \"post 9\" }");
    let e = ClimbStructure::from_toml_str(&bad, "test", &robot)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`climb.goals[2].beam`"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("deck.toml");
    std::fs::write(
        &file,
        DECK.replace(", { beam = \"post 3\" }, { beam = \"post 4\" }", ""),
    )
    .unwrap();
    let out = dir.path().join("climb.json");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args([
            "climb",
            "--quiet",
            "--spacing",
            "20",
            "--yaw-step",
            "180",
            "--structure",
        ])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--save")
        .arg(dir.path().join("climb.rrd"))
        .status()
        .unwrap();
    assert!(status.success());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let order: Vec<u64> = json["goals_order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let mut sorted = order.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, [0, 1, 2]);
    let legs: Vec<u64> = json["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["leg"].as_u64().unwrap())
        .collect();
    assert!(
        legs.windows(2).all(|w| w[0] <= w[1]) && legs.last() == Some(&2),
        "{legs:?}"
    );
}
