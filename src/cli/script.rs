//! `hyrecro fk` and `hyrecro ik`: the model as JSON lines, for scripting.
//!
//! One JSON object per input line, one per output line; degrees and cm. A
//! malformed line yields `{"error": "..."}` for that line and the stream goes on.

use std::io::{BufRead, Write};

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use serde_json::{Map, Value, json};

use crate::check::assess;
use crate::kinematics::{
    Branch, Decision, InverseKinematics, PARALLEL_PLANES_TOL, Pose, Posture, forward,
    rotation_from_matrix,
};
use crate::robot::Robot;

/// A posture in the `fk` input format (degrees, cm).
#[derive(Debug, Deserialize)]
struct PostureDeg {
    phi1_a: f64,
    phi2_a: f64,
    psi_a: f64,
    theta_a: f64,
    phi1_b: f64,
    phi2_b: f64,
    psi_b: f64,
    theta_b: f64,
}

impl PostureDeg {
    fn to_posture(&self) -> Posture {
        Posture {
            phi1_a: self.phi1_a.to_radians(),
            phi2_a: self.phi2_a.to_radians(),
            psi_a: self.psi_a,
            theta_a: self.theta_a.to_radians(),
            phi1_b: self.phi1_b.to_radians(),
            phi2_b: self.phi2_b.to_radians(),
            psi_b: self.psi_b,
            theta_b: self.theta_b.to_radians(),
        }
    }
}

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
pub fn posture_json(q: &Posture) -> Map<String, Value> {
    let mut m = Map::new();
    let deg = |x: f64| json!(x.to_degrees());
    m.insert("phi1_a".into(), deg(q.phi1_a));
    m.insert("phi2_a".into(), deg(q.phi2_a));
    m.insert("psi_a".into(), json!(q.psi_a));
    m.insert("theta_a".into(), deg(q.theta_a));
    m.insert("phi1_b".into(), deg(q.phi1_b));
    m.insert("phi2_b".into(), deg(q.phi2_b));
    m.insert("psi_b".into(), json!(q.psi_b));
    m.insert("theta_b".into(), deg(q.theta_b));
    m
}

/// The `fk` output object of a posture: pose, joints, limits, interference, branch.
pub fn fk_json(robot: &Robot, q: &Posture) -> Map<String, Value> {
    let pose = forward(robot, q);
    let r = pose.rotation.matrix();
    let s = r[(2, 0)].hypot(r[(2, 1)]);
    let branch = Branch::of_posture(q, s <= PARALLEL_PLANES_TOL);
    let a = assess(robot, q);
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
    m.insert(
        "min_separation".into(),
        json!(a.interference.min_separation),
    );
    m.insert(
        "nearest_pair".into(),
        json!(a.interference.nearest_pair.name()),
    );
    m.insert("sigma1".into(), json!(branch.sigma1));
    m.insert("sigma2".into(), json!(branch.sigma2));
    m
}

/// Answers one `fk` line.
pub fn fk_line(robot: &Robot, line: &str) -> Value {
    match serde_json::from_str::<PostureDeg>(line) {
        Ok(q) => Value::Object(fk_json(robot, &q.to_posture())),
        Err(e) => json!({ "error": format!("malformed fk line: {e}") }),
    }
}

fn sigma(value: i64, field: &str) -> Result<i8, String> {
    match value {
        1 => Ok(1),
        -1 => Ok(-1),
        other => Err(format!("`{field}` must be 1 or -1, got {other}")),
    }
}

/// Solves one `ik` request; `Err` is the message of the error object.
fn ik_request(robot: &Robot, req: &IkRequest) -> Result<Map<String, Value>, String> {
    let m = Matrix3::from_fn(|i, j| req.rotation[i][j]);
    let rotation = rotation_from_matrix(&m, "rotation").map_err(|e| e.to_string())?;
    let position = Vector3::from(req.position);
    if position.iter().any(|x| !x.is_finite()) {
        return Err("invalid `position`: entries must be finite numbers".into());
    }
    for (field, value) in [("phi1_b", req.phi1_b), ("psi_b", req.psi_b)] {
        if !value.is_finite() {
            return Err(format!("invalid `{field}`: {value} is not a finite number"));
        }
    }
    let pose = Pose::from_parts(position.into(), rotation);
    let ik = InverseKinematics::new(robot, &pose);
    let sigma2 = sigma(req.sigma2, "sigma2")?;
    let (branch, alpha_b) = if ik.is_parallel() {
        let alpha_b = req.alpha_b.ok_or(
            "`alpha_b` is required: the legs' planes are parallel (r33² = 1, case 2), so alpha_b is a decision variable",
        )?;
        (Branch::new(0, sigma2), alpha_b.to_radians())
    } else {
        let sigma1 = req
            .sigma1
            .ok_or("`sigma1` is required: the legs' planes are not parallel (r33² ≠ 1, case 1)")?;
        (Branch::new(sigma(sigma1, "sigma1")?, sigma2), 0.0)
    };
    let dv = Decision {
        phi1_b: req.phi1_b.to_radians(),
        psi_b: req.psi_b,
        alpha_b,
    };
    let q = ik.branch(branch).solve(&dv).map_err(|e| e.to_string())?;
    let mut out = posture_json(&q);
    out.extend(fk_json(robot, &q));
    out.insert("alpha_b".into(), json!(q.decision().alpha_b.to_degrees()));
    Ok(out)
}

/// Answers one `ik` line.
pub fn ik_line(robot: &Robot, line: &str) -> Value {
    match serde_json::from_str::<IkRequest>(line) {
        Ok(req) => match ik_request(robot, &req) {
            Ok(m) => Value::Object(m),
            Err(e) => json!({ "error": e }),
        },
        Err(e) => json!({ "error": format!("malformed ik line: {e}") }),
    }
}

/// Streams `input` to `output`, answering every non-blank line with `answer`.
pub fn run_lines(
    input: impl BufRead,
    mut output: impl Write,
    answer: impl Fn(&str) -> Value,
) -> std::io::Result<()> {
    for line in input.lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        writeln!(output, "{}", answer(&line))?;
    }
    output.flush()
}
