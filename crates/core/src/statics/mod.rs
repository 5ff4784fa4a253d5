//! Statics under gravity (`docs/model.md`, "Statics under gravity"): the
//! robot hangs on the magnet of its supporting foot A while foot B is in
//! the air. A posture holds when, with gravity scaled by its load factor,
//! the magnet neither separates, tips nor slips and no actuator or hip
//! motor exceeds its force or torque; it is statically feasible when that
//! load factor k* is at least the robot's `statics.safety_factor`.
//!
//! Everything here is in the supporting foot's frame {A}, in SI units
//! (m, kg, N, N·m); postures come in the crate's units (cm, rad).

mod bodies;
pub mod params;
mod virtual_work;

use nalgebra::Vector3;

pub use bodies::Chain;
pub use params::{M_PER_CM, StaticsParams};
#[cfg(test)]
pub(crate) use virtual_work::mechanism_jacobian;
pub use virtual_work::{GeneralizedForces, Mechanisms, SINGULAR_DET_M, actuator_forces};

use crate::error::{Error, Result};
use crate::kinematics::Posture;
use crate::robot::Robot;

/// The largest |g| accepted (m/s²): a hundred times the Earth's.
pub const MAX_GRAVITY_M_S2: f64 = 1000.0;

/// The terms of the load factor, in the model's labels (leg a = the
/// supporting foot's leg), in the order of [`LoadFactor::terms`].
pub const TERM_NAMES: [&str; 14] = [
    "off", "tip_x", "tip_z", "slip", "u1_a", "v1_a", "u2_a", "v2_a", "u1_b", "v1_b", "u2_b",
    "v2_b", "hip_a", "hip_b",
];

/// Gravity read from a file or an option: `None` for none (absent or
/// `[0, 0, 0]`), else the vector (m/s²), finite and at most
/// [`MAX_GRAVITY_M_S2`] long; the error names `field`.
pub fn gravity(field: &str, g: [f64; 3]) -> Result<Option<Vector3<f64>>> {
    let v = Vector3::from(g);
    if !g.iter().all(|x| x.is_finite()) {
        return Err(Error::invalid(
            field,
            format!("{g:?}: every component must be finite"),
        ));
    }
    if v.norm() > MAX_GRAVITY_M_S2 {
        return Err(Error::invalid(
            field,
            format!("|g| = {} m/s² exceeds {MAX_GRAVITY_M_S2} m/s²", v.norm()),
        ));
    }
    Ok((v != Vector3::zeros()).then_some(v))
}

/// Gravity as seen from a supporting foot, with the robot's statics
/// parameters: what the fifth constraint of a posture needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// g in the supporting foot's frame {A} (m/s²).
    pub gravity: Vector3<f64>,
    /// The robot's masses, magnet and motors (SI).
    pub params: StaticsParams,
}

/// The load factor of one posture: the largest k for which gravity scaled
/// by k is held, term by term, and what the motors and magnet carry under
/// gravity itself (k = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadFactor {
    /// Each term's largest k, in the order of [`TERM_NAMES`] (∞ when the
    /// term carries nothing, 0 for a singular mechanism's actuators).
    pub terms: [f64; 14],
    /// The total weight F = Σ m_b g (N, {A}).
    pub force: Vector3<f64>,
    /// The weights' moment M about the sole centre s = (0, −foot_height, 0)
    /// (N·m, {A}).
    pub moment: Vector3<f64>,
    /// The actuator forces f (N, > 0 pushing) in the order of the terms
    /// `u1_a` … `v2_b`; NaN for a singular mechanism.
    pub actuator_forces: [f64; 8],
    /// The hip torques τA, τB = ∂V/∂θA, ∂V/∂θB (N·m).
    pub hip_torques: [f64; 2],
}

impl LoadFactor {
    /// k*: the least of the terms.
    pub fn value(&self) -> f64 {
        self.terms.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The index (into [`TERM_NAMES`]) of the binding term: the first
    /// least one.
    pub(crate) fn binding(&self) -> usize {
        let k = self.value();
        self.terms.iter().position(|&t| t == k).unwrap_or(0)
    }

    /// The binding term's name.
    pub fn binding_name(&self) -> &'static str {
        TERM_NAMES[self.binding()]
    }
}

/// r: the mean distance of the points of a rectangle of half-sides `a`,
/// `b` (m) from its centre (m), the lever arm of the sole's friction
/// against torsion.
pub(crate) fn mean_sole_radius(a: f64, b: f64) -> f64 {
    let e = a.hypot(b);
    (e + a * a / (2.0 * b) * ((b + e) / a).ln() + b * b / (2.0 * a) * ((a + e) / b).ln()) / 3.0
}

/// `numerator / denominator`, ∞ where the denominator is ≤ 0 (the term
/// carries nothing).
fn bound(numerator: f64, denominator: f64) -> f64 {
    if denominator > 0.0 {
        numerator / denominator
    } else {
        f64::INFINITY
    }
}

impl Support {
    /// The load factor of posture `q` (cm, rad) of `robot` on this support.
    pub fn load_factor(&self, robot: &Robot, q: &Posture) -> LoadFactor {
        self.load_factor_of(
            robot,
            &Chain::of_posture(robot, q),
            &Mechanisms::of_posture(robot, q),
        )
    }

    /// The load factor of a posture given by its `chain` and `mechanisms`.
    pub(crate) fn load_factor_of(
        &self,
        robot: &Robot,
        chain: &Chain,
        mechanisms: &Mechanisms,
    ) -> LoadFactor {
        let p = &self.params;
        let b = bodies::Bodies::new(robot, p, chain, &self.gravity);
        let sole = Vector3::new(0.0, -robot.collision.foot_height * M_PER_CM, 0.0);
        let all = [0, 1, 2, 3, 4];
        let force = b.weight(&all);
        let moment = b.moment(&sole, &all);
        let (half_p, half_d) = (
            0.5 * robot.geometry.p * M_PER_CM,
            0.5 * robot.collision.foot_depth * M_PER_CM,
        );
        let h = p.holding_force_n;
        let f_n = force.y;
        let f_t = force.x.hypot(force.z);
        let r = mean_sole_radius(half_p, half_d);
        let mut terms = [f64::INFINITY; 14];
        terms[0] = bound(h, f_n);
        terms[1] = bound(h * half_d, moment.x.abs() + f_n * half_d);
        terms[2] = bound(h * half_p, moment.z.abs() + f_n * half_p);
        terms[3] = bound(p.friction * h, f_t + moment.y.abs() / r + p.friction * f_n);
        let generalized = virtual_work::generalized_forces(&b);
        let mut actuator_forces = [f64::NAN; 8];
        let pairs = virtual_work::all_actuator_forces(robot, mechanisms, &generalized);
        for (k, pair) in pairs.iter().enumerate() {
            for side in 0..2 {
                let term = 4 + 2 * k + side;
                match pair {
                    Some(f) => {
                        actuator_forces[2 * k + side] = f[side];
                        terms[term] = bound(p.actuator_force_n, f[side].abs());
                    }
                    None => terms[term] = 0.0,
                }
            }
        }
        let hip_torques = generalized.theta;
        terms[12] = bound(p.hip_torque_nm, hip_torques[0].abs());
        terms[13] = bound(p.hip_torque_nm, hip_torques[1].abs());
        LoadFactor {
            terms,
            force,
            moment,
            actuator_forces,
            hip_torques,
        }
    }

    /// The same gravity seen from foot B, whose orientation in {A} is
    /// `rotation`: the support when foot B holds (postures then in the
    /// swapped labels, `Posture::swapped`).
    pub(crate) fn on_foot_b(&self, rotation: &nalgebra::Matrix3<f64>) -> Support {
        Support {
            gravity: rotation.transpose() * self.gravity,
            ..*self
        }
    }

    /// Whether posture `q` holds with the robot's safety factor: k* ≥ s.
    pub(crate) fn holds(&self, robot: &Robot, q: &Posture) -> bool {
        self.load_factor(robot, q).value() >= self.params.safety_factor
    }

    /// V(q) = −Σ m_b g·c_b (J): the potential the generalized forces
    /// derive from.
    #[cfg(test)]
    pub(crate) fn potential(&self, robot: &Robot, q: &Posture) -> f64 {
        let b = bodies::Bodies::new(
            robot,
            &self.params,
            &Chain::of_posture(robot, q),
            &self.gravity,
        );
        -(0..5).map(|k| b.weights[k].dot(&b.centres[k])).sum::<f64>()
    }
}

#[cfg(test)]
mod tests;
