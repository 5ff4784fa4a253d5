//! The problem at one node ([`NodeProblem`]) made from the slice's part
//! of the kernel ([`BranchSetup`]): foot B's box, the beams within reach
//! there and case 2's hip numbers.

use nalgebra::Vector3;

use super::kernel::NodeProblem;
use super::setup::BranchSetup;
use crate::collision::Obb;

impl<'a> BranchSetup<'a> {
    /// The problem of the node where foot B's pivot is at `position` (cm, {A}).
    pub(crate) fn node(&'a self, position: &Vector3<f64>) -> NodeProblem<'a> {
        let foot_b = Obb::foot(self.robot, position, &self.rotation);
        let sin_ta = -position.z / self.t;
        let pieces = self.pieces.node(position, &foot_b);
        NodeProblem {
            setup: self,
            position: *position,
            blocked: self.foot_a.intersects(&foot_b) || pieces.foot_b_blocked,
            foot_b,
            pieces,
            sin_ta,
            hip_offset: self.t * self.sigma2 * (1.0 - sin_ta * sin_ta).max(0.0).sqrt(),
        }
    }
}
