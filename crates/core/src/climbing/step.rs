//! One step of a climb: one foot holds on its foothold, the other moves
//! from its foothold to another — a plan between two poses in the fixed
//! foot's frame ([`plan_poses`]), among the beams seen from it, with the
//! retreat from the face it leaves and the approach to the face it
//! reaches along their normals (both feet stand flush on faces).

use super::face::Foothold;
use super::stance::structure_in;
use super::swap::relative_pose;
use crate::error::Result;
use crate::kinematics::{Pose, Posture, forward};
use crate::motion::Start;
use crate::planning::{PosePlan, PosePlanOptions, plan_from};
use crate::robot::Robot;
use crate::structure::BeamSet;

#[cfg(test)]
/// Plans the moving foot from `from` to `to` while the other foot holds on
/// `fixed` (footholds on `beams`, in the world); the steps' postures are
/// in the model's labels with leg A the fixed foot, their poses in the
/// fixed foot's frame ([`world_pose`] gives the world's).
pub(crate) fn plan_step(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Foothold,
    from: &Foothold,
    to: &Foothold,
    options: &PosePlanOptions,
) -> Result<PosePlan> {
    let fixed_pose = fixed.pose(robot, beams);
    let start = relative_pose(&fixed_pose, &from.pose(robot, beams));
    plan_step_from(robot, beams, fixed, &Start::Pose(start), to, options)
}

/// [`plan_step`] from the robot's posture `start` (in the labels of this
/// stance, leg A the fixed foot), or from any posture at a pose of the
/// moving foot relative to the fixed one. Under gravity the postures at
/// both ends also hold with the moving foot as the support.
pub(crate) fn plan_step_from(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Foothold,
    start: &Start,
    to: &Foothold,
    options: &PosePlanOptions,
) -> Result<PosePlan> {
    let fixed_pose = fixed.pose(robot, beams);
    let structure = structure_in(robot, &fixed_pose, beams)?;
    let goal = relative_pose(&fixed_pose, &to.pose(robot, beams));
    // At both ends both feet are on faces: under gravity the postures
    // there hold with either foot as the support.
    let mut options = *options;
    options.joint.pose_set.both_feet = true;
    plan_from(robot, &structure, start, &goal, &options)
}

/// The world pose of the moving foot at posture `q` while the fixed foot
/// is at world pose `fixed`: ᵂT_A · FK(q).
pub fn world_pose(robot: &Robot, fixed: &Pose, q: &Posture) -> Pose {
    fixed * forward(robot, q)
}
