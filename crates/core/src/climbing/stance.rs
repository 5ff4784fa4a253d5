//! A stance: one foot fixed on a foothold, the structure seen from it, and
//! whether a foothold is reachable by the other foot — the engine's own
//! posture test (every branch, sampled decision variables: the goal sets
//! of the joint-space planner) with the structure as obstacle, both feet
//! flush on their faces.

use nalgebra::{Matrix3, Vector3};

use super::face::Foothold;
use super::swap::relative_pose;
use crate::collision::Obb;
use crate::error::Result;
use crate::kinematics::Pose;
use crate::motion::{
    ContinuityBound, PosePosture, PoseSetError, PoseSetOptions, StanceSpace, pose_postures,
};
use crate::robot::Robot;
use crate::structure::{Beam, Structure};

/// The beams in the frame of a foot at world pose `fixed` (the model's
/// frame {A} when that foot holds).
pub fn beams_in(fixed: &Pose, beams: &[Beam]) -> Vec<Beam> {
    let inverse = fixed.inverse();
    beams
        .iter()
        .map(|b| Beam {
            centre: inverse.transform_point(&b.centre.into()).coords,
            rotation: inverse.rotation * b.rotation,
            ..b.clone()
        })
        .collect()
}

/// The structure as the obstacle of the stance whose fixed foot is at
/// world pose `fixed`. `Err` when that foot's box is inside a beam (it
/// must stand on a face).
pub fn structure_in(robot: &Robot, fixed: &Pose, beams: &[Beam]) -> Result<Structure> {
    let foot_a = Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity());
    Structure::new(&beams_in(fixed, beams), &foot_a)
}

/// The feasible postures that put the moving foot on `target` while the
/// fixed foot holds at world pose `fixed` (in the model's labels, leg A
/// the fixed one): [`pose_postures`] at the relative pose, among the
/// beams. `Ok(None)` when there is none (the foothold is unreachable from
/// this stance, within the draws of `sets`).
pub fn postures_at(
    robot: &Robot,
    beams: &[Beam],
    fixed: &Pose,
    target: &Foothold,
    sets: &PoseSetOptions,
    seed: u64,
) -> Result<Option<Vec<PosePosture>>> {
    let structure = structure_in(robot, fixed, beams)?;
    let space = StanceSpace::new(robot, &structure, ContinuityBound::default_step());
    let pose = relative_pose(fixed, &target.pose(robot, beams));
    match pose_postures(&space, &pose, sets, seed, "goal") {
        Ok(set) => Ok(Some(set)),
        Err(PoseSetError::NoPosture(_)) => Ok(None),
        Err(PoseSetError::Options(e)) => Err(e),
    }
}
