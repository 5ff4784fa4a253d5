//! Robot description: the design parameters of the paper plus our
//! reconstruction choices, read from TOML and validated.
//!
//! All lengths are in cm. Angles are degrees in the file and radians in the
//! accessors (see [`Robot::phi_max`]).

use serde::Deserialize;

use crate::error::{Error, Result};

/// The robot of the paper (Peidró et al., ICINCO 2016), embedded in the binary.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../../assets/robot/icinco2016.toml");

/// Geometric design parameters of the paper (cm).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Width of the central body of a leg; its actuator anchors sit at ±b/2 (cm).
    pub b: f64,
    /// Length of the central body of a leg (cm).
    pub h: f64,
    /// Width of the feet and of the hip-end platform; anchors at ±p/2 (cm).
    pub p: f64,
    /// Separation of the two hip axes, i.e. length of the hip link (cm).
    pub t: f64,
}

/// Limits of the eight linear actuators: their lengths (cm) and, for
/// statics and timing under gravity, their force, speed and acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Actuators {
    /// Minimum actuator length p0 (cm).
    pub p0: f64,
    /// Stroke Δp: every actuator length lies in [p0, p0 + Δp] (cm).
    pub stroke: f64,
    /// The largest axial force an actuator holds, pushing or pulling (N);
    /// required with gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_force_n: Option<f64>,
    /// The largest rate of change of an actuator's length (mm/s);
    /// required with gravity (the time law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed_mm_s: Option<f64>,
    /// The largest rate of change of that rate (mm/s²); required with
    /// gravity (the time law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_accel_mm_s2: Option<f64>,
}

/// Limits of the passive revolute joints (our reconstruction).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// |φij| ≤ φ_max for the four passive revolutes φ1A, φ2A, φ1B, φ2B (degrees).
    pub phi_max_deg: f64,
}

/// Sizes of the collision cuboids (our reconstruction, cm).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSizes {
    /// Foot box height, along the foot normal y (cm).
    pub foot_height: f64,
    /// Foot box depth, along z of the foot frame (cm).
    pub foot_depth: f64,
    /// Leg box width, along x of the body frame (cm); its own parameter, not `b`.
    pub body_width: f64,
    /// Leg box depth, along z of the body frame (cm).
    pub body_depth: f64,
    /// Hip box height, along hip axis A (y of the hip frame {H}) (cm);
    /// default 4.
    #[serde(default = "default_hip_size")]
    pub hip_height: f64,
    /// Hip box depth, along z of the hip frame {H} (cm); default 4.
    #[serde(default = "default_hip_size")]
    pub hip_depth: f64,
}

mod gravity_keys;

pub use gravity_keys::{HipMotors, Magnet, Masses, StaticsFile};

/// The hip box's default height and depth (cm): as wide as the bodies.
fn default_hip_size() -> f64 {
    4.0
}

/// A complete, validated robot description.
///
/// Construct it with [`Robot::from_toml_str`], [`Robot::from_file`] or
/// [`Robot::default`] (the paper's design); the constructors validate every
/// field, so the kinematics can rely on the invariants of `docs/model.md`
/// (positive lengths, `p0 ≥ (b + p)/2`, `0 < φ_max ≤ 180°`).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Free-form name shown in summaries.
    #[serde(default)]
    pub name: String,
    /// Geometric design parameters.
    pub geometry: Geometry,
    /// Actuator limits.
    pub actuators: Actuators,
    /// Passive-joint limits.
    pub limits: Limits,
    /// Collision cuboid sizes.
    pub collision: CollisionSizes,
    /// The bodies' masses (statics under gravity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Masses>,
    /// The feet's magnets (statics under gravity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnet: Option<Magnet>,
    /// The two hip motors (statics and timing under gravity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hip: Option<HipMotors>,
    /// The required load factor (statics under gravity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statics: Option<StaticsFile>,
}

impl Default for Robot {
    /// The paper's robot (b = p = 4, h = 16, t = 15.6, p0 = 19, Δp = 7.5 cm).
    fn default() -> Self {
        Robot::from_toml_str(DEFAULT_ROBOT_TOML, "<embedded icinco2016.toml>")
            .expect("the embedded robot description is valid")
    }
}

impl Robot {
    /// Parses and validates a robot description; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let robot: Robot = toml::from_str(text).map_err(|source| Error::Toml {
            origin: origin.to_string(),
            source,
        })?;
        robot.validate()?;
        Ok(robot)
    }

    /// Reads, parses and validates a robot description file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Robot::from_toml_str(&text, &path.display().to_string())
    }

    /// Checks the invariants of `docs/model.md`; the error names the first bad field.
    pub(crate) fn validate(&self) -> Result<()> {
        let g = &self.geometry;
        let c = &self.collision;
        let lengths = [
            ("geometry.b", g.b),
            ("geometry.h", g.h),
            ("geometry.p", g.p),
            ("geometry.t", g.t),
            ("actuators.p0", self.actuators.p0),
            ("actuators.stroke", self.actuators.stroke),
            ("collision.foot_height", c.foot_height),
            ("collision.foot_depth", c.foot_depth),
            ("collision.body_width", c.body_width),
            ("collision.body_depth", c.body_depth),
            ("collision.hip_height", c.hip_height),
            ("collision.hip_depth", c.hip_depth),
        ];
        for (field, value) in lengths {
            if !value.is_finite() {
                return Err(Error::invalid(
                    field,
                    format!("{value} is not a finite number"),
                ));
            }
            if value <= 0.0 {
                return Err(Error::invalid(field, format!("{value} cm must be > 0")));
            }
        }
        gravity_keys::validate_present(self)?;
        let phi_max = self.limits.phi_max_deg;
        if !phi_max.is_finite() || phi_max <= 0.0 || phi_max > 180.0 {
            return Err(Error::invalid(
                "limits.phi_max_deg",
                format!("{phi_max}° must lie in (0°, 180°]"),
            ));
        }
        let min_p0 = (g.b + g.p) / 2.0;
        if self.actuators.p0 < min_p0 {
            return Err(Error::invalid(
                "actuators.p0",
                format!(
                    "{} cm must be ≥ (b + p)/2 = {min_p0} cm (shorter actuators could fold past the anchors)",
                    self.actuators.p0
                ),
            ));
        }
        Ok(())
    }

    /// φ_max in radians.
    pub fn phi_max(&self) -> f64 {
        self.limits.phi_max_deg.to_radians()
    }

    /// Shortest actuator length L0 = p0 (cm).
    pub fn l_min(&self) -> f64 {
        self.actuators.p0
    }

    /// Longest actuator length L1 = p0 + Δp (cm).
    pub fn l_max(&self) -> f64 {
        self.actuators.p0 + self.actuators.stroke
    }

    /// The statics keys (`docs/model.md`, "Statics under gravity") and
    /// their values where the file gives them, in the file's order.
    pub(crate) fn gravity_keys(&self) -> [(&'static str, Option<f64>); 12] {
        gravity_keys::keys(self)
    }
}
