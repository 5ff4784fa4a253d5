//! Postures and poses between Python (JSON text: degrees and cm, a
//! rotation as rows, as plan.json writes them) and the core crate; `fk`
//! and `ik`.

use hyrecro_core::formats::{PostureRecord, rotation_rows};
use hyrecro_core::kinematics::{
    Branch, Decision, InverseKinematics, Pose, forward, rotation_from_matrix,
};
use nalgebra::{Matrix3, Translation3, Vector3};
use pyo3::prelude::*;
use serde::Deserialize;

use super::{Robot, error};

/// A pose of foot B in the frame {A} of foot A: position (cm), rotation
/// rows.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseIn {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
}

/// The decision variables (degrees, cm); `alpha_b` only in case 2.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DecisionIn {
    phi1_b: f64,
    psi_b: f64,
    alpha_b: Option<f64>,
}

/// Parses JSON text of `what` (named in the error).
fn parse<'a, T: Deserialize<'a>>(text: &'a str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| error(format!("invalid `{what}`: {e}")))
}

/// A pose from JSON text, its rotation checked (orthonormal, det 1).
pub(crate) fn pose_from_json(text: &str, what: &str) -> PyResult<Pose> {
    let p: PoseIn = parse(text, what)?;
    if p.position.iter().any(|x| !x.is_finite()) {
        return Err(error(format!(
            "invalid `{what}.position`: entries must be finite numbers"
        )));
    }
    let m = Matrix3::from_fn(|i, j| p.rotation[i][j]);
    let r = rotation_from_matrix(&m, &format!("{what}.rotation")).map_err(error)?;
    Ok(Pose::from_parts(
        Translation3::from(Vector3::from(p.position)),
        r,
    ))
}

/// A pose as JSON text.
pub(crate) fn pose_to_json(p: &Pose) -> String {
    let t = p.translation.vector;
    serde_json::json!({
        "position": [t.x, t.y, t.z],
        "rotation": rotation_rows(p.rotation.matrix()),
    })
    .to_string()
}

/// Forward kinematics: the pose ᴬT_B of foot B in {A} for a posture
/// (JSON: `phi1_a, phi2_a, psi_a, theta_a, phi1_b, phi2_b, psi_b,
/// theta_b`, degrees and cm). Joint limits are not checked.
#[pyfunction]
pub(crate) fn fk(robot: &Robot, posture: &str) -> PyResult<String> {
    let q: PostureRecord = parse(posture, "posture")?;
    Ok(pose_to_json(&forward(&robot.robot, &q.to_posture())))
}

/// Inverse kinematics on one branch: the posture that puts foot B at
/// `pose` (JSON) with the decision variables (JSON: `phi1_b` degrees,
/// `psi_b` cm, and `alpha_b` degrees in case 2, where the legs' planes are
/// parallel), as posture JSON. σ1 is ignored in case 2. Joint limits and
/// interference are not checked (`HyrecroError` when the closed form has
/// no solution, with the reason).
#[pyfunction]
#[pyo3(signature = (robot, pose, sigma2, decision, sigma1=None))]
pub(crate) fn ik(
    robot: &Robot,
    pose: &str,
    sigma2: i64,
    decision: &str,
    sigma1: Option<i64>,
) -> PyResult<String> {
    let pose = pose_from_json(pose, "pose")?;
    let d: DecisionIn = parse(decision, "decision")?;
    let ik = InverseKinematics::new(&robot.robot, &pose);
    let branch = Branch::from_signs(sigma1, sigma2, ik.case(), "").map_err(error)?;
    let b = ik.branch(branch);
    let alpha_b = match (b.fixed_alpha_b(), d.alpha_b) {
        (Some(a), _) => a,
        (None, Some(a)) => a.to_radians(),
        (None, None) => {
            return Err(error(
                "invalid `decision.alpha_b`: required in case 2 (the legs' planes parallel)",
            ));
        }
    };
    let dv = Decision {
        phi1_b: d.phi1_b.to_radians(),
        psi_b: d.psi_b,
        alpha_b,
    };
    let q = b
        .solve(&dv)
        .map_err(|e| error(format!("no posture: {e}")))?;
    Ok(serde_json::to_string(&PostureRecord::from(&q)).expect("a posture serialises"))
}
