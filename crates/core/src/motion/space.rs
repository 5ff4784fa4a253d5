//! The configuration space a joint-space search runs in ([`Space`]): what
//! [`super::rrt_connect`] and the shortcutting (`shortcut.rs`) ask of it,
//! and how finely an edge is checked ([`edge_pieces`]).

use rand::rngs::SmallRng;

/// A configuration space for `super::rrt_connect`: sampling, a metric in
/// continuity steps, straight-line interpolation and the validity of one
/// configuration (the edge check at the resolution is built on these).
pub trait Space {
    /// A configuration (for the robot: a posture).
    type Config: Clone;

    /// A random configuration drawn from `rng` (valid or not).
    fn sample(&self, rng: &mut SmallRng) -> Self::Config;

    /// The distance from `a` to `b` along the straight line of
    /// [`Space::interpolate`], in continuity steps (1 = the largest change
    /// between consecutive configurations). A max-norm for the robot.
    fn distance(&self, a: &Self::Config, b: &Self::Config) -> f64;

    /// The configuration a fraction `f` ∈ [0, 1] of the way from `a` to
    /// `b` on the straight line (periodic coordinates the shorter way).
    fn interpolate(&self, a: &Self::Config, b: &Self::Config, f: f64) -> Self::Config;

    /// Whether configuration `q` is valid (within limits, free).
    fn is_valid(&self, q: &Self::Config) -> bool;

    /// Into how many equal pieces (of the interpolation parameter) the
    /// straight edge from `a` to `b` is cut for its check at `resolution`
    /// (continuity steps): `edge_pieces` of the distance unless the space
    /// asks for more (e.g. a bound on how far the robot's boxes move).
    fn pieces(&self, a: &Self::Config, b: &Self::Config, resolution: f64) -> usize {
        edge_pieces(self.distance(a, b), resolution)
    }

    /// The length of the straight edge from `a` to `b` that shortcutting
    /// minimises (same unit as [`Space::distance`]); the distance itself
    /// unless the space says otherwise.
    fn cost(&self, a: &Self::Config, b: &Self::Config) -> f64 {
        self.distance(a, b)
    }

    /// Whether the motion between two consecutive checked configurations
    /// `a` and `b` of an edge (both valid) is continuous in what the space
    /// maps them to — e.g. the postures of two points of the IK manifold
    /// within the continuity bound in every joint. Always, unless the
    /// space says otherwise (a configuration that is the posture itself).
    fn continuous(&self, a: &Self::Config, b: &Self::Config) -> bool {
        let _ = (a, b);
        true
    }
}

/// Edges are cut into pieces of at most (1 − this) × the resolution, so
/// that rounding never puts consecutive points beyond it.
const SPACING_MARGIN: f64 = 1e-9;

/// The number of equal pieces that cut an edge of `length` into pieces of
/// at most `resolution` (same unit): ⌈length / resolution⌉ (with a margin
/// against rounding), at least 1.
pub(crate) fn edge_pieces(length: f64, resolution: f64) -> usize {
    let n = (length / (resolution * (1.0 - SPACING_MARGIN))).ceil();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}
