//! The model as JSON lines, for scripting (`hyrecro fk`, `hyrecro ik`).
//!
//! One JSON object per input line, one per output line; degrees and cm. A
//! line that cannot be answered yields `{"error": "..."}` for that line and
//! the stream goes on.

use std::io::{BufRead, Write};

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use serde_json::{Map, Value, json};

use crate::feasibility::assess_in;
use crate::formats::PostureRecord;
use crate::kinematics::{
    Branch, Case, Decision, IkFailure, InverseKinematics, Pose, Posture, forward,
    rotation_from_matrix,
};
use crate::robot::Robot;
use crate::structure::Structure;

/// Why a line of `fk` or `ik` input has no answer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScriptError {
    /// The line is not the expected JSON object.
    #[error("malformed {kind} line")]
    Malformed {
        /// `fk` or `ik`.
        kind: &'static str,
        /// The JSON parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// A field has an invalid value (non-orthonormal rotation, a sign that
    /// is not ±1, a missing decision variable, …).
    #[error(transparent)]
    Invalid(#[from] crate::Error),
    /// The pose has no posture for these decision variables.
    #[error(transparent)]
    Ik(#[from] IkFailure),
}

impl ScriptError {
    /// The message of the `{"error": …}` object: the error and its causes.
    pub(crate) fn message(&self) -> String {
        let mut text = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(s) = source {
            text += &format!(": {s}");
            source = s.source();
        }
        text
    }
}

/// The answer to one line: an output object, or why there is none.
pub type Answer = Result<Map<String, Value>, ScriptError>;

/// An `ik` request: pose of foot B in {A}, branch and decision variables.
#[derive(Debug, Deserialize)]
struct IkRequest {
    rotation: [[f64; 3]; 3],
    position: [f64; 3],
    sigma1: Option<i64>,
    sigma2: i64,
    phi1_b: f64,
    psi_b: f64,
    alpha_b: Option<f64>,
}

/// The posture as a JSON map in the `fk` input format (degrees, cm).
pub(crate) fn posture_json(q: &Posture) -> Map<String, Value> {
    match serde_json::to_value(PostureRecord::from(q)) {
        Ok(Value::Object(m)) => m,
        _ => unreachable!("a record of plain numbers is a JSON object"),
    }
}

/// The `fk` output object of a posture: pose, joints, limits, interference
/// (`pairs`: the robot's own boxes; `beams`: boxes in a beam of
/// `structure`, as `part/beam`), branch.
pub(crate) fn fk_json(robot: &Robot, structure: &Structure, q: &Posture) -> Map<String, Value> {
    let pose = forward(robot, q);
    let r = pose.rotation.matrix();
    let branch = Branch::of_posture(q, Case::of_rotation(r));
    let a = assess_in(robot, q, structure);
    let mut m = Map::new();
    let rows: Vec<Value> = (0..3)
        .map(|i| json!([r[(i, 0)], r[(i, 1)], r[(i, 2)]]))
        .collect();
    m.insert("rotation".into(), Value::Array(rows));
    let p = pose.translation.vector;
    m.insert("position".into(), json!([p.x, p.y, p.z]));
    let joints = a.joints.map(|j| {
        json!({
            "u1_a": j.leg_a.u1, "v1_a": j.leg_a.v1, "u2_a": j.leg_a.u2, "v2_a": j.leg_a.v2,
            "u1_b": j.leg_b.u1, "v1_b": j.leg_b.v1, "u2_b": j.leg_b.u2, "v2_b": j.leg_b.v2,
            "theta_a": j.theta_a.to_degrees(), "theta_b": j.theta_b.to_degrees(),
        })
    });
    m.insert("joints".into(), joints.unwrap_or(Value::Null));
    m.insert("limits_ok".into(), json!(a.limits.is_ok()));
    if let Some(reason) = a.limit_reason() {
        m.insert("reason".into(), json!(reason));
    }
    m.insert("interference".into(), json!(a.interference.interferes()));
    let pairs: Vec<String> = a
        .interference
        .intersecting
        .iter()
        .map(|p| p.name())
        .collect();
    m.insert("pairs".into(), json!(pairs));
    let beams: Vec<String> = a.structure.iter().map(|h| h.label()).collect();
    m.insert("beams".into(), json!(beams));
    m.insert(
        "min_separation".into(),
        json!(a.interference.min_separation),
    );
    m.insert(
        "nearest_pair".into(),
        json!(a.interference.nearest_pair.name()),
    );
    m.insert("sigma1".into(), json!(branch.sigma1_or_zero()));
    m.insert("sigma2".into(), json!(branch.sigma2()));
    m
}

/// Answers one `fk` line: the `fk_json` of the posture it gives.
pub fn fk_line(robot: &Robot, structure: &Structure, line: &str) -> Answer {
    let q = serde_json::from_str::<PostureRecord>(line)
        .map_err(|source| ScriptError::Malformed { kind: "fk", source })?;
    Ok(fk_json(robot, structure, &q.to_posture()))
}

fn finite(field: &str, value: f64) -> Result<f64, crate::Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(crate::Error::invalid(
            field,
            format!("{value} is not a finite number"),
        ))
    }
}

/// Answers one `ik` line: the posture (in the `fk` input format) and its
/// `fk_json`, plus `alpha_b` (degrees).
pub fn ik_line(robot: &Robot, structure: &Structure, line: &str) -> Answer {
    let req = serde_json::from_str::<IkRequest>(line)
        .map_err(|source| ScriptError::Malformed { kind: "ik", source })?;
    let m = Matrix3::from_fn(|i, j| req.rotation[i][j]);
    let rotation = rotation_from_matrix(&m, "rotation")?;
    let position = Vector3::from(req.position);
    if position.iter().any(|x| !x.is_finite()) {
        return Err(crate::Error::invalid("position", "entries must be finite numbers").into());
    }
    let pose = Pose::from_parts(position.into(), rotation);
    let ik = InverseKinematics::new(robot, &pose);
    let branch = Branch::from_signs(req.sigma1, req.sigma2, ik.case(), "")?;
    let alpha_b = if ik.case() == Case::Two {
        let alpha_b = req.alpha_b.ok_or_else(|| {
            crate::Error::invalid(
                "alpha_b",
                "required: the legs' planes are parallel (r33² = 1, case 2), so alpha_b is a decision variable",
            )
        })?;
        finite("alpha_b", alpha_b)?.to_radians()
    } else {
        ik.branch(branch)
            .fixed_alpha_b()
            .expect("case 1 fixes αB by the orientation")
    };
    let dv = Decision {
        phi1_b: finite("phi1_b", req.phi1_b)?.to_radians(),
        psi_b: finite("psi_b", req.psi_b)?,
        alpha_b,
    };
    let q = ik.branch(branch).solve(&dv)?;
    let mut out = posture_json(&q);
    out.extend(fk_json(robot, structure, &q));
    out.insert("alpha_b".into(), json!(q.decision().alpha_b.to_degrees()));
    Ok(out)
}

/// Streams `input` to `output`, answering every non-blank line with
/// `answer`: its object, or `{"error": message}` when it has none.
pub fn run_lines(
    input: impl BufRead,
    mut output: impl Write,
    answer: impl Fn(&str) -> Answer,
) -> std::io::Result<()> {
    for line in input.lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let value = match answer(&line) {
            Ok(m) => Value::Object(m),
            Err(e) => json!({ "error": e.message() }),
        };
        writeln!(output, "{value}")?;
    }
    output.flush()
}
