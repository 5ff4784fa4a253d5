//! The IK's cases and branches (`docs/model.md`, "Inverse kinematics"): an
//! orientation ᴬR_B is in case 1 (the legs' planes of motion cross: four
//! branches (σ1, σ2)) or case 2 (they are parallel: two branches σ2).

use nalgebra::Matrix3;

use super::{Posture, planes_parallel};
use crate::error::{Error, Result};

/// The case of the inverse kinematics at an orientation ᴬR_B of foot B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Case {
    /// Case 1: the legs' planes of motion are not parallel
    /// (S = hypot(r31, r32) > 1e-12). Four branches (σ1, σ2); the decision
    /// variables are (φ1B, ψB) and R fixes αB.
    One,
    /// Case 2: the planes are parallel (z_A ∥ z_B). Two branches σ2; the
    /// decision variables are (φ1B, αB, ψB).
    Two,
}

impl Case {
    /// The case of orientation ᴬR_B (`rotation`, a rotation matrix).
    pub(crate) fn of_rotation(rotation: &Matrix3<f64>) -> Case {
        if planes_parallel(rotation) {
            Case::Two
        } else {
            Case::One
        }
    }

    /// 1 or 2, as files write it.
    pub(crate) fn number(self) -> u8 {
        match self {
            Case::One => 1,
            Case::Two => 2,
        }
    }
}

/// An IK branch: (σ1, σ2) in case 1, σ2 alone in case 2 (where σ1 does not
/// exist).
///
/// Constructed only as one of [`Branch::CASE1`] / [`Branch::CASE2`], by
/// [`Branch::of_posture`], or validated by [`Branch::from_signs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Branch {
    /// σ1, 0 in case 2 (private: [`Branch::sigma1`] is an `Option`).
    sigma1: i8,
    sigma2: i8,
}

impl Branch {
    /// The four branches of case 1 in the order of `docs/model.md`:
    /// (1,1), (1,−1), (−1,1), (−1,−1).
    pub const CASE1: [Branch; 4] = [
        Branch::raw(1, 1),
        Branch::raw(1, -1),
        Branch::raw(-1, 1),
        Branch::raw(-1, -1),
    ];
    /// The two branches of case 2: σ2 = +1, then −1.
    pub const CASE2: [Branch; 2] = [Branch::raw(0, 1), Branch::raw(0, -1)];

    const fn raw(sigma1: i8, sigma2: i8) -> Self {
        Branch { sigma1, sigma2 }
    }

    /// The branches of a case, in the order of `docs/model.md`: four in
    /// case 1, two in case 2.
    pub fn all(case: Case) -> &'static [Branch] {
        match case {
            Case::One => &Branch::CASE1,
            Case::Two => &Branch::CASE2,
        }
    }

    /// The branch given by its signs, validated for the case: σ2 must be 1
    /// or −1; in case 1 σ1 too (it is required); in case 2 (where σ1 does
    /// not exist) a given σ1 is ignored. `prefix` is put before
    /// `sigma1`/`sigma2` in the error's field name (e.g. `"trajectory."`).
    pub fn from_signs(
        sigma1: Option<i64>,
        sigma2: i64,
        case: Case,
        prefix: &str,
    ) -> Result<Branch> {
        let sign = |v: i64, name: &str| match v {
            1 => Ok(1),
            -1 => Ok(-1),
            _ => Err(Error::invalid(
                format!("{prefix}{name}"),
                format!("{v} must be 1 or -1"),
            )),
        };
        let sigma2 = sign(sigma2, "sigma2")?;
        if case == Case::Two {
            return Ok(Branch::raw(0, sigma2));
        }
        match sigma1 {
            Some(v) => Ok(Branch::raw(sign(v, "sigma1")?, sigma2)),
            None => Err(Error::invalid(
                format!("{prefix}sigma1"),
                "required: the legs' planes are not parallel (case 1, four branches)",
            )),
        }
    }

    /// σ1 = sign sin(θA − θB) ∈ {−1, 1} in case 1; `None` in case 2.
    pub fn sigma1(&self) -> Option<i8> {
        (self.sigma1 != 0).then_some(self.sigma1)
    }

    /// σ1 as files write it: 0 in case 2.
    pub fn sigma1_or_zero(&self) -> i8 {
        self.sigma1
    }

    /// σ2 = sign cos θA ∈ {−1, 1}.
    pub fn sigma2(&self) -> i8 {
        self.sigma2
    }

    /// The branch with the same σ1 (and case) and σ2 of the sign of
    /// `sigma2` (+1 for 0): the other sheet of a hip flip, where cos θA
    /// changes sign.
    pub(crate) fn with_sigma2(&self, sigma2: i8) -> Branch {
        Branch::raw(self.sigma1, if sigma2 < 0 { -1 } else { 1 })
    }

    /// The branch a posture lies on in `case`: σ1 = sign sin Δ (case 1),
    /// σ2 = sign cos θA (+1 on a tie).
    pub fn of_posture(posture: &Posture, case: Case) -> Branch {
        let sign = |x: f64| if x < 0.0 { -1 } else { 1 };
        let sigma1 = match case {
            Case::Two => 0,
            Case::One => sign((posture.theta_a - posture.theta_b).sin()),
        };
        Branch::raw(sigma1, sign(posture.theta_a.cos()))
    }

    /// Short label such as `sigma1=+1 sigma2=-1` or `sigma2=+1`.
    pub fn label(&self) -> String {
        let s = |x: i8| if x > 0 { "+1" } else { "-1" };
        match self.sigma1() {
            None => format!("sigma2={}", s(self.sigma2)),
            Some(s1) => format!("sigma1={} sigma2={}", s(s1), s(self.sigma2)),
        }
    }

    /// Entity-path segment, e.g. `sigma2_pos` or `sigma1_neg_sigma2_pos`.
    pub fn path(&self) -> String {
        let s = |x: i8| if x > 0 { "pos" } else { "neg" };
        match self.sigma1() {
            None => format!("sigma2_{}", s(self.sigma2)),
            Some(s1) => format!("sigma1_{}_sigma2_{}", s(s1), s(self.sigma2)),
        }
    }
}
