//! The kernel's per-slice part: everything of the IK at one orientation and
//! branch that does not depend on foot B's position ([`BranchSetup`]), from
//! which each node's problem (`kernel::NodeProblem`, by `BranchSetup::node`)
//! is made.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::obstacles::SlicePieces;
use crate::collision::Obb;
use crate::interval::Interval;
use crate::kinematics::{Branch, InverseKinematics, Pose, hip_direction};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::statics::Support;
use crate::structure::Structure;

/// Slack (cm) by which the necessary conditions of the narrowed ψB range
/// and of leg A's length range are loosened, so rounding never removes a
/// feasible ψ.
pub(crate) const NARROWING_SLACK: f64 = 1e-6;

/// Everything of the IK that depends on the orientation and the branch but
/// not on foot B's position: shared by every node of a slice.
#[derive(Debug, Clone)]
pub(crate) struct BranchSetup<'a> {
    pub(super) robot: &'a Robot,
    pub(super) branch: Branch,
    pub(super) rotation: Matrix3<f64>,
    pub(super) sigma2: f64,
    /// Case 1: αB and the hip direction (cos αA, sin αA), fixed by R.
    pub(crate) fixed: Option<(f64, [f64; 2])>,
    pub(crate) phi_max: f64,
    pub(super) cos_phi_max: f64,
    pub(super) t: f64,
    /// Range of any leg length over all feasible legs (cm).
    pub(crate) psi_range: Interval,
    /// The squares of that range widened by [`NARROWING_SLACK`] (cm²).
    pub(super) psi_range2: [f64; 2],
    pub(super) foot_a: Obb,
    /// Half-extents (x, z) of the body boxes (cm); y is ψ/2.
    pub(super) body_half_xz: [f64; 2],
    /// The structure's beams and the bounds of the hip.
    pub(super) pieces: SlicePieces<'a>,
    /// Gravity in {A} and the robot's statics, when postures must hold.
    pub(super) support: Option<&'a Support>,
    /// With both feet on faces: the same gravity seen from foot B, and
    /// Δ = θA − θB of the orientation and branch.
    pub(super) support_b: Option<(Support, f64)>,
}

impl<'a> BranchSetup<'a> {
    /// Prepares orientation `rotation` (foot B in {A}, a rotation matrix) on
    /// `branch`, with the obstacles of `structure`.
    pub(crate) fn new(
        robot: &'a Robot,
        rotation: &Matrix3<f64>,
        branch: Branch,
        structure: &'a Structure,
    ) -> Self {
        BranchSetup::with_psi_range(robot, rotation, branch, structure, leg_length_range(robot))
    }

    /// [`BranchSetup::new`] with `psi_range` = [`leg_length_range`] of the
    /// robot already computed.
    pub(crate) fn with_psi_range(
        robot: &'a Robot,
        rotation: &Matrix3<f64>,
        branch: Branch,
        structure: &'a Structure,
        psi_range: Interval,
    ) -> Self {
        let pose = Pose::from_parts(
            Vector3::zeros().into(),
            Rotation3::from_matrix_unchecked(*rotation),
        );
        let branch_ik = InverseKinematics::new(robot, &pose).branch(branch);
        let fixed = branch_ik.fixed_alpha_b().map(|alpha_b| {
            let u = rotation * crate::kinematics::d(alpha_b);
            (alpha_b, hip_direction(&u))
        });
        let c = &robot.collision;
        let phi_max = robot.phi_max();
        BranchSetup {
            robot,
            branch,
            rotation: *rotation,
            sigma2: f64::from(branch.sigma2()),
            fixed,
            phi_max,
            cos_phi_max: phi_max.cos(),
            t: robot.geometry.t,
            psi_range,
            psi_range2: [
                (psi_range.lo - NARROWING_SLACK).max(0.0).powi(2),
                (psi_range.hi + NARROWING_SLACK).powi(2),
            ],
            foot_a: Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity()),
            body_half_xz: [0.5 * c.body_width, 0.5 * c.body_depth],
            support: structure.support(),
            support_b: structure
                .support()
                .filter(|_| structure.both_feet())
                .map(|s| (s.on_foot_b(rotation), branch_ik.delta())),
            pieces: SlicePieces::new(
                robot,
                structure,
                psi_range.lo - NARROWING_SLACK,
                psi_range.hi + NARROWING_SLACK,
            ),
        }
    }

    /// True in case 2 (parallel planes of motion): αB is a decision variable.
    pub(crate) fn is_parallel(&self) -> bool {
        self.fixed.is_none()
    }

    /// The robot.
    pub(crate) fn robot(&self) -> &'a Robot {
        self.robot
    }

    /// Range of any leg length ψ over all feasible legs (cm): Monte Carlo's
    /// ψB range.
    pub(crate) fn psi_range(&self) -> Interval {
        self.psi_range
    }

    /// The beams (indices into the structure's, ascending) that any box of
    /// the robot can meet while foot B's pivot lies in the axis-aligned box
    /// `corners` (cm, {A}): the certified method's beams for a block.
    pub(crate) fn beams_near_block(&self, corners: [&Vector3<f64>; 2]) -> Vec<u32> {
        self.pieces.near_block(corners)
    }
}
