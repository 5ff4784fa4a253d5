//! The fifth constraint in the kernel ([`NodeProblem::holds_statically`]):
//! statics under gravity from the numbers the geometric tests computed (no
//! IK solve), as `statics::Support::load_factor_of` defines it.

use nalgebra::Vector3;

use super::kernel::{AngleFrame, LegA, NodeProblem, wrap};
use crate::kinematics::Posture;
use crate::statics::{Chain, Mechanisms, Support};

impl NodeProblem<'_> {
    /// The fifth constraint, from the kernel's numbers: statics under
    /// gravity with `support` on foot A (with both feet on faces, on foot
    /// B as well).
    #[inline]
    pub(super) fn holds_statically(
        &self,
        support: &Support,
        f: &AngleFrame,
        psi_b: f64,
        leg_a: &LegA,
    ) -> bool {
        let robot = self.setup.robot;
        let p = &self.position;
        let (ca, sa) = (f.hip[0], f.hip[1]);
        let LegA {
            sin_ta,
            cos_ta,
            hip: hip_a,
            sc: [[s1a, c1a], [s2a, c2a]],
            psi: psi_a,
        } = *leg_a;
        let r = &self.setup.rotation;
        let chain = Chain {
            hip_a,
            hip_b: hip_a + self.setup.t * Vector3::new(cos_ta * ca, cos_ta * sa, -sin_ta),
            pivot_b: *p,
            axis_a: Vector3::new(-s1a, c1a, 0.0),
            axis_b: f.w,
            hip_axis: Vector3::new(-sa, ca, 0.0),
            z_b: r.column(2).into_owned(),
            y_b: r.column(1).into_owned(),
            psi: [psi_a, psi_b],
        };
        let sc = [[s1a, c1a], [s2a, c2a], [f.s1, f.c1], [f.s2, f.c2]];
        let mechanisms = Mechanisms::of_feasible_legs(robot, sc, [psi_a, psi_b]);
        let s = support.params.safety_factor;
        if support.load_factor_of(robot, &chain, &mechanisms).value() < s {
            return false;
        }
        let Some((on_b, delta)) = &self.setup.support_b else {
            return true;
        };
        // Both feet on faces: the posture holds with foot B as the support.
        let theta_a = sin_ta.atan2(cos_ta);
        let q = Posture {
            phi1_a: s1a.atan2(c1a),
            phi2_a: s2a.atan2(c2a),
            psi_a,
            theta_a,
            phi1_b: f.s1.atan2(f.c1),
            phi2_b: f.s2.atan2(f.c2),
            psi_b,
            theta_b: wrap(theta_a - delta),
        };
        on_b.holds(robot, &q.swapped())
    }
}
