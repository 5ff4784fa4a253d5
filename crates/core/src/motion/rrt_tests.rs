//! The generic RRT-Connect on a plane with a wall: every point of the
//! path re-checked, determinism, the goal set, budgets and their errors.

use std::time::Duration;

use rand::Rng;
use rand::rngs::SmallRng;

use super::rrt::{Budget, RrtOptions, SearchFailure, rrt_connect, straight_motion_is_valid};
use super::space::Space;

/// The square [0, 10]² with steps of 0.1 (max-norm), a wall x ∈ [4.85,
/// 5.15] below y = 8 and, optionally, a closed box around (9, 9).
struct Plane {
    boxed_corner: bool,
}

const STEP: f64 = 0.1;

impl Space for Plane {
    type Config = [f64; 2];

    fn sample(&self, rng: &mut SmallRng) -> [f64; 2] {
        [rng.random_range(0.0..=10.0), rng.random_range(0.0..=10.0)]
    }

    fn distance(&self, a: &[f64; 2], b: &[f64; 2]) -> f64 {
        (a[0] - b[0]).abs().max((a[1] - b[1]).abs()) / STEP
    }

    fn interpolate(&self, a: &[f64; 2], b: &[f64; 2], f: f64) -> [f64; 2] {
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    fn is_valid(&self, q: &[f64; 2]) -> bool {
        let inside = (0.0..=10.0).contains(&q[0]) && (0.0..=10.0).contains(&q[1]);
        let wall = (4.85..=5.15).contains(&q[0]) && q[1] < 8.0;
        // A ring around (9, 9): the point (9, 9) is valid but enclosed.
        let r = (q[0] - 9.0).abs().max((q[1] - 9.0).abs());
        let ring = self.boxed_corner && (0.5..=0.8).contains(&r);
        inside && !wall && !ring
    }

    fn cost(&self, a: &[f64; 2], b: &[f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1]) / STEP
    }
}

/// Breaks one option.
type Break = Box<dyn Fn(&mut RrtOptions)>;

fn options(seed: u64) -> RrtOptions {
    RrtOptions {
        seed,
        budget: Budget {
            max_iterations: 5000,
            time_limit: None,
        },
        extend: 4.0,
        resolution: 1.0,
        shortcut_attempts: 100,
    }
}

/// Every point valid (re-checked here), consecutive points within one
/// step, the ends the start's and the goal's.
fn recheck(space: &Plane, path: &[[f64; 2]], start: [f64; 2], goal: [f64; 2]) {
    assert_eq!(path.first(), Some(&start));
    assert_eq!(path.last(), Some(&goal));
    for q in path {
        assert!(space.is_valid(q), "invalid point {q:?}");
    }
    for w in path.windows(2) {
        let d = (w[0][0] - w[1][0]).abs().max((w[0][1] - w[1][1]).abs());
        assert!(d <= STEP, "{:?} → {:?}: {d} > {STEP}", w[0], w[1]);
    }
}

#[test]
fn a_path_around_the_wall_is_found_and_every_point_rechecks() {
    let space = Plane {
        boxed_corner: false,
    };
    let (start, goal) = ([1.0, 1.0], [9.0, 1.0]);
    assert!(!straight_motion_is_valid(&space, &start, &goal, 1.0));
    let search = rrt_connect(&space, &[start], &[goal], &options(3)).unwrap();
    let c = search.outcome.expect("a path exists");
    recheck(&space, &c.path, start, goal);
    // Around the wall: through its gap above y = 8.
    assert!(
        c.path
            .iter()
            .any(|q| (4.85..=5.15).contains(&q[0]) && q[1] >= 8.0)
    );
    // Shortcutting never lengthens the path.
    let cost = |p: &[[f64; 2]]| p.windows(2).map(|w| space.cost(&w[0], &w[1])).sum::<f64>();
    assert!(cost(&c.path) <= cost(&c.tree_path) + 1e-9);
    // 2·√(4² + 7²) ≈ 16.1 units, i.e. 161 steps, at best.
    assert!(cost(&c.path) < 1.25 * 161.3, "{}", cost(&c.path));
    assert!(search.stats.iterations >= 1 && search.stats.checks > 0);
    assert!(search.stats.nearest_queries > 0);
}

#[test]
fn the_same_seed_gives_the_same_path() {
    let space = Plane {
        boxed_corner: false,
    };
    let (start, goal) = ([1.0, 1.0], [9.0, 1.0]);
    let run = |seed| rrt_connect(&space, &[start], &[goal], &options(seed)).unwrap();
    let (a, b, c) = (run(5), run(5), run(6));
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(a.stats.iterations, b.stats.iterations);
    assert_eq!(a.stats.checks, b.stats.checks);
    assert_ne!(a.outcome, c.outcome);
}

#[test]
fn a_goal_set_connects_to_a_reachable_goal() {
    let space = Plane { boxed_corner: true };
    // Goal 0 is enclosed by the ring, goal 2 is invalid, goal 1 is free.
    let goals = [[9.0, 9.0], [9.0, 2.0], [5.0, 1.0]];
    let start = [1.0, 1.0];
    let search = rrt_connect(&space, &[start], &goals, &options(1)).unwrap();
    let c = search.outcome.unwrap();
    assert_eq!((c.start, c.goal), (0, 1));
    recheck(&space, &c.path, start, goals[1]);
    // Only the enclosed goal: the budget runs out, with its numbers.
    let mut o = options(1);
    o.budget.max_iterations = 300;
    let search = rrt_connect(&space, &[start], &goals[..1], &o).unwrap();
    assert_eq!(search.outcome, Err(SearchFailure::Iterations));
    assert_eq!(search.stats.iterations, 300);
    assert!(search.stats.start_nodes > 1);
    // Invalid roots.
    let none = rrt_connect(&space, &[[5.0, 1.0]], &goals, &o).unwrap();
    assert_eq!(none.outcome, Err(SearchFailure::NoValidStart));
    let none = rrt_connect(&space, &[start], &goals[2..], &o).unwrap();
    assert_eq!(none.outcome, Err(SearchFailure::NoValidGoal));
}

#[test]
fn a_zero_budget_and_bad_options_are_errors_naming_the_field() {
    let space = Plane {
        boxed_corner: false,
    };
    let (s, g) = ([1.0, 1.0], [9.0, 1.0]);
    let cases: [(&str, Break); 6] = [
        ("max_iterations", Box::new(|o| o.budget.max_iterations = 0)),
        (
            "time_limit",
            Box::new(|o| o.budget.time_limit = Some(Duration::ZERO)),
        ),
        ("extend", Box::new(|o| o.extend = 0.0)),
        ("extend", Box::new(|o| o.extend = f64::NAN)),
        ("resolution", Box::new(|o| o.resolution = 0.0)),
        ("resolution", Box::new(|o| o.resolution = 1.5)),
    ];
    for (field, break_it) in cases {
        let mut o = options(1);
        break_it(&mut o);
        let e = rrt_connect(&space, &[s], &[g], &o).unwrap_err();
        assert!(
            e.to_string().contains(&format!("`{field}`")),
            "{field}: {e}"
        );
    }
}

#[test]
fn the_time_limit_stops_the_search() {
    let space = Plane {
        boxed_corner: false,
    };
    let mut o = options(1);
    o.budget.time_limit = Some(Duration::from_nanos(1));
    let search = rrt_connect(&space, &[[1.0, 1.0]], &[[9.0, 1.0]], &o).unwrap();
    assert_eq!(search.outcome, Err(SearchFailure::TimeLimit));
    // A limit that is not hit changes nothing.
    o.budget.time_limit = Some(Duration::from_secs(600));
    let limited = rrt_connect(&space, &[[1.0, 1.0]], &[[9.0, 1.0]], &o).unwrap();
    let free = rrt_connect(&space, &[[1.0, 1.0]], &[[9.0, 1.0]], &options(1)).unwrap();
    assert_eq!(limited.outcome, free.outcome);
}
