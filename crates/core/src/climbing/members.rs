//! Structures as engineers write them: `[[node]]` points and `[[member]]`
//! bars between two nodes with a cross-section (`sections.rs`), each
//! turned into the boxes the rest of the model knows (`Beam`s).
//!
//! A member's frame: x from its `from` node to its `to` node; y, the
//! section's depth axis, is the file's `up` (default [0, 1, 0]) made
//! perpendicular to x — [1, 0, 0] instead for a member parallel to `up`
//! ([0, 1, 0] if `up` is itself [1, 0, 0]) — then turned by `roll_deg`
//! about x; z = x × y. A box member is one box named as the member; an
//! I/H member is three, `NAME/top flange` (at +y), `NAME/bottom flange`
//! and `NAME/web`. Each box runs the member's whole length, node to node
//! (members meeting at a node overlap there; a foothold whose foot box
//! is inside another member is not kept).

use std::collections::{BTreeMap, HashMap};

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;

use super::sections::Section;
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::structure::Beam;
use crate::structure::coordinate;

/// A `[[node]]`: a named point of the world frame (cm).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NodeFile {
    name: String,
    at: [f64; 3],
}

/// A `[[member]]`: a bar from node `from` to node `to`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MemberFile {
    pub(super) name: String,
    from: String,
    to: String,
    section: toml::Value,
    #[serde(default)]
    roll_deg: f64,
    #[serde(default = "yes")]
    collide: bool,
}

fn yes() -> bool {
    true
}

/// The members' part of a structure file.
pub(super) struct Frame<'a> {
    /// `up` (top level), if given.
    pub(super) up: Option<[f64; 3]>,
    /// `[[node]]`.
    pub(super) nodes: &'a [NodeFile],
    /// `[[member]]`.
    pub(super) members: &'a [MemberFile],
    /// `[sections]`: named sections of the file.
    pub(super) sections: &'a BTreeMap<String, toml::Value>,
}

/// A section written inline (`{ shape = "I", depth, width, flange, web }`
/// or `{ shape = "box", width, depth }`, cm) or by name (the file's
/// `[sections]`, then the standard table); errors name `key`.
fn section_of(
    value: &toml::Value,
    named: &BTreeMap<String, toml::Value>,
    key: &str,
) -> Result<Section> {
    let section = match value {
        toml::Value::String(name) => match named.get(name) {
            Some(v @ toml::Value::Table(_)) => section_of(v, &BTreeMap::new(), &format!("sections.{name}"))?,
            Some(_) => {
                return Err(Error::invalid(
                    format!("sections.{name}"),
                    "a section is a table { shape, ... }",
                ));
            }
            None => Section::rolled(name).ok_or_else(|| {
                let mine: Vec<&str> = named.keys().map(String::as_str).collect();
                Error::invalid(
                    key,
                    format!(
                        "no section named `{name}`: the file's [sections] ({}) or a standard one ({})",
                        if mine.is_empty() { "none".to_string() } else { mine.join(", ") },
                        Section::rolled_names().collect::<Vec<_>>().join(", ")
                    ),
                )
            })?,
        },
        toml::Value::Table(t) => inline_section(t, key)?,
        _ => {
            return Err(Error::invalid(
                key,
                "a section's name (e.g. \"HEA 200\") or a table { shape = \"I\" | \"H\" | \"box\", ... }",
            ));
        }
    };
    section.validate(key)?;
    Ok(section)
}

/// An inline section table; errors name `key` and its fields.
fn inline_section(t: &toml::Table, key: &str) -> Result<Section> {
    let number = |name: &str| -> Result<f64> {
        match t.get(name) {
            Some(toml::Value::Float(v)) => Ok(*v),
            Some(toml::Value::Integer(v)) => Ok(*v as f64),
            Some(_) => Err(Error::invalid(format!("{key}.{name}"), "not a number (cm)")),
            None => Err(Error::invalid(format!("{key}.{name}"), "missing (cm)")),
        }
    };
    let shape = match t.get("shape") {
        Some(toml::Value::String(s)) => s.as_str(),
        _ => {
            return Err(Error::invalid(
                format!("{key}.shape"),
                "missing: \"I\", \"H\" or \"box\"",
            ));
        }
    };
    let allowed: &[&str] = match shape {
        "box" => &["shape", "width", "depth"],
        "I" | "H" => &["shape", "depth", "width", "flange", "web"],
        other => {
            return Err(Error::invalid(
                format!("{key}.shape"),
                format!("`{other}`: \"I\", \"H\" or \"box\""),
            ));
        }
    };
    if let Some(extra) = t.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(Error::invalid(
            format!("{key}.{extra}"),
            format!(
                "unknown key for a `{shape}` section (keys: {})",
                allowed.join(", ")
            ),
        ));
    }
    Ok(match shape {
        "box" => Section::Box {
            width: number("width")?,
            depth: number("depth")?,
        },
        _ => Section::I {
            depth: number("depth")?,
            width: number("width")?,
            flange: number("flange")?,
            web: number("web")?,
        },
    })
}

/// The unit vector of `up` (finite, not zero); errors name `up`.
fn up_of(up: Option<[f64; 3]>) -> Result<Vector3<f64>> {
    let up = Vector3::from(up.unwrap_or([0.0, 1.0, 0.0]));
    if !up.iter().all(|v| v.is_finite()) || up.norm() < 1e-9 {
        return Err(Error::invalid(
            "up",
            "a finite, non-zero direction [x, y, z]",
        ));
    }
    Ok(up.normalize())
}

/// The member frame's axes (columns x, y, z) for a member along the unit
/// vector `x`, rolled by `roll` (rad) about it.
fn member_axes(x: &Vector3<f64>, up: &Vector3<f64>, roll: f64) -> Matrix3<f64> {
    let across = |d: Vector3<f64>| d - x * x.dot(&d);
    let mut y = across(*up);
    for fallback in [Vector3::x(), Vector3::y()] {
        if y.norm() > 1e-6 {
            break;
        }
        y = across(fallback);
    }
    let y = y.normalize();
    let z = x.cross(&y);
    let (s, c) = roll.sin_cos();
    let (y, z) = (y * c + z * s, z * c - y * s);
    Matrix3::from_columns(&[*x, y, z])
}

/// The boxes of the members of `frame`, in file order, checked: nodes and
/// members named once, members between two distinct known nodes, known
/// sections with room for `robot`'s sole. Errors name the key.
pub(super) fn member_beams(frame: &Frame, robot: &Robot) -> Result<Vec<Beam>> {
    let up = up_of(frame.up)?;
    let mut nodes: HashMap<&str, Vector3<f64>> = HashMap::new();
    for (i, n) in frame.nodes.iter().enumerate() {
        for v in n.at {
            coordinate(&format!("node[{i}].at"), v)?;
        }
        if nodes.insert(n.name.as_str(), Vector3::from(n.at)).is_some() {
            return Err(Error::invalid(
                format!("node[{i}].name"),
                format!("`{}` names another node too: names must be unique", n.name),
            ));
        }
    }
    let sole = robot.geometry.p.min(robot.collision.foot_depth);
    let mut out = Vec::new();
    for (i, m) in frame.members.iter().enumerate() {
        let end = |name: &str, field: &str| {
            nodes.get(name).copied().ok_or_else(|| {
                Error::invalid(
                    format!("member[{i}].{field}"),
                    format!("no node named `{name}`"),
                )
            })
        };
        let (a, b) = (end(&m.from, "from")?, end(&m.to, "to")?);
        let length = (b - a).norm();
        if length < 1e-6 {
            return Err(Error::invalid(
                format!("member[{i}].to"),
                format!("`{}` joins `{}` to itself (zero length)", m.name, m.from),
            ));
        }
        let key = format!("member[{i}].section");
        let section = section_of(&m.section, frame.sections, &key)?;
        if section.widest_face() < sole {
            return Err(Error::invalid(
                key,
                format!(
                    "`{}`: its widest face, {} cm, is narrower than the robot's sole ({sole} cm): no foot can stand on it",
                    m.name,
                    section.widest_face()
                ),
            ));
        }
        if !m.roll_deg.is_finite() {
            return Err(Error::invalid(
                format!("member[{i}].roll_deg"),
                "not finite",
            ));
        }
        let axes = member_axes(&((b - a) / length), &up, m.roll_deg.to_radians());
        let rotation = Rotation3::from_matrix_unchecked(axes);
        let middle = 0.5 * (a + b);
        for (suffix, y, sy, sz) in section.parts() {
            let name = if suffix.is_empty() {
                m.name.clone()
            } else {
                format!("{}/{suffix}", m.name)
            };
            out.push(Beam {
                name,
                centre: middle + axes.column(1) * y,
                size: Vector3::new(length, sy, sz),
                rotation,
                collide: m.collide,
                support: false,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_member_frame_is_right_handed_with_depth_towards_up() {
        let up = Vector3::y();
        for x in [
            Vector3::x(),
            Vector3::z(),
            Vector3::new(1.0, 1.0, 0.0).normalize(),
        ] {
            let m = member_axes(&x, &up, 0.0);
            assert!((m.determinant() - 1.0).abs() < 1e-12);
            assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-12);
            assert!(m.column(1).dot(&up) > 0.0, "depth points up");
        }
        // A vertical member: depth along x.
        let m = member_axes(&Vector3::y(), &up, 0.0);
        assert!((m.column(1) - Vector3::x()).norm() < 1e-12);
        // Rolled 90°: depth along the old z.
        let m0 = member_axes(&Vector3::x(), &up, 0.0);
        let m90 = member_axes(&Vector3::x(), &up, std::f64::consts::FRAC_PI_2);
        assert!((m90.column(1) - m0.column(2)).norm() < 1e-12);
    }
}
