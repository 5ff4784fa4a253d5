//! The edge check at the continuity resolution, and the shortcutting and
//! densification of a path found by [`super::rrt_connect`].
//!
//! Method. The trees' path is first densified: each edge becomes the
//! points that its check tested (its [`Space::pieces`]: spacing ≤ the
//! resolution, finer where the space asks), so the path is a list of
//! checked configurations, its tree vertices marked. Then:
//! 1. random shortcuts (a fixed number of attempts, from the search's
//!    seeded stream): two points of the dense path drawn uniformly; when
//!    the straight edge between them is shorter (by [`Space::cost`]) than
//!    the path between them and valid at the resolution, its checked
//!    points replace that part of the path, and both ends become vertices;
//! 2. one greedy pass of straight-line skips over the vertices: from each
//!    vertex, the farthest later vertex whose straight edge is shorter and
//!    valid replaces the path in between.
//!
//! Every configuration of the result was checked valid, consecutive ones
//! are at most the resolution apart (by [`Space::distance`]), and its ends
//! are the path's.

use rand::Rng;
use rand::rngs::SmallRng;

use super::space::Space;

/// Relative decrease of the cost below which a shortcut is not taken.
const COST_TOLERANCE: f64 = 1e-9;

/// The validity test of configurations and straight edges at a resolution,
/// counting the configurations it tests.
pub(crate) struct Checker<'s, S: Space> {
    /// The space.
    pub(crate) space: &'s S,
    /// Spacing of the points tested on an edge (continuity steps).
    resolution: f64,
    /// Configurations tested so far.
    pub(crate) checks: u64,
    /// Nearest-neighbour queries so far, and the tree nodes they scanned.
    pub(crate) nearest: (u64, u64),
}

impl<'s, S: Space> Checker<'s, S> {
    /// A checker of `space`'s edges at `resolution` (continuity steps).
    pub(crate) fn new(space: &'s S, resolution: f64) -> Self {
        Checker {
            space,
            resolution,
            checks: 0,
            nearest: (0, 0),
        }
    }

    /// Into how many pieces the edge from `a` to `b` is cut.
    fn pieces(&self, a: &S::Config, b: &S::Config) -> usize {
        self.space.pieces(a, b, self.resolution).max(1)
    }

    /// The points of the edge from `a` to `b` after `a`: the interpolated
    /// ones at k/n (k = 1 … n − 1), then `b` itself. Exactly the points
    /// that [`Checker::motion_is_valid`] tests.
    pub(crate) fn edge_points(&self, a: &S::Config, b: &S::Config) -> Vec<S::Config> {
        let n = self.pieces(a, b);
        let mut out: Vec<S::Config> = (1..n)
            .map(|k| self.space.interpolate(a, b, k as f64 / n as f64))
            .collect();
        out.push(b.clone());
        out
    }

    /// Whether the straight motion from `a` (valid) to `b` is valid: `b`
    /// and every interpolated point of [`Checker::edge_points`] — `b`
    /// first, then the points k/n coarse to fine (k an odd multiple of
    /// 2^m, m from the largest down: the middle first, then the quarters,
    /// …, each once), which finds a collision in the middle of a long edge
    /// sooner; stops at the first invalid point. Then each consecutive
    /// pair, in order, must be [`Space::continuous`].
    pub(crate) fn motion_is_valid(&mut self, a: &S::Config, b: &S::Config) -> bool {
        self.checks += 1;
        if !self.space.is_valid(b) {
            return false;
        }
        let n = self.pieces(a, b);
        let mut stride = 1usize;
        while stride * 2 < n {
            stride *= 2;
        }
        while stride >= 1 {
            for k in (stride..n).step_by(2 * stride) {
                self.checks += 1;
                let q = self.space.interpolate(a, b, k as f64 / n as f64);
                if !self.space.is_valid(&q) {
                    return false;
                }
            }
            stride /= 2;
        }
        // Every point is valid: the consecutive ones, in order, continuous.
        let mut prev = a.clone();
        for q in self.edge_points(a, b) {
            if !self.space.continuous(&prev, &q) {
                return false;
            }
            prev = q;
        }
        true
    }
}

/// A path in dense form: its first point, then every edge's checked
/// points, `true` marking the vertices (the trees' and shortcuts' ends),
/// with the cumulative cost along it.
struct Dense<C> {
    points: Vec<(C, bool)>,
    /// cost[k]: the cost from the first point to point k.
    cost: Vec<f64>,
}

impl<C: Clone> Dense<C> {
    /// The dense form of a path whose edges were checked.
    fn new<S: Space<Config = C>>(checker: &Checker<S>, path: &[C]) -> Self {
        let mut points = Vec::new();
        if let Some(first) = path.first() {
            points.push((first.clone(), true));
        }
        for pair in path.windows(2) {
            let edge = checker.edge_points(&pair[0], &pair[1]);
            let last = edge.len() - 1;
            points.extend(edge.into_iter().enumerate().map(|(k, q)| (q, k == last)));
        }
        let mut dense = Dense {
            points,
            cost: Vec::new(),
        };
        dense.recount(checker.space, 0);
        dense
    }

    /// Recomputes the cumulative cost from point `from` on.
    fn recount<S: Space<Config = C>>(&mut self, space: &S, from: usize) {
        self.cost.truncate(from.max(1));
        if self.cost.is_empty() {
            self.cost.push(0.0);
        }
        for k in self.cost.len()..self.points.len() {
            let step = space.cost(&self.points[k - 1].0, &self.points[k].0);
            self.cost.push(self.cost[k - 1] + step);
        }
    }

    fn len(&self) -> usize {
        self.points.len()
    }

    /// Replaces the path between `i` and `j` by the straight edge when
    /// that is shorter and valid; whether it did.
    fn try_shortcut<S: Space<Config = C>>(
        &mut self,
        checker: &mut Checker<S>,
        i: usize,
        j: usize,
    ) -> bool {
        let space = checker.space;
        let along = self.cost[j] - self.cost[i];
        let straight = space.cost(&self.points[i].0, &self.points[j].0);
        if straight >= along - COST_TOLERANCE * (1.0 + along) {
            return false;
        }
        let (a, b) = (self.points[i].0.clone(), self.points[j].0.clone());
        if !checker.motion_is_valid(&a, &b) {
            return false;
        }
        let edge = checker.edge_points(&a, &b);
        let last = edge.len() - 1;
        self.points[i].1 = true;
        self.points.splice(
            i + 1..=j,
            edge.into_iter().enumerate().map(|(k, q)| (q, k == last)),
        );
        self.recount(space, i + 1);
        true
    }
}

/// Shortcuts `path` (consecutive configurations joined by checked edges)
/// as the module says — `attempts` random shortcuts drawn from `rng`, then
/// one greedy pass over the vertices — and returns it densified.
pub(crate) fn smooth<S: Space>(
    checker: &mut Checker<S>,
    path: &[S::Config],
    attempts: usize,
    rng: &mut SmallRng,
) -> Vec<S::Config> {
    let mut dense = Dense::new(checker, path);
    for _ in 0..attempts {
        let n = dense.len();
        if n < 3 {
            break;
        }
        let (x, y) = (rng.random_range(0..n), rng.random_range(0..n));
        let (i, j) = (x.min(y), x.max(y));
        if j >= i + 2 {
            dense.try_shortcut(checker, i, j);
        }
    }
    // Greedy pass: from each vertex, the farthest later vertex first.
    let mut i = 0;
    while i + 1 < dense.len() {
        let later: Vec<usize> = (i + 2..dense.len())
            .filter(|&k| dense.points[k].1)
            .collect();
        for &j in later.iter().rev() {
            if dense.try_shortcut(checker, i, j) {
                break;
            }
        }
        i = (i + 1..dense.len())
            .find(|&k| dense.points[k].1)
            .unwrap_or(dense.len());
    }
    dense.points.into_iter().map(|(q, _)| q).collect()
}
