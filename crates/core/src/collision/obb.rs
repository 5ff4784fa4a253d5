//! Oriented boxes and their tests: intersection (touching counts, for the
//! robot's own pairs), penetration depth (for obstacles), distance.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::details::{distance_cuboid_cuboid, intersection_test_cuboid_cuboid};
use parry3d_f64::shape::Cuboid;

use crate::robot::Robot;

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
    pub(crate) fn body(robot: &Robot, origin: &Vector3<f64>, axes: &Matrix3<f64>, psi: f64) -> Obb {
        let c = &robot.collision;
        Obb::body_with([0.5 * c.body_width, 0.5 * c.body_depth], origin, axes, psi)
    }

    /// The hip box: axes of the hip frame {H} (`axes`: x along the hip link
    /// from HA to HB, y along hip axis A), from hip pivot A at `ha`: centre
    /// ha + (t/2)·x, half-extents (t/2, h_h/2, d_h/2) with h_h, d_h the
    /// robot's `collision.hip_height`, `collision.hip_depth`.
    pub(crate) fn hip(robot: &Robot, ha: &Vector3<f64>, axes: &Matrix3<f64>) -> Obb {
        let c = &robot.collision;
        let half = 0.5 * robot.geometry.t;
        Obb {
            centre: ha + axes.column(0) * half,
            axes: *axes,
            half_extents: Vector3::new(half, 0.5 * c.hip_height, 0.5 * c.hip_depth),
        }
    }

    /// A box of the structure: centre, full size along its axes, axes (cm).
    pub(crate) fn cuboid(centre: &Vector3<f64>, size: &Vector3<f64>, axes: &Matrix3<f64>) -> Obb {
        Obb {
            centre: *centre,
            axes: *axes,
            half_extents: size * 0.5,
        }
    }

    /// Radius of the sphere about the centre that encloses the box (cm).
    pub(crate) fn bounding_radius(&self) -> f64 {
        self.half_extents.norm()
    }

    /// Distance (cm) from a point to the box, 0 inside it.
    pub(crate) fn distance_to_point(&self, point: &Vector3<f64>) -> f64 {
        let local = self.axes.tr_mul(&(point - self.centre));
        let outside = local.abs() - self.half_extents;
        outside.map(|v| v.max(0.0)).norm()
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
    pub(crate) fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.centre), self.quaternion())
    }

    /// The box's orientation as a unit quaternion.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.axes))
    }

    /// Euclidean distance between the boxes (cm), 0 when they intersect
    /// (parry's `distance_cuboid_cuboid`).
    pub(crate) fn distance(&self, other: &Obb) -> f64 {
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
    pub(crate) fn intersects(&self, other: &Obb) -> bool {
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

impl Obb {
    /// Whether the boxes overlap by more than `depth` (cm) along every
    /// separating axis: the penetration depth — the shortest translation
    /// that separates them — exceeds `depth`. Boxes in flush contact (a foot
    /// standing on a beam's face) or apart do not penetrate. Exact up to
    /// rounding, which `depth` (≫ 1e-12 cm) absorbs: no fallback is needed.
    pub fn penetrates(&self, other: &Obb, depth: f64) -> bool {
        self.min_overlap(other, depth) > depth
    }

    /// The penetration depth of the boxes (cm): the smallest overlap of
    /// their projections over the separating axes (15, or the planar 5 when
    /// both turn about z_A only); negative when some axis separates them
    /// (then it is not their distance). The scan stops early once an axis
    /// overlaps by `stop` or less.
    pub(crate) fn min_overlap(&self, other: &Obb, stop: f64) -> f64 {
        let gap = other.centre - self.centre;
        let reach = self.bounding_radius() + other.bounding_radius();
        let d2 = gap.norm_squared();
        if d2 > reach * reach {
            // Farther apart than their bounding spheres: the gap along the
            // centre line bounds the overlap from above.
            return reach - d2.sqrt();
        }
        let (ha, hb) = (&self.half_extents, &other.half_extents);
        let mut least = f64::INFINITY;
        let mut judge = |overlap: f64| {
            least = least.min(overlap);
            least <= stop
        };
        if is_z_rotation(&self.axes) && is_z_rotation(&other.axes) {
            if judge(ha[2] + hb[2] - gap.z.abs()) {
                return least;
            }
            for k in 0..4 {
                let l = if k < 2 {
                    self.axes.column(k)
                } else {
                    other.axes.column(k - 2)
                };
                let ra = ha[0] * l.dot(&self.axes.column(0)).abs()
                    + ha[1] * l.dot(&self.axes.column(1)).abs();
                let rb = hb[0] * l.dot(&other.axes.column(0)).abs()
                    + hb[1] * l.dot(&other.axes.column(1)).abs();
                if judge(ra + rb - l.dot(&gap).abs()) {
                    return least;
                }
            }
            return least;
        }
        let c = self.axes.tr_mul(&other.axes);
        let t = self.axes.tr_mul(&gap);
        let abs_c = c.abs();
        for i in 0..3 {
            let rb = abs_c[(i, 0)] * hb[0] + abs_c[(i, 1)] * hb[1] + abs_c[(i, 2)] * hb[2];
            if judge(ha[i] + rb - t[i].abs()) {
                return least;
            }
        }
        for j in 0..3 {
            let ra = abs_c[(0, j)] * ha[0] + abs_c[(1, j)] * ha[1] + abs_c[(2, j)] * ha[2];
            let tb = c[(0, j)] * t[0] + c[(1, j)] * t[1] + c[(2, j)] * t[2];
            if judge(ra + hb[j] - tb.abs()) {
                return least;
            }
        }
        for i in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            for j in 0..3 {
                let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
                // L = a_i × b_j, |L|² = 1 − c_ij²; parallel edges add nothing.
                let norm2 = 1.0 - c[(i, j)] * c[(i, j)];
                if norm2 < 1e-12 {
                    continue;
                }
                let ra = ha[i1] * abs_c[(i2, j)] + ha[i2] * abs_c[(i1, j)];
                let rb = hb[j1] * abs_c[(i, j2)] + hb[j2] * abs_c[(i, j1)];
                let tl = t[i2] * c[(i1, j)] - t[i1] * c[(i2, j)];
                if judge((ra + rb - tl.abs()) / norm2.sqrt()) {
                    return least;
                }
            }
        }
        least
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

/// Rz(angle) as a matrix.
pub(crate) fn z_rotation(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    z_rotation_sc(s, c)
}

/// Rz from its sine and cosine.
#[inline]
pub(crate) fn z_rotation_sc(s: f64, c: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
