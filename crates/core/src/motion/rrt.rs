//! A bidirectional RRT-Connect (Kuffner and LaValle, ICRA 2000) over any
//! configuration space ([`Space`]): one tree grows from a set of start
//! configurations, the other from a set of goal configurations; each
//! iteration extends one tree by at most one step towards a random sample
//! and greedily connects the other tree to the new node, then the trees
//! swap roles. The path found is shortcut and densified (`shortcut.rs`).
//!
//! Distances are in continuity steps: a [`Space::distance`] of 1 is the
//! largest change between consecutive configurations of a motion. Every
//! edge is checked at [`RrtOptions::resolution`] (≤ 1 step): all its
//! points at that spacing are valid, and those checked points are the ones
//! the densified path returns.
//!
//! Deterministic: every random draw comes from one `SmallRng` seeded by
//! [`RrtOptions::seed`], in a fixed order, on one thread; nearest
//! neighbours break ties by the lowest node index. The wall-time limit only
//! stops the search: a search that ends before it gives the same result on
//! any machine; one that it stops reports [`SearchFailure::TimeLimit`].

use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand::rngs::SmallRng;

use super::shortcut::{Checker, smooth};
use super::space::Space;
use crate::error::{Error, Result};

/// How much work a search may do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Most iterations (one random sample each: extend one tree, connect
    /// the other). At least 1.
    pub max_iterations: usize,
    /// Optional wall-time limit of the search (shortcutting is not
    /// counted: it has its own fixed number of attempts). It only stops
    /// the search, so a result found before it is the same on any machine.
    pub time_limit: Option<Duration>,
}

/// The options of `rrt_connect`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtOptions {
    /// Seed of the one random stream (samples, then shortcuts).
    pub seed: u64,
    /// Iterations and time.
    pub budget: Budget,
    /// Longest edge added to a tree by one extension (continuity steps, > 0).
    pub extend: f64,
    /// Spacing of the checked points on every edge (continuity steps, in
    /// (0, 1]): the densified path's consecutive configurations are at
    /// most this far apart.
    pub resolution: f64,
    /// Random shortcut attempts on the path found (then one greedy pass).
    pub shortcut_attempts: usize,
}

impl RrtOptions {
    /// Checks every option; the error names the field and the value (a
    /// zero budget is an error).
    pub(crate) fn validate(&self) -> Result<()> {
        if self.budget.max_iterations == 0 {
            return Err(Error::invalid(
                "max_iterations",
                "0: the search needs a budget of at least one iteration",
            ));
        }
        if let Some(t) = self.budget.time_limit
            && t.is_zero()
        {
            return Err(Error::invalid(
                "time_limit",
                "0 s: give a positive wall-time limit, or none",
            ));
        }
        if !(self.extend.is_finite() && self.extend > 0.0) {
            return Err(Error::invalid(
                "extend",
                format!("{}: a positive number of continuity steps", self.extend),
            ));
        }
        if !(self.resolution > 0.0 && self.resolution <= 1.0) {
            return Err(Error::invalid(
                "resolution",
                format!(
                    "{}: a fraction of the continuity step in (0, 1]",
                    self.resolution
                ),
            ));
        }
        Ok(())
    }
}

/// What a search did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchStats {
    /// Iterations used (random samples drawn).
    pub iterations: usize,
    /// Nodes of the tree grown from the starts (its roots included).
    pub start_nodes: usize,
    /// Nodes of the tree grown from the goals.
    pub goal_nodes: usize,
    /// Configurations tested for validity, search and shortcutting.
    pub checks: u64,
    /// Nearest-neighbour queries of the search.
    pub nearest_queries: u64,
    /// Tree nodes those queries scanned (each an exact linear scan: the
    /// work of the nearest neighbours, machine-independent).
    pub nearest_scanned: u64,
    /// Wall time of the search (to the connection or the failure).
    pub search_time: Duration,
    /// Wall time of shortcutting and densification.
    pub smoothing_time: Duration,
}

/// Why a search found no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SearchFailure {
    /// No start configuration is valid.
    NoValidStart,
    /// No goal configuration is valid.
    NoValidGoal,
    /// Every iteration of the budget was used without connecting the trees.
    Iterations,
    /// The wall-time limit stopped the search.
    TimeLimit,
}

/// A path found: from one start to one goal configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection<C> {
    /// Index (into the starts given) of the start it leaves from.
    pub start: usize,
    /// Index (into the goals given) of the goal it reaches.
    pub goal: usize,
    /// The trees' vertices along the path, start to goal, before
    /// shortcutting (consecutive ones joined by checked edges).
    pub tree_path: Vec<C>,
    /// The shortcut path, densified: every configuration checked valid,
    /// consecutive ones at most [`RrtOptions::resolution`] apart; its first
    /// and last configurations are the start's and the goal's.
    pub path: Vec<C>,
}

/// The result of `rrt_connect`: a connection or why none, with the work done.
#[derive(Debug, Clone, PartialEq)]
pub struct Search<C> {
    /// The path, or why none was found.
    pub outcome: std::result::Result<Connection<C>, SearchFailure>,
    /// Iterations, tree sizes, checks and times.
    pub stats: SearchStats,
}

/// One tree: its configurations, parents and the index of its root in the
/// configurations given.
struct Tree<C> {
    nodes: Vec<C>,
    parent: Vec<Option<usize>>,
    root: Vec<usize>,
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

impl<C: Clone> Tree<C> {
    fn new(roots: &[C], keep: impl Fn(&C) -> bool) -> Self {
        let mut tree = Tree {
            nodes: Vec::new(),
            parent: Vec::new(),
            root: Vec::new(),
        };
        for (k, q) in roots.iter().enumerate() {
            if keep(q) {
                tree.nodes.push(q.clone());
                tree.parent.push(None);
                tree.root.push(k);
            }
        }
        tree
    }

    /// The node nearest `q` (exact, by a linear scan; ties: lowest index),
    /// counted in the checker.
    fn nearest<S: Space<Config = C>>(&self, checker: &mut Checker<S>, q: &C) -> (usize, f64) {
        let space = checker.space;
        checker.nearest.0 += 1;
        checker.nearest.1 += self.nodes.len() as u64;
        let mut best = (0, f64::INFINITY);
        for (k, n) in self.nodes.iter().enumerate() {
            let d = space.distance(n, q);
            if d < best.1 {
                best = (k, d);
            }
        }
        best
    }

    fn add(&mut self, q: C, parent: usize) -> usize {
        self.nodes.push(q);
        self.parent.push(Some(parent));
        self.root.push(self.root[parent]);
        self.nodes.len() - 1
    }

    /// The configurations from node `k` up to its root.
    fn to_root(&self, mut k: usize) -> Vec<C> {
        let mut out = vec![self.nodes[k].clone()];
        while let Some(p) = self.parent[k] {
            out.push(self.nodes[p].clone());
            k = p;
        }
        out
    }

    /// One RRT extension towards `target`: at most `step` from the nearest
    /// node, added when the edge is valid at the checker's resolution.
    fn extend<S: Space<Config = C>>(
        &mut self,
        checker: &mut Checker<S>,
        target: &C,
        step: f64,
    ) -> Extend {
        let space = checker.space;
        let (near, d) = self.nearest(checker, target);
        let (q, reached) = if d <= step {
            (target.clone(), true)
        } else {
            (
                space.interpolate(&self.nodes[near], target, step / d),
                false,
            )
        };
        if !checker.motion_is_valid(&self.nodes[near], &q) {
            return Extend::Trapped;
        }
        let k = self.add(q, near);
        if reached {
            Extend::Reached(k)
        } else {
            Extend::Advanced(k)
        }
    }

    /// Repeated extensions towards `target` until it is reached or trapped.
    fn connect<S: Space<Config = C>>(
        &mut self,
        checker: &mut Checker<S>,
        target: &C,
        step: f64,
    ) -> Extend {
        loop {
            match self.extend(checker, target, step) {
                Extend::Advanced(_) => continue,
                other => return other,
            }
        }
    }
}

/// Searches a path from one of `starts` to one of `goals` in `space` with
/// RRT-Connect, then shortcuts and densifies it (`shortcut.rs`). Invalid
/// starts and goals are left out of the trees. Before the first iteration
/// each start tries the straight edge to its nearest goal. `Err` only for
/// invalid options ([`RrtOptions::validate`]).
pub(crate) fn rrt_connect<S: Space>(
    space: &S,
    starts: &[S::Config],
    goals: &[S::Config],
    options: &RrtOptions,
) -> Result<Search<S::Config>> {
    options.validate()?;
    let clock = Instant::now();
    let mut rng = SmallRng::seed_from_u64(options.seed);
    let mut checker = Checker::new(space, options.resolution);
    let mut a = Tree::new(starts, |q| checker.space.is_valid(q));
    let mut b = Tree::new(goals, |q| checker.space.is_valid(q));
    checker.checks += (starts.len() + goals.len()) as u64;
    let mut stats = SearchStats::at_start(a.nodes.len(), b.nodes.len(), checker.checks);
    let no_end = match (a.nodes.is_empty(), b.nodes.is_empty()) {
        (true, _) => Some(SearchFailure::NoValidStart),
        (false, true) => Some(SearchFailure::NoValidGoal),
        _ => None,
    };
    if let Some(f) = no_end {
        stats.search_time = clock.elapsed();
        let outcome = Err(f);
        return Ok(Search { outcome, stats });
    }
    let mut joined = straight_join(&mut a, &b, &mut checker);
    // `swapped`: whether `a` is the goal tree.
    let mut swapped = false;
    let mut failure = SearchFailure::Iterations;
    while joined.is_none() && stats.iterations < options.budget.max_iterations {
        if options
            .budget
            .time_limit
            .is_some_and(|t| clock.elapsed() > t)
        {
            failure = SearchFailure::TimeLimit;
            break;
        }
        stats.iterations += 1;
        let target = space.sample(&mut rng);
        joined = extend_and_connect(&mut a, &mut b, &mut checker, &target, options)
            .map(|(k, m)| (k, m, swapped));
        if joined.is_none() {
            std::mem::swap(&mut a, &mut b);
            swapped = !swapped;
        }
    }
    let (start_tree, goal_tree) = if swapped { (&b, &a) } else { (&a, &b) };
    stats.start_nodes = start_tree.nodes.len();
    stats.goal_nodes = goal_tree.nodes.len();
    stats.search_time = clock.elapsed();
    (stats.nearest_queries, stats.nearest_scanned) = checker.nearest;
    let Some((i, j, was_swapped)) = joined else {
        stats.checks = checker.checks;
        let outcome = Err(failure);
        return Ok(Search { outcome, stats });
    };
    // (i in the tree that was `a`, j in the other) → (start node, goal node).
    let (si, gj) = if was_swapped { (j, i) } else { (i, j) };
    let tree_path = joined_path(start_tree, goal_tree, si, gj);
    let (start, goal) = (start_tree.root[si], goal_tree.root[gj]);
    let smoothing = Instant::now();
    let path = smooth(
        &mut checker,
        &tree_path,
        options.shortcut_attempts,
        &mut rng,
    );
    stats.smoothing_time = smoothing.elapsed();
    stats.checks = checker.checks;
    Ok(Search {
        outcome: Ok(Connection {
            start,
            goal,
            tree_path,
            path,
        }),
        stats,
    })
}

impl SearchStats {
    /// Before the first iteration: the trees' valid roots and the
    /// validity checks made so far.
    fn at_start(start_nodes: usize, goal_nodes: usize, checks: u64) -> Self {
        SearchStats {
            iterations: 0,
            start_nodes,
            goal_nodes,
            checks,
            nearest_queries: 0,
            nearest_scanned: 0,
            search_time: Duration::ZERO,
            smoothing_time: Duration::ZERO,
        }
    }
}

/// The path from a start through the start tree's node `si`, joined to
/// the goal tree's node `gj` (the same configuration: kept once), to a
/// goal.
fn joined_path<C: Clone>(
    start_tree: &Tree<C>,
    goal_tree: &Tree<C>,
    si: usize,
    gj: usize,
) -> Vec<C> {
    let mut path = start_tree.to_root(si);
    path.reverse();
    path.extend(goal_tree.to_root(gj).into_iter().skip(1));
    path
}

/// The straight edge from each start of `a` to its nearest goal of `b`,
/// the first valid one: (the goal's copy in `a`, the goal in `b`, false),
/// the goal joining the start tree as a connection does.
fn straight_join<S: Space>(
    a: &mut Tree<S::Config>,
    b: &Tree<S::Config>,
    checker: &mut Checker<S>,
) -> Option<(usize, usize, bool)> {
    for i in 0..a.nodes.len() {
        let (j, _) = b.nearest(checker, &a.nodes[i]);
        if checker.motion_is_valid(&a.nodes[i], &b.nodes[j]) {
            let k = a.add(b.nodes[j].clone(), i);
            return Some((k, j, false));
        }
    }
    None
}

/// One iteration: `a` extended towards `target`, then `b` connected
/// greedily to the new node; the joining nodes (in `a`, in `b`) when it
/// reaches.
fn extend_and_connect<S: Space>(
    a: &mut Tree<S::Config>,
    b: &mut Tree<S::Config>,
    checker: &mut Checker<S>,
    target: &S::Config,
    options: &RrtOptions,
) -> Option<(usize, usize)> {
    let k = match a.extend(checker, target, options.extend) {
        Extend::Trapped => return None,
        Extend::Advanced(k) | Extend::Reached(k) => k,
    };
    let q = a.nodes[k].clone();
    match b.connect(checker, &q, options.extend) {
        Extend::Reached(m) => Some((k, m)),
        _ => None,
    }
}

#[cfg(test)]
/// Whether the straight motion from `a` to `b` is valid at `resolution`
/// (continuity steps, in (0, 1]): `b` and every point of the edge's
/// [`Space::pieces`] valid — the check every edge of [`rrt_connect`]
/// passes (`a` is taken as valid: test it with [`Space::is_valid`]).
pub(crate) fn straight_motion_is_valid<S: Space>(
    space: &S,
    a: &S::Config,
    b: &S::Config,
    resolution: f64,
) -> bool {
    Checker::new(space, resolution).motion_is_valid(a, b)
}
