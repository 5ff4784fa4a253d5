//! Leg interference (paper Section 4.1): each leg is the union of a foot box
//! and a body box (which encloses the central body and the actuators); the
//! legs interfere when a box of leg A intersects a box of leg B. Touching
//! counts as interference. Boxes are in frame {A}, sizes in cm.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::details::{distance_cuboid_cuboid, intersection_test_cuboid_cuboid};
use parry3d_f64::shape::Cuboid;

use crate::kinematics::{Pose, Posture, forward};
use crate::robot::Robot;

/// The four collision boxes of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// Foot A's box (fixed to the climbed surface).
    FootA,
    /// Leg A's body box, from foot A's pivot to hip pivot A.
    BodyA,
    /// Foot B's box (the moving foot).
    FootB,
    /// Leg B's body box.
    BodyB,
}

impl Part {
    /// Snake-case name used in outputs and entity paths (`foot_a`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Part::FootA => "foot_a",
            Part::BodyA => "body_a",
            Part::FootB => "foot_b",
            Part::BodyB => "body_b",
        }
    }
}

/// An inter-leg pair of boxes: (part of leg A, part of leg B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Pair(pub Part, pub Part);

impl Pair {
    /// The four pairs tested, in the order of `docs/model.md`.
    pub const ALL: [Pair; 4] = [
        Pair(Part::FootA, Part::FootB),
        Pair(Part::FootA, Part::BodyB),
        Pair(Part::BodyA, Part::FootB),
        Pair(Part::BodyA, Part::BodyB),
    ];

    /// Name such as `body_a/foot_b`.
    pub fn name(&self) -> String {
        format!("{}/{}", self.0.name(), self.1.name())
    }
}

/// Boxes closer than this (cm) count as touching, i.e. interfering.
pub const TOUCH_TOLERANCE: f64 = 1e-9;

/// Separating-axis overlaps within this (cm) of zero are left to parry's
/// full test, so our own test only decides cases clearly away from contact.
const QUICK_SEPARATION_MARGIN: f64 = 1e-7;

/// An oriented box (cuboid) in frame {A}: centre and axes (the columns of
/// a rotation matrix), half-extents along the box's own axes (cm). Every
/// collision body of the robot is one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre in {A} (cm).
    pub centre: Vector3<f64>,
    /// The box's axes in {A}, as the columns of a rotation matrix.
    pub axes: Matrix3<f64>,
    /// Half-extents along the box's axes (cm).
    pub half_extents: Vector3<f64>,
}

impl Obb {
    /// The box of a foot whose frame {F} has its origin (the pivot) at
    /// `origin` and its axes as the columns of `axes`: centre (0, −h_f/2, 0)
    /// in {F}, half-extents (p/2, h_f/2, d_f/2) with h_f, d_f the robot's
    /// `collision.foot_height`, `collision.foot_depth`.
    pub fn foot(robot: &Robot, origin: &Vector3<f64>, axes: &Matrix3<f64>) -> Obb {
        let c = &robot.collision;
        let local = Vector3::new(0.0, -0.5 * c.foot_height, 0.0);
        Obb {
            centre: origin + axes * local,
            axes: *axes,
            half_extents: Vector3::new(
                0.5 * robot.geometry.p,
                0.5 * c.foot_height,
                0.5 * c.foot_depth,
            ),
        }
    }

    /// The box of a leg's body (the central body and the actuators): axes
    /// of the body frame (`axes`, its y column the body axis), from the foot
    /// pivot `origin` over the leg length `psi`: centre origin + (ψ/2)·y,
    /// half-extents (w_b/2, ψ/2, d_b/2) with w_b, d_b the robot's
    /// `collision.body_width`, `collision.body_depth`.
    #[inline]
    pub fn body(robot: &Robot, origin: &Vector3<f64>, axes: &Matrix3<f64>, psi: f64) -> Obb {
        let c = &robot.collision;
        Obb::body_with([0.5 * c.body_width, 0.5 * c.body_depth], origin, axes, psi)
    }

    /// [`Obb::body`] with the half-extents (x, z) of the body boxes given.
    #[inline]
    pub(crate) fn body_with(
        half_xz: [f64; 2],
        origin: &Vector3<f64>,
        axes: &Matrix3<f64>,
        psi: f64,
    ) -> Obb {
        let half = 0.5 * psi;
        let axis = axes.column(1);
        Obb {
            centre: Vector3::new(
                origin.x + half * axis[0],
                origin.y + half * axis[1],
                origin.z + half * axis[2],
            ),
            axes: *axes,
            half_extents: Vector3::new(half_xz[0], half, half_xz[1]),
        }
    }

    /// The box's pose as a parry isometry (centre, orientation).
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.centre), self.quaternion())
    }

    /// The box's orientation as a unit quaternion.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.axes))
    }

    /// Euclidean distance between the boxes (cm), 0 when they intersect
    /// (parry's `distance_cuboid_cuboid`).
    pub fn distance(&self, other: &Obb) -> f64 {
        let pos12 = self.isometry().inv_mul(&other.isometry());
        distance_cuboid_cuboid(
            &pos12,
            &Cuboid::new(self.half_extents),
            &Cuboid::new(other.half_extents),
        )
        .max(0.0)
    }

    /// Whether the two boxes intersect or touch.
    ///
    /// Touching is decided with a margin of [`TOUCH_TOLERANCE`]: boxes closer
    /// than that count as touching, so a posture exactly at contact is
    /// classified the same way whether its boxes come from the node pose or
    /// from the forward kinematics. The separating-axis test runs on the 15
    /// axes of the pair (6 face normals, 9 edge cross products), after a
    /// bounding-sphere rejection; boxes whose third axes are both exactly
    /// z_A (every box of a slice whose foot B is only turned about z_A) take
    /// its planar form, the z axis and four in-plane axes, which is exact
    /// for them. When the test decides by more than `1e-7` cm either way its
    /// answer is final; the rare pairs within that band of contact are
    /// decided by parry's `intersection_test_cuboid_cuboid`.
    pub fn intersects(&self, other: &Obb) -> bool {
        let gap = other.centre - self.centre;
        let ha = self.half_extents.add_scalar(TOUCH_TOLERANCE);
        let hb = other.half_extents;
        let planar = is_z_rotation(&self.axes) && is_z_rotation(&other.axes);
        if !planar {
            let reach =
                self.half_extents.norm() + other.half_extents.norm() + 2.0 * TOUCH_TOLERANCE;
            if gap.norm_squared() > reach * reach {
                return false;
            }
        } else {
            match sat_planar(&self.axes, &other.axes, &gap, &ha, &hb) {
                Sat::Separated => return false,
                Sat::Intersecting => return true,
                Sat::Undecided => {}
            }
        }
        // Other's axes and the centre gap in self's frame.
        let c = self.axes.tr_mul(&other.axes);
        let t = self.axes.tr_mul(&gap);
        match if planar {
            Sat::Undecided
        } else {
            sat_15(&c, &t, &ha, &hb)
        } {
            Sat::Separated => false,
            Sat::Intersecting => true,
            Sat::Undecided => {
                let rotation =
                    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c));
                let pos12 = Isometry3::from_parts(Translation3::from(t), rotation);
                intersection_test_cuboid_cuboid(&pos12, &Cuboid::new(ha), &Cuboid::new(hb))
            }
        }
    }
}

/// Outcome of [`sat_15`].
enum Sat {
    /// Some axis separates the boxes by more than the margin.
    Separated,
    /// Every axis overlaps by more than the margin.
    Intersecting,
    /// Some axis is within the margin of contact.
    Undecided,
}

/// Whether a rotation matrix is exactly a rotation about z (its third row
/// and column are exactly those of the identity).
#[inline]
fn is_z_rotation(m: &Matrix3<f64>) -> bool {
    m[(2, 2)] == 1.0 && m[(0, 2)] == 0.0 && m[(1, 2)] == 0.0 && m[(2, 0)] == 0.0 && m[(2, 1)] == 0.0
}

/// Judges one axis: `overlap` of the projections on an axis of squared
/// length `norm2` (the overlap along the unit axis is overlap/|L|).
#[inline]
fn judge_axis(overlap: f64, norm2: f64, undecided: &mut bool) -> bool {
    let margin = QUICK_SEPARATION_MARGIN;
    let clear = overlap * overlap > margin * margin * norm2;
    *undecided |= !clear;
    overlap < 0.0 && clear
}

/// [`sat_15`] for two boxes whose third axes are both z_A (every box of a
/// slice with foot B's z along z_A): the z axis and the four in-plane face
/// axes decide, all edge axes being among them or degenerate.
fn sat_planar(
    a: &Matrix3<f64>,
    b: &Matrix3<f64>,
    gap: &Vector3<f64>,
    ha: &Vector3<f64>,
    hb: &Vector3<f64>,
) -> Sat {
    let mut undecided = false;
    if judge_axis(ha[2] + hb[2] - gap.z.abs(), 1.0, &mut undecided) {
        return Sat::Separated;
    }
    // In-plane axes: a's columns 0, 1 and b's columns 0, 1 (unit, z = 0).
    let (ax, ay) = ([a[(0, 0)], a[(1, 0)]], [a[(0, 1)], a[(1, 1)]]);
    let (bx, by) = ([b[(0, 0)], b[(1, 0)]], [b[(0, 1)], b[(1, 1)]]);
    let dot = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
    let g = [gap.x, gap.y];
    for l in [ax, ay, bx, by] {
        let ra = ha[0] * dot(l, ax).abs() + ha[1] * dot(l, ay).abs();
        let rb = hb[0] * dot(l, bx).abs() + hb[1] * dot(l, by).abs();
        if judge_axis(ra + rb - dot(l, g).abs(), 1.0, &mut undecided) {
            return Sat::Separated;
        }
    }
    if undecided {
        Sat::Undecided
    } else {
        Sat::Intersecting
    }
}

/// The separating-axis test of two boxes, box b given in box a's frame
/// (rotation `c`, centre `t`), with half-extents `ha`, `hb`. On each axis L
/// (unit length) the projections overlap by ra + rb − |t·L|; the boxes are
/// disjoint iff some axis has a negative overlap. Edge axes whose edges are
/// parallel (|L| < 1e-6 before normalising) add nothing to the face axes and
/// are skipped.
fn sat_15(c: &Matrix3<f64>, t: &Vector3<f64>, ha: &Vector3<f64>, hb: &Vector3<f64>) -> Sat {
    let abs_c = c.abs();
    let margin = QUICK_SEPARATION_MARGIN;
    let mut undecided = false;
    // `overlap` on an axis of length `norm` (the overlap along the unit axis
    // is overlap / norm), compared without a square root.
    let mut judge = |overlap: f64, norm2: f64| -> Option<Sat> {
        let clear = overlap * overlap > margin * margin * norm2;
        if overlap < 0.0 && clear {
            Some(Sat::Separated)
        } else {
            undecided |= !clear;
            None
        }
    };
    for i in 0..3 {
        let rb = abs_c[(i, 0)] * hb[0] + abs_c[(i, 1)] * hb[1] + abs_c[(i, 2)] * hb[2];
        if let Some(s) = judge(ha[i] + rb - t[i].abs(), 1.0) {
            return s;
        }
    }
    for j in 0..3 {
        let ra = abs_c[(0, j)] * ha[0] + abs_c[(1, j)] * ha[1] + abs_c[(2, j)] * ha[2];
        let tb = c[(0, j)] * t[0] + c[(1, j)] * t[1] + c[(2, j)] * t[2];
        if let Some(s) = judge(ra + hb[j] - tb.abs(), 1.0) {
            return s;
        }
    }
    if c[(2, 2)] * c[(2, 2)] >= 1.0 - 1e-12 {
        // Parallel z axes: every edge axis is a face axis again or
        // degenerate (a_z × b_z), so the face axes decide.
        return if undecided {
            Sat::Undecided
        } else {
            Sat::Intersecting
        };
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            // L = a_i × b_j, |L|² = 1 − c_ij².
            let norm2 = (1.0 - c[(i, j)] * c[(i, j)]).max(0.0);
            if norm2 < 1e-12 {
                continue;
            }
            let ra = ha[i1] * abs_c[(i2, j)] + ha[i2] * abs_c[(i1, j)];
            let rb = hb[j1] * abs_c[(i, j2)] + hb[j2] * abs_c[(i, j1)];
            let tl = t[i2] * c[(i1, j)] - t[i1] * c[(i2, j)];
            if let Some(s) = judge(ra + rb - tl.abs(), norm2) {
                return s;
            }
        }
    }
    if undecided {
        Sat::Undecided
    } else {
        Sat::Intersecting
    }
}

/// The four collision boxes of a posture, in frame {A}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotBoxes {
    /// Foot A's box.
    pub foot_a: Obb,
    /// Leg A's body box.
    pub body_a: Obb,
    /// Foot B's box.
    pub foot_b: Obb,
    /// Leg B's body box.
    pub body_b: Obb,
}

impl RobotBoxes {
    /// Boxes of posture `q`, computing foot B's pose by forward kinematics.
    pub fn new(robot: &Robot, q: &Posture) -> Self {
        RobotBoxes::with_foot_b(robot, &forward(robot, q), q)
    }

    /// Boxes of posture `q` whose foot B pose `foot_b` is already known (the
    /// node pose in the workspace engine).
    pub fn with_foot_b(robot: &Robot, foot_b: &Pose, q: &Posture) -> Self {
        let origin = Vector3::zeros();
        let b_origin = foot_b.translation.vector;
        let b_axes = foot_b.rotation.matrix();
        RobotBoxes {
            foot_a: Obb::foot(robot, &origin, &Matrix3::identity()),
            body_a: Obb::body(robot, &origin, &z_rotation(q.phi1_a), q.psi_a),
            foot_b: Obb::foot(robot, &b_origin, b_axes),
            body_b: Obb::body(robot, &b_origin, &(b_axes * z_rotation(q.phi1_b)), q.psi_b),
        }
    }

    /// The box of a part.
    pub fn part(&self, part: Part) -> &Obb {
        match part {
            Part::FootA => &self.foot_a,
            Part::BodyA => &self.body_a,
            Part::FootB => &self.foot_b,
            Part::BodyB => &self.body_b,
        }
    }

    /// True when any inter-leg pair intersects (stops at the first).
    pub fn legs_interfere(&self) -> bool {
        Pair::ALL
            .iter()
            .any(|pair| self.part(pair.0).intersects(self.part(pair.1)))
    }

    /// Full report: intersecting pairs, separation of every pair, nearest pair.
    pub fn report(&self) -> InterferenceReport {
        let mut separations = [0.0; 4];
        let mut intersecting = Vec::new();
        for (i, pair) in Pair::ALL.iter().enumerate() {
            let (a, b) = (self.part(pair.0), self.part(pair.1));
            if a.intersects(b) {
                intersecting.push(*pair);
            } else {
                separations[i] = a.distance(b);
            }
        }
        let nearest = (0..4)
            .min_by(|&i, &j| separations[i].total_cmp(&separations[j]))
            .expect("four pairs");
        InterferenceReport {
            min_separation: if intersecting.is_empty() {
                separations[nearest]
            } else {
                0.0
            },
            nearest_pair: intersecting.first().copied().unwrap_or(Pair::ALL[nearest]),
            intersecting,
            separations,
        }
    }
}

/// Rz(angle) as a matrix.
fn z_rotation(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    z_rotation_sc(s, c)
}

/// Rz from its sine and cosine.
#[inline]
pub(crate) fn z_rotation_sc(s: f64, c: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Result of the interference test of one posture.
#[derive(Debug, Clone, PartialEq)]
pub struct InterferenceReport {
    /// Pairs whose boxes intersect or touch, in the order of [`Pair::ALL`].
    pub intersecting: Vec<Pair>,
    /// Separation distance of each pair of [`Pair::ALL`] (cm), 0 when intersecting.
    pub separations: [f64; 4],
    /// Smallest separation over the four pairs (cm), 0 when any intersects.
    pub min_separation: f64,
    /// The first intersecting pair, or the pair at the smallest separation.
    pub nearest_pair: Pair,
}

impl InterferenceReport {
    /// True when the legs interfere.
    pub fn interferes(&self) -> bool {
        !self.intersecting.is_empty()
    }
}
