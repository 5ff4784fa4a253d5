//! The free configuration space of one stance: foot A fixed on the
//! structure, foot B free in space. A configuration is a posture (the eight
//! coordinates φ1A, φ2A, ψA, θA, φ1B, φ2B, ψB, θB that plan.json stores);
//! it is valid when [`posture_is_feasible`] accepts it (both legs within
//! limits, no interference of the robot with itself, no box in a beam).

use std::f64::consts::PI;

use rand::Rng;
use rand::rngs::SmallRng;

use super::ContinuityBound;
use super::space::{Space, edge_pieces};
use crate::feasibility::kernel::wrap;
use crate::feasibility::posture_is_feasible;
use crate::kinematics::{Posture, wrap_angle};
use crate::leg::leg_psi_interval;
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::structure::Structure;

/// Draws of (φ1, φ2) tried before a leg's length falls back to the middle
/// of the range of any leg (the interval h + I(φ1) ⊕ I(φ2) is non-empty
/// for every angle within φ_max with the paper's robot).
const LEG_DRAWS: usize = 16;

/// One stance's configuration space for `super::rrt_connect`, distances
/// in continuity steps of `bound`.
///
/// - Sampling: each leg's φ1, φ2 uniform in [−φ_max, φ_max], its ψ uniform
///   in its interval h + I(φ1) ⊕ I(φ2) (`leg_psi_interval`); θA, θB
///   uniform in (−π, π].
/// - Distance: the scaled max-norm over the eight coordinates — angles
///   against `bound.angle`, ψA, ψB against `bound.psi` — with θA, θB
///   (unlimited) the shorter way round and φ straight (their limits are an
///   interval; periodic too when φ_max = 180°). Never below
///   [`ContinuityBound::posture_distance`].
/// - Interpolation: straight in those coordinates, θ the shorter way, the
///   result's θ wrapped into (−π, π].
/// - Cost (what shortcutting minimises): the Euclidean norm of the same
///   scaled differences, so that a shortcut also straightens the joints
///   that do not set the max-norm.
/// - Edge pieces: enough for the resolution in continuity steps and, with
///   a sweep bound (`StanceSpace::with_sweep`), enough that no point of
///   the robot moves more than the sweep (cm) between consecutive checked
///   postures (`StanceSpace::sweep_bound`).
#[derive(Debug, Clone, Copy)]
pub struct StanceSpace<'a> {
    robot: &'a Robot,
    structure: &'a Structure,
    bound: ContinuityBound,
    phi_max: f64,
    /// φ_max = 180°: the revolutes are periodic too.
    periodic_phi: bool,
    /// Fallback leg length (cm): the middle of the range of any leg.
    psi_fallback: f64,
    /// Largest displacement of a point of the robot between consecutive
    /// checked postures (cm), if bounded.
    sweep: Option<f64>,
    /// t, the hip link's length (cm).
    t: f64,
    /// ρ: every point of a box lies within this of the skeleton (foot A
    /// pivot → hip A → hip B → foot B pivot) (cm).
    rho: f64,
}

impl<'a> StanceSpace<'a> {
    /// The stance of `robot` with foot A on `structure`, measured in steps
    /// of `bound`.
    pub fn new(robot: &'a Robot, structure: &'a Structure, bound: ContinuityBound) -> Self {
        let phi_max = robot.phi_max();
        let c = &robot.collision;
        let g = &robot.geometry;
        let foot =
            (0.25 * g.p * g.p + c.foot_height * c.foot_height + 0.25 * c.foot_depth.powi(2)).sqrt();
        let body = 0.5 * c.body_width.hypot(c.body_depth);
        let hip = 0.5 * c.hip_height.hypot(c.hip_depth);
        StanceSpace {
            robot,
            structure,
            bound,
            phi_max,
            periodic_phi: phi_max >= PI - 1e-12,
            psi_fallback: leg_length_range(robot).mid(),
            sweep: None,
            t: g.t,
            rho: foot.max(body).max(hip),
        }
    }

    /// The same space whose edges are also cut so that no point of the
    /// robot moves more than `sweep` cm between consecutive checked
    /// postures (by [`StanceSpace::sweep_bound`]); `None`: the continuity
    /// steps alone. A non-positive or non-finite sweep is ignored.
    pub(crate) fn with_sweep(self, sweep: Option<f64>) -> Self {
        StanceSpace {
            sweep: sweep.filter(|s| s.is_finite() && *s > 0.0),
            ..self
        }
    }

    /// An upper bound (cm) of how far any point of the robot's boxes moves
    /// along the straight edge from `a` to `b`: Σ |Δq_i|·R_i over the
    /// chain from foot A, R_i the farthest any box point beyond joint i can
    /// be from its axis (the distal skeleton's length plus ρ, with each
    /// leg at the longer of its two lengths) and 1 for ψA, ψB. The edge's
    /// motion of each point is the integral of its speed, at most
    /// Σ |q̇_i|·R_i.
    pub(crate) fn sweep_bound(&self, a: &Posture, b: &Posture) -> f64 {
        let d = self.differences(a, b);
        let (ang, psi) = (self.bound.angle, self.bound.psi);
        let psi_a = a.psi_a.max(b.psi_a).abs();
        let psi_b = a.psi_b.max(b.psi_b).abs();
        let (t, rho) = (self.t, self.rho);
        let foot_b = rho;
        let leg_b = psi_b + rho;
        let hip_on = t + leg_b;
        (d[0].abs() * (psi_a + hip_on)
            + d[1].abs() * hip_on
            + d[3].abs() * hip_on
            + d[7].abs() * leg_b
            + d[5].abs() * leg_b
            + d[4].abs() * foot_b)
            * ang
            + (d[2].abs() + d[6].abs()) * psi
    }

    /// The robot.
    pub fn robot(&self) -> &'a Robot {
        self.robot
    }

    /// The structure.
    pub(crate) fn structure(&self) -> &'a Structure {
        self.structure
    }

    /// The eight scaled differences b − a (steps): φ1A, φ2A, ψA, θA, φ1B,
    /// φ2B, ψB, θB.
    fn differences(&self, a: &Posture, b: &Posture) -> [f64; 8] {
        let phi = |x: f64, y: f64| {
            let d = y - x;
            if self.periodic_phi { wrap(d) } else { d }
        };
        let (ang, psi) = (1.0 / self.bound.angle, 1.0 / self.bound.psi);
        [
            phi(a.phi1_a, b.phi1_a) * ang,
            phi(a.phi2_a, b.phi2_a) * ang,
            (b.psi_a - a.psi_a) * psi,
            wrap(b.theta_a - a.theta_a) * ang,
            phi(a.phi1_b, b.phi1_b) * ang,
            phi(a.phi2_b, b.phi2_b) * ang,
            (b.psi_b - a.psi_b) * psi,
            wrap(b.theta_b - a.theta_b) * ang,
        ]
    }

    /// One leg drawn as [`StanceSpace`] says: (φ1, φ2, ψ).
    fn leg(&self, rng: &mut SmallRng) -> (f64, f64, f64) {
        let m = self.phi_max;
        let mut last = (0.0, 0.0);
        for _ in 0..LEG_DRAWS {
            let (phi1, phi2) = (rng.random_range(-m..=m), rng.random_range(-m..=m));
            let range = leg_psi_interval(self.robot, phi1, phi2);
            if !range.is_empty() {
                return (phi1, phi2, range.draw(rng));
            }
            last = (phi1, phi2);
        }
        (last.0, last.1, self.psi_fallback)
    }
}

impl Space for StanceSpace<'_> {
    type Config = Posture;

    fn sample(&self, rng: &mut SmallRng) -> Posture {
        let (phi1_a, phi2_a, psi_a) = self.leg(rng);
        let theta_a = wrap_angle(rng.random_range(-PI..=PI));
        let (phi1_b, phi2_b, psi_b) = self.leg(rng);
        let theta_b = wrap_angle(rng.random_range(-PI..=PI));
        Posture {
            phi1_a,
            phi2_a,
            psi_a,
            theta_a,
            phi1_b,
            phi2_b,
            psi_b,
            theta_b,
        }
    }

    fn distance(&self, a: &Posture, b: &Posture) -> f64 {
        self.differences(a, b)
            .iter()
            .fold(0.0, |m, d| m.max(d.abs()))
    }

    fn interpolate(&self, a: &Posture, b: &Posture, f: f64) -> Posture {
        let d = self.differences(a, b);
        let (ang, psi) = (self.bound.angle * f, self.bound.psi * f);
        let phi = |x: f64, dx: f64| {
            let y = x + dx * ang;
            if self.periodic_phi { wrap(y) } else { y }
        };
        Posture {
            phi1_a: phi(a.phi1_a, d[0]),
            phi2_a: phi(a.phi2_a, d[1]),
            psi_a: a.psi_a + d[2] * psi,
            theta_a: wrap(a.theta_a + d[3] * ang),
            phi1_b: phi(a.phi1_b, d[4]),
            phi2_b: phi(a.phi2_b, d[5]),
            psi_b: a.psi_b + d[6] * psi,
            theta_b: wrap(a.theta_b + d[7] * ang),
        }
    }

    fn is_valid(&self, q: &Posture) -> bool {
        posture_is_feasible(self.robot, self.structure, q)
    }

    fn pieces(&self, a: &Posture, b: &Posture, resolution: f64) -> usize {
        let joints = edge_pieces(self.distance(a, b), resolution);
        match self.sweep {
            Some(sweep) => joints.max(edge_pieces(self.sweep_bound(a, b), sweep)),
            None => joints,
        }
    }

    fn cost(&self, a: &Posture, b: &Posture) -> f64 {
        self.differences(a, b)
            .iter()
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt()
    }
}
