//! Structure files (`assets/structures/*.toml`): beams in a world frame,
//! with the keys of a scene's `[[beam]]` (name, centre, size, `matrix` or
//! `euler_zyx_deg`, `collide`), and `[climb]`: the start stance
//! (`start.a`, `start.b`, each `{ beam, face, at = [u, v], yaw_deg }`)
//! and the goal — a beam (any foothold on it, either foot: `{ beam }`) or
//! an exact foothold (`{ foot, beam, face, at, yaw_deg }`).

use serde::Deserialize;

use super::face::{Face, Foothold};
use super::members::{Frame, MemberFile, NodeFile, member_beams};
use crate::collision::Obb;
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::scene::BeamFile;
use crate::structure::{Beam, BeamSet, unique_names};

/// Which physical foot: the one labelled A at the start, or B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Foot {
    /// The start's foot A.
    A,
    /// The start's foot B.
    B,
}

impl Foot {
    /// The other foot.
    pub(crate) fn other(self) -> Foot {
        match self {
            Foot::A => Foot::B,
            Foot::B => Foot::A,
        }
    }
}

/// Where the climb should end.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Any foothold on this beam (index), either foot.
    Beam(usize),
    /// This foot on this foothold.
    Foothold(Foot, Foothold),
}

/// A climbing problem: the structure, the start stance and the goal.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbStructure {
    /// Title.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The beams, in the world frame, with their broad phase.
    pub beams: BeamSet,
    /// The start: feet A and B on their footholds.
    pub start: [Foothold; 2],
    /// The goal (a tour's first goal until [`ClimbStructure::tour`] is
    /// planned).
    pub goal: Goal,
    /// A tour (`[climb] goals = [...]`): goals to visit, all of them, in
    /// the order of fewest steps (docs/climbing.md, "Tours"); empty for a
    /// climb to [`ClimbStructure::goal`].
    pub tour: Vec<Goal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StructureFile {
    name: String,
    #[serde(default)]
    description: String,
    /// The members' depth direction (`members.rs`).
    up: Option<[f64; 3]>,
    #[serde(default)]
    beam: Vec<BeamFile>,
    #[serde(default)]
    node: Vec<NodeFile>,
    #[serde(default)]
    member: Vec<MemberFile>,
    #[serde(default)]
    sections: std::collections::BTreeMap<String, toml::Value>,
    /// Gravity in the world frame (m/s²).
    gravity: Option<[f64; 3]>,
    climb: ClimbFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClimbFile {
    start: StartFile,
    goal: Option<GoalFile>,
    goals: Option<Vec<GoalFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    a: FootholdFile,
    b: FootholdFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FootholdFile {
    beam: String,
    face: String,
    at: [f64; 2],
    #[serde(default)]
    yaw_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalFile {
    foot: Option<String>,
    beam: String,
    face: Option<String>,
    at: Option<[f64; 2]>,
    yaw_deg: Option<f64>,
}

/// The index of the beam named `name`; the error names `field`.
fn beam_index(beams: &[Beam], name: &str, field: &str) -> Result<usize> {
    beams.iter().position(|b| b.name == name).ok_or_else(|| {
        // A member of I-section is three parts: name them.
        let prefix = format!("{name}/");
        let parts: Vec<&str> = beams
            .iter()
            .map(|b| b.name.as_str())
            .filter(|n| n.starts_with(&prefix))
            .collect();
        if !parts.is_empty() {
            return Error::invalid(
                field,
                format!(
                    "`{name}` is a member of parts: name one of {}",
                    parts.join(", ")
                ),
            );
        }
        let names: Vec<&str> = beams.iter().map(|b| b.name.as_str()).collect();
        let shown = names.len().min(40);
        let more = if names.len() > shown {
            format!(", … ({} in all)", names.len())
        } else {
            String::new()
        };
        Error::invalid(
            field,
            format!(
                "no beam named `{name}` (the beams: {}{more})",
                names[..shown].join(", ")
            ),
        )
    })
}

/// A checked foothold: the beam exists, the face is one, `at` and the yaw
/// finite, the whole sole on the face, no beam inside the foot's box.
fn foothold(
    robot: &Robot,
    beams: &BeamSet,
    (beam, face, at, yaw_deg): (&str, &str, [f64; 2], f64),
    field: &str,
) -> Result<Foothold> {
    let beam = beam_index(beams, beam, &format!("{field}.beam"))?;
    let face: Face = face
        .parse()
        .map_err(|e: String| Error::invalid(format!("{field}.face"), e))?;
    if at.iter().any(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("{field}.at"), "not finite"));
    }
    if !yaw_deg.is_finite() {
        return Err(Error::invalid(format!("{field}.yaw_deg"), "not finite"));
    }
    let h = Foothold {
        beam,
        face,
        at,
        yaw_deg,
    };
    if !h.sole_on_face(robot, beams) {
        return Err(Error::invalid(
            format!("{field}.at"),
            format!(
                "[{}, {}] cm: the sole is not wholly on {} of `{}`",
                at[0], at[1], face, beams[beam].name
            ),
        ));
    }
    let pose = h.pose(robot, beams);
    let foot = Obb::foot(robot, &pose.translation.vector, pose.rotation.matrix());
    if let Some(&k) = beams.penetrated_by(&foot).first() {
        return Err(Error::invalid(
            field,
            format!("`{}` overlaps the foot's box", beams[k as usize].name),
        ));
    }
    Ok(h)
}

/// The climb's goal and its tour (empty for one goal), from `[climb]`'s
/// `goal` or `goals` (exactly one of them, `goals` not empty).
fn goals_of(robot: &Robot, beams: &BeamSet, c: &ClimbFile) -> Result<(Goal, Vec<Goal>)> {
    match (&c.goal, &c.goals) {
        (Some(g), None) => Ok((goal_of(robot, beams, g, "climb.goal")?, Vec::new())),
        (None, Some(gs)) if !gs.is_empty() => {
            let tour = gs
                .iter()
                .enumerate()
                .map(|(k, g)| goal_of(robot, beams, g, &format!("climb.goals[{k}]")))
                .collect::<Result<Vec<Goal>>>()?;
            Ok((tour[0].clone(), tour))
        }
        (None, Some(_)) => Err(Error::invalid(
            "climb.goals",
            "empty: give one goal or more",
        )),
        (Some(_), Some(_)) => Err(Error::invalid(
            "climb.goals",
            "give either `goal` (one climb) or `goals` (a tour), not both",
        )),
        (None, None) => Err(Error::invalid(
            "climb.goal",
            "missing: `goal = { beam = ... }` or a tour `goals = [...]`",
        )),
    }
}

/// Every beam of the file: its `[[beam]]`s (`beam`, taken out of it), then
/// its members' parts, each
/// valid and named once (the error names the beam's or member's key).
fn all_beams(beam: Vec<BeamFile>, file: &StructureFile, robot: &Robot) -> Result<Vec<Beam>> {
    let mut beams = beam
        .into_iter()
        .enumerate()
        .map(|(i, b)| b.validate(i))
        .collect::<Result<Vec<Beam>>>()?;
    let frame = Frame {
        up: file.up,
        nodes: &file.node,
        members: &file.member,
        sections: &file.sections,
    };
    unique_names(file.member.iter().map(|m| m.name.as_str()), |i| {
        format!("member[{i}].name")
    })?;
    let from_members = member_beams(&frame, robot)?;
    let first_part = beams.len();
    beams.extend(from_members);
    if beams.is_empty() {
        return Err(Error::invalid(
            "beam",
            "the structure has no beam and no member",
        ));
    }
    unique_names(beams.iter().map(|b| b.name.as_str()), |i| {
        if i < first_part {
            format!("beam[{i}].name")
        } else {
            let part = &beams[i].name;
            let member = part.split('/').next().unwrap_or(part);
            match file.member.iter().position(|m| m.name == member) {
                Some(k) => format!("member[{k}].name"),
                None => "member".to_string(),
            }
        }
    })?;
    Ok(beams)
}

/// The goal of `g`; errors name `field` and its keys.
fn goal_of(robot: &Robot, beams: &BeamSet, g: &GoalFile, field: &str) -> Result<Goal> {
    match (&g.foot, &g.face, g.at) {
        (None, None, None) => Ok(Goal::Beam(beam_index(
            beams,
            &g.beam,
            &format!("{field}.beam"),
        )?)),
        (Some(foot), Some(face), Some(at)) => {
            let foot = match foot.as_str() {
                "A" | "a" => Foot::A,
                "B" | "b" => Foot::B,
                other => {
                    return Err(Error::invalid(
                        format!("{field}.foot"),
                        format!("`{other}`: A or B"),
                    ));
                }
            };
            let yaw = g.yaw_deg.unwrap_or(0.0);
            let h = foothold(robot, beams, (&g.beam, face, at, yaw), field)?;
            Ok(Goal::Foothold(foot, h))
        }
        _ => Err(Error::invalid(
            field,
            "either `beam` alone (any foothold on it) or `foot`, `beam`, `face`, `at` (and `yaw_deg`)",
        )),
    }
}

impl ClimbStructure {
    /// The goal written `BEAM` (any foothold on that beam, either foot) or
    /// `FOOT:BEAM:FACE:U,V[:YAW]` (foot A or B on that foothold; cm,
    /// degrees), checked as the file's `[climb] goal`; errors name `field`
    /// (e.g. `goal`, or the flag `--goal`) and its parts (`field.at`, …).
    pub fn parse_goal(&self, text: &str, robot: &Robot, field: &str) -> Result<Goal> {
        let parts: Vec<&str> = text.split(':').collect();
        let number = |v: &str, key: &str| {
            v.trim().parse::<f64>().map_err(|_| {
                Error::invalid(format!("{field}.{key}"), format!("`{v}` is not a number"))
            })
        };
        let g = match parts.as_slice() {
            [beam] => GoalFile {
                foot: None,
                beam: beam.to_string(),
                face: None,
                at: None,
                yaw_deg: None,
            },
            [foot, beam, face, at, rest @ ..] if rest.len() <= 1 => {
                let uv: Vec<&str> = at.split(',').collect();
                let [u, v] = uv.as_slice() else {
                    return Err(Error::invalid(
                        format!("{field}.at"),
                        format!("`{at}`: expected U,V in cm"),
                    ));
                };
                GoalFile {
                    foot: Some(foot.to_string()),
                    beam: beam.to_string(),
                    face: Some(face.to_string()),
                    at: Some([number(u, "at")?, number(v, "at")?]),
                    yaw_deg: rest.first().map(|y| number(y, "yaw_deg")).transpose()?,
                }
            }
            _ => {
                return Err(Error::invalid(
                    field,
                    format!("`{text}`: expected BEAM or FOOT:BEAM:FACE:U,V[:YAW]"),
                ));
            }
        };
        goal_of(robot, &self.beams, &g, field)
    }

    /// Parses and validates a structure file's text for `robot`; `origin`
    /// names the source in errors. Errors name the key.
    pub fn from_toml_str(text: &str, origin: &str, robot: &Robot) -> Result<Self> {
        let mut file: StructureFile = toml::from_str(text).map_err(|source| Error::Toml {
            origin: origin.to_string(),
            source,
        })?;
        let beams = all_beams(std::mem::take(&mut file.beam), &file, robot)?;
        let gravity = match file.gravity {
            Some(g) => crate::statics::gravity("gravity", g)?,
            None => None,
        };
        // Gravity is set once the start stance's geometry is checked.
        let beams = BeamSet::new(beams);
        let c = file.climb;
        let end = |f: &FootholdFile, field: &str| {
            foothold(robot, &beams, (&f.beam, &f.face, f.at, f.yaw_deg), field)
        };
        let start = [
            end(&c.start.a, "climb.start.a")?,
            end(&c.start.b, "climb.start.b")?,
        ];
        let (goal, tour) = goals_of(robot, &beams, &c)?;
        let fixed = start[0].pose(robot, &beams);
        // The geometry here; under gravity `climb` checks the stance again
        // (the gravity may be overridden before it).
        super::stance::check_stance(robot, &beams, &fixed, &start[1], "climb.start")?;
        Ok(ClimbStructure {
            name: file.name,
            description: file.description,
            beams: beams.with_gravity(gravity),
            start,
            goal,
            tour,
        })
    }

    /// Reads a structure file.
    pub fn from_file(path: &std::path::Path, robot: &Robot) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        ClimbStructure::from_toml_str(&text, &path.display().to_string(), robot)
    }
}
