//! The interference tests of the node problem (`docs/certified.md`,
//! "Interference"): the robot's boxes over an enclosed posture, the
//! whole-node tests (the feet, foot B in a beam), and the pairs and beams
//! that meet for every posture of a box — by the bodies' crossing, a
//! common point, the overlap on every separating axis, or an axis through
//! a beam.

use nalgebra::Matrix3;

use super::{BODIES, IntervalNode, IvPosture, PairId, Violation};
use crate::certify::boxes::{IvBox, certainly_intersect, certainly_penetrate, segment_in_beam};
use crate::certify::crossing::{PlanarLegs, bodies_cross};
use crate::certify::interval::Iv;
use crate::collision::Pair;

impl IntervalNode<'_> {
    /// The robot's boxes over the enclosed posture.
    pub(crate) fn boxes(&self, q: &IvPosture) -> [IvBox; 5] {
        let robot = self.robot;
        let c = &robot.collision;
        let g = &robot.geometry;
        let foot_a = IvBox::foot(robot, &[Iv::point(0.0); 3], &Matrix3::identity());
        let foot_b = IvBox::foot(robot, &self.position, &self.rotation);
        let half = [0.5 * c.body_width, 0.5 * c.body_depth];
        let zero = [Iv::point(0.0); 3];
        let body_a = IvBox::body(half, &zero, &Matrix3::identity(), &q.phi1_a, &q.psi_a);
        let body_b = IvBox::body(half, &self.position, &self.rotation, &q.phi1_b, &q.psi_b);
        // Hip frame Rz(αA)·Y(θA): x_H = (cos θA cos αA, cos θA sin αA,
        // −sin θA), y_H = (−sin αA, cos αA, 0).
        let hip = IvBox::hip(
            [0.5 * g.t, 0.5 * c.hip_height, 0.5 * c.hip_depth],
            &[q.q[0], q.q[1], Iv::point(0.0)],
            &q.alpha_a,
            (q.sin_ta, q.cos_ta),
        );
        [foot_a, body_a, foot_b, body_b, hip]
    }

    /// The same problem with only the beams `near` (indices into the
    /// structure's, e.g. `BranchSetup::beams_near_block`) tested: every
    /// beam a box of the robot can meet must be among them.
    pub(crate) fn among(mut self, near: Vec<u32>) -> Self {
        self.near = near;
        self
    }

    /// The beams to test, with their indices.
    fn beams(&self) -> impl Iterator<Item = (usize, &crate::collision::Obb)> {
        let all = self.structure.beams();
        self.near
            .iter()
            .map(move |&k| (k as usize, &all[k as usize].1))
    }

    /// A violation of the whole node (block), whatever the decision
    /// variables: the feet boxes intersect, or foot B is in a beam.
    pub(crate) fn node_violation(&self) -> Option<Violation> {
        let foot_a = IvBox::foot(self.robot, &[Iv::point(0.0); 3], &Matrix3::identity());
        let foot_b = IvBox::foot(self.robot, &self.position, &self.rotation);
        if certainly_intersect(&foot_a, &foot_b) {
            return Some(Violation::Feet);
        }
        self.beams()
            .find(|(_, beam)| certainly_penetrate(&foot_b, &IvBox::from_obb(beam)))
            .map(|(k, _)| Violation::Beam(k))
    }

    /// The crossing test of the two bodies (`crossing.rs`), when R keeps
    /// the legs in parallel planes exactly.
    fn bodies_cross(&self, q: &IvPosture) -> bool {
        if !self.z_prisms {
            return false;
        }
        let c = &self.robot.collision;
        let legs = PlanarLegs {
            p: &self.position,
            phi1_a: q.trig.phi1_a,
            cos_phi2_a: q.trig.cos_phi2_a,
            phi1_b: [&q.trig.phi1_b[0], &q.trig.phi1_b[1]],
            alpha_a: [&q.trig.alpha_a[0], &q.trig.alpha_a[1]],
            k: q.cos_ta.scale(self.t),
        };
        bodies_cross(&self.rotation, &legs, 0.5 * c.body_width, c.body_depth)
    }

    /// A pair of the robot's boxes, or a box and a beam, that meet for
    /// every posture of the enclosure.
    pub(super) fn interference(&self, q: &IvPosture) -> Option<Violation> {
        let boxes = self.boxes(q);
        let index = |p: crate::collision::Part| p as usize;
        // The feet (pair 0) and foot B in a beam are whole-node tests
        // (`node_violation`); foot A stands on its beam, never in one.
        if self.bodies_cross(q) {
            return Some(Violation::Pair(PairId(BODIES)));
        }
        for (k, pair) in Pair::ALL.iter().enumerate().skip(1) {
            if certainly_intersect(&boxes[index(pair.0)], &boxes[index(pair.1)]) {
                return Some(Violation::Pair(PairId(k as u8)));
            }
        }
        let segments = self.axes_of_bodies(q);
        for (k, obb) in self.beams() {
            if segments
                .iter()
                .any(|(e0, e1, half, length)| segment_in_beam(obb, e0, e1, *half, *length))
            {
                return Some(Violation::Beam(k));
            }
            let beam = IvBox::from_obb(obb);
            for b in [&boxes[1], &boxes[3], &boxes[4]] {
                if certainly_penetrate(b, &beam) {
                    return Some(Violation::Beam(k));
                }
            }
        }
        None
    }

    /// The axes of body A (foot pivot A → hip pivot A), body B (foot pivot
    /// B → hip pivot B) and the hip box (hip pivot A → B), enclosed, with
    /// each box's smallest half-extent across its axis and its shortest
    /// length (cm, {A}).
    fn axes_of_bodies(&self, q: &IvPosture) -> [([Iv; 3], [Iv; 3], f64, f64); 3] {
        let c = &self.robot.collision;
        let zero = Iv::point(0.0);
        let hip_a = [q.q[0], q.q[1], zero];
        // Hip pivot B = hip pivot A + t·x_H, x_H = (cos θA cos αA,
        // cos θA sin αA, −sin θA).
        let [sin_aa, cos_aa] = &q.trig.alpha_a;
        let k = q.cos_ta.scale(self.t);
        let hip_b = [
            hip_a[0].add(&k.mul(cos_aa)),
            hip_a[1].add(&k.mul(sin_aa)),
            q.sin_ta.scale(self.t).neg(),
        ];
        let body = 0.5 * c.body_width.min(c.body_depth);
        let hip = 0.5 * c.hip_height.min(c.hip_depth);
        // A leg is never shorter than its body h.
        let h = self.robot.geometry.h;
        [
            ([zero; 3], hip_a, body, h),
            (self.position, hip_b, body, h),
            (hip_a, hip_b, hip, self.robot.geometry.t),
        ]
    }
}
