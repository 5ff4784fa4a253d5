//! A leg: two parallel mechanisms in series, R(φ1)–P–P–R(φ2), with the
//! internal motion (sliding of the central body) eliminated exactly
//! (`docs/model.md`, "Exact elimination of the internal motion").
//!
//! Lengths in cm, angles in radians.

use crate::interval::Interval;
use crate::mechanism::{actuator_lengths, psi_interval, psi_lower_sc, psi_upper_sc};
use crate::robot::Robot;

/// Which leg: A stands on the fixed foot, B carries the moving foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leg {
    /// The leg of foot A, which holds on to the structure.
    A,
    /// The leg of foot B, the foot whose workspace is computed.
    B,
}

impl std::fmt::Display for Leg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Leg::A => "A",
            Leg::B => "B",
        })
    }
}

/// Intermediate coordinates of one leg j ∈ {A, B}: the passive revolutes
/// φ1j, φ2j (rad) and the pivot-to-pivot length ψj = ψ1j + h + ψ2j (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegCoords {
    /// φ1j: revolute at the foot pivot, from foot y axis to body axis (rad).
    pub phi1: f64,
    /// φ2j: revolute at the hip pivot, from body axis to the hip-end platform (rad).
    pub phi2: f64,
    /// ψj: distance from the foot pivot to the hip pivot along the body (cm).
    pub psi: f64,
}

/// Joint coordinates of one leg: the four actuator lengths (cm), with the
/// body at the middle of its feasible sliding range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegJoints {
    /// u1j: −x actuator of the foot-side mechanism (cm).
    pub u1: f64,
    /// v1j: +x actuator of the foot-side mechanism (cm).
    pub v1: f64,
    /// u2j: −x actuator of the hip-side mechanism (cm).
    pub u2: f64,
    /// v2j: +x actuator of the hip-side mechanism (cm).
    pub v2: f64,
    /// ψ1j chosen: foot pivot to lower end of the body (cm).
    pub psi1: f64,
    /// ψ2j = ψj − h − ψ1j: upper end of the body to hip pivot (cm).
    pub psi2: f64,
}

/// Which limit a leg violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LegLimit {
    /// |φ1j| > φ_max.
    #[error("|phi1| exceeds phi_max")]
    Phi1,
    /// |φ2j| > φ_max.
    #[error("|phi2| exceeds phi_max")]
    Phi2,
    /// No ψ1j puts all four actuators within [p0, p0 + Δp]: the leg is too short.
    #[error("psi is too short for the actuator limits")]
    TooShort,
    /// Same, the leg is too long.
    #[error("psi is too long for the actuator limits")]
    TooLong,
    /// The actuator intervals of a mechanism are empty at this angle.
    #[error("no actuator lengths within limits at this angle")]
    Mechanism,
}

/// A leg outside its limits: which leg and which limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("leg {leg}: {limit}")]
pub struct LimitViolation {
    /// The leg.
    pub leg: Leg,
    /// The first limit it violates.
    pub limit: LegLimit,
}

/// The interval of leg lengths ψj (cm) that the actuator limits allow at
/// angles (φ1, φ2): h + I(φ1) ⊕ I(φ2). Empty when either angle exceeds φ_max.
pub(crate) fn leg_psi_interval(robot: &Robot, phi1: f64, phi2: f64) -> Interval {
    length_interval(
        robot,
        &psi_interval(robot, phi1),
        &psi_interval(robot, phi2),
    )
}

/// h + I1 ⊕ I2 (cm): the leg lengths that mechanisms with prismatic
/// intervals `i1` and `i2` allow (the Minkowski rule).
pub(crate) fn length_interval(robot: &Robot, i1: &Interval, i2: &Interval) -> Interval {
    i1.minkowski_sum(i2).shifted(robot.geometry.h)
}

/// The upper end of [`leg_psi_interval`] from the sines and cosines of φ1,
/// φ2 (without the φ_max test): h + I_hi(φ1) + I_hi(φ2) (cm).
#[inline]
pub(crate) fn length_upper_sc(robot: &Robot, sc1: [f64; 2], sc2: [f64; 2]) -> f64 {
    psi_upper_sc(robot, sc1[0], sc1[1]) + psi_upper_sc(robot, sc2[0], sc2[1]) + robot.geometry.h
}

/// The lower end of [`leg_psi_interval`] from the sines and cosines of φ1,
/// φ2 (without the φ_max test): h + I_lo(φ1) + I_lo(φ2) (cm).
#[inline]
pub(crate) fn length_lower_sc(robot: &Robot, sc1: [f64; 2], sc2: [f64; 2]) -> f64 {
    psi_lower_sc(robot, sc1[0], sc1[1]) + psi_lower_sc(robot, sc2[0], sc2[1]) + robot.geometry.h
}

/// The feasible sliding positions ψ1j (cm) of a leg of length `psi` whose
/// mechanisms allow `i1` and `i2`: I(φ1) ∩ (ψ − h − I(φ2)).
pub(crate) fn psi1_within(robot: &Robot, i1: &Interval, i2: &Interval, psi: f64) -> Interval {
    let rest = psi - robot.geometry.h;
    i1.intersect(&Interval::new(rest - i2.hi, rest - i2.lo))
}

impl LegCoords {
    /// Checks the leg against the passive-joint and actuator limits (exact
    /// Minkowski-sum rule); `Err` says which limit fails first.
    pub(crate) fn check_limits(&self, robot: &Robot) -> Result<(), LegLimit> {
        let phi_max = robot.phi_max();
        if self.phi1.abs() > phi_max {
            return Err(LegLimit::Phi1);
        }
        if self.phi2.abs() > phi_max {
            return Err(LegLimit::Phi2);
        }
        let range = leg_psi_interval(robot, self.phi1, self.phi2);
        if range.is_empty() {
            Err(LegLimit::Mechanism)
        } else if self.psi < range.lo {
            Err(LegLimit::TooShort)
        } else if self.psi > range.hi {
            Err(LegLimit::TooLong)
        } else {
            Ok(())
        }
    }

    /// True when [`LegCoords::check_limits`] passes.
    pub(crate) fn is_feasible(&self, robot: &Robot) -> bool {
        self.check_limits(robot).is_ok()
    }

    /// The feasible sliding positions ψ1j (cm): I(φ1) ∩ (ψ − h − I(φ2)).
    pub(crate) fn psi1_interval(&self, robot: &Robot) -> Interval {
        let i1 = psi_interval(robot, self.phi1);
        let i2 = psi_interval(robot, self.phi2);
        psi1_within(robot, &i1, &i2, self.psi)
    }

    /// Joint coordinates with ψ1j at the middle of its feasible interval, or
    /// `None` when the leg is infeasible.
    pub fn joints(&self, robot: &Robot) -> Option<LegJoints> {
        self.check_limits(robot).ok()?;
        let psi1 = self.psi1_interval(robot).mid();
        Some(self.joints_at(robot, psi1))
    }

    /// Actuator lengths for a given sliding position ψ1j (cm), feasible or not.
    pub(crate) fn joints_at(&self, robot: &Robot, psi1: f64) -> LegJoints {
        let psi2 = self.psi - robot.geometry.h - psi1;
        let (u1, v1) = actuator_lengths(robot, self.phi1, psi1);
        let (u2, v2) = actuator_lengths(robot, self.phi2, psi2);
        LegJoints {
            u1,
            v1,
            u2,
            v2,
            psi1,
            psi2,
        }
    }

    /// A sliding position for drawing: the middle of the feasible interval
    /// when there is one, else the middle of the body's travel (cm).
    pub(crate) fn display_psi1(&self, robot: &Robot) -> f64 {
        let feasible = self.psi1_interval(robot);
        if !feasible.is_empty() && self.is_feasible(robot) {
            feasible.mid()
        } else {
            (0.5 * (self.psi - robot.geometry.h)).max(0.0)
        }
    }
}
