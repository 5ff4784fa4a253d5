//! Beam faces and footholds: where a foot can stand on the structure.
//!
//! A beam's faces are `+x −x +y −y +z −z` of its own axes; a face's
//! in-plane axes (u, v) are (y, z) for ±x, (z, x) for ±y, (x, y) for ±z,
//! and a point on it is given by `at = [u, v]` (cm) from the face's
//! centre. A foot on a face: its y axis is the face's outward normal n,
//! its x axis cos(yaw)·u + sin(yaw)·(n × u), its origin (the foot pivot)
//! `foot_height` above the face point, and its whole sole on the face. On
//! a +y face of a beam along x, yaw 0 puts the leg's plane across the
//! beam; the paper's foot A stands at yaw 90°.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{Error, Result};
use crate::kinematics::Pose;
use crate::robot::Robot;
use crate::structure::Beam;

/// How far (cm) a sole's corner may pass a face's edge and still count
/// as on the face.
const ON_FACE_TOLERANCE: f64 = 1e-6;

/// One of a beam's six faces, named by its outward normal in the beam's
/// own axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Face {
    /// Normal +x.
    PosX,
    /// Normal −x.
    NegX,
    /// Normal +y.
    PosY,
    /// Normal −y.
    NegY,
    /// Normal +z.
    PosZ,
    /// Normal −z.
    NegZ,
}

impl Face {
    /// Every face, in the order `+x −x +y −y +z −z`.
    pub const ALL: [Face; 6] = [
        Face::PosX,
        Face::NegX,
        Face::PosY,
        Face::NegY,
        Face::PosZ,
        Face::NegZ,
    ];

    /// The face's name: `+x` … `-z`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Face::PosX => "+x",
            Face::NegX => "-x",
            Face::PosY => "+y",
            Face::NegY => "-y",
            Face::PosZ => "+z",
            Face::NegZ => "-z",
        }
    }

    /// The index of the normal's axis (0 = x) and its sign.
    fn axis(self) -> (usize, f64) {
        match self {
            Face::PosX => (0, 1.0),
            Face::NegX => (0, -1.0),
            Face::PosY => (1, 1.0),
            Face::NegY => (1, -1.0),
            Face::PosZ => (2, 1.0),
            Face::NegZ => (2, -1.0),
        }
    }
}

impl fmt::Display for Face {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Face {
    type Err = String;

    /// `+x`, `-x` (or `−x`), … ; `x` alone is `+x`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let t = s.trim().replace('−', "-");
        Face::ALL
            .into_iter()
            .find(|f| f.name() == t || f.name() == format!("+{t}"))
            .ok_or_else(|| format!("`{s}` is not a face: one of +x -x +y -y +z -z"))
    }
}

/// A face of a beam in the world: its centre, outward normal n and
/// in-plane axes (u, v), unit vectors, and its half sizes along u and v
/// (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceFrame {
    /// The face's centre (cm).
    pub centre: Vector3<f64>,
    /// The outward unit normal.
    pub normal: Vector3<f64>,
    /// The first in-plane axis.
    pub u: Vector3<f64>,
    /// The second in-plane axis.
    pub v: Vector3<f64>,
    /// Half sizes of the face along u and v (cm).
    pub half: [f64; 2],
}

impl FaceFrame {
    /// The frame of `face` of `beam`.
    pub fn of(beam: &Beam, face: Face) -> FaceFrame {
        let (i, sign) = face.axis();
        let (iu, iv) = ((i + 1) % 3, (i + 2) % 3);
        let axes = beam.rotation.matrix();
        let axis = |k: usize| -> Vector3<f64> { axes.column(k).into() };
        let normal = axis(i) * sign;
        FaceFrame {
            centre: beam.centre + normal * (0.5 * beam.size[i]),
            normal,
            u: axis(iu),
            v: axis(iv),
            half: [0.5 * beam.size[iu], 0.5 * beam.size[iv]],
        }
    }

    /// The point at `at` = [u, v] (cm from the centre).
    pub(crate) fn point(&self, at: [f64; 2]) -> Vector3<f64> {
        self.centre + self.u * at[0] + self.v * at[1]
    }

    /// Whether the point `p` of the face's plane lies on the face (within
    /// 1e-6 cm of its edges).
    pub(crate) fn holds(&self, p: &Vector3<f64>) -> bool {
        let d = p - self.centre;
        d.dot(&self.u).abs() <= self.half[0] + ON_FACE_TOLERANCE
            && d.dot(&self.v).abs() <= self.half[1] + ON_FACE_TOLERANCE
    }
}

/// A place for a foot: a face of a beam, a point on it and the foot's yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foothold {
    /// Index of the beam in the structure's list.
    pub beam: usize,
    /// The face.
    pub face: Face,
    /// The point of the face under the foot pivot: [u, v] from the face's
    /// centre (cm).
    pub at: [f64; 2],
    /// The foot's yaw about the normal, from u towards n × u (degrees).
    pub yaw_deg: f64,
}

impl Foothold {
    /// The foot's frame in the world for this foothold on `beams` (see
    /// the module docs): the pose of the foot pivot and the foot's axes.
    pub fn pose(&self, robot: &Robot, beams: &[Beam]) -> Pose {
        let f = FaceFrame::of(&beams[self.beam], self.face);
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        let x = f.u * c + f.normal.cross(&f.u) * s;
        let y = f.normal;
        let z = x.cross(&y);
        let origin = f.point(self.at) + y * robot.collision.foot_height;
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Pose::from_parts(origin.into(), r)
    }

    /// Whether the foot's whole sole (p × foot_depth, its four corners)
    /// lies on the face.
    pub(crate) fn sole_on_face(&self, robot: &Robot, beams: &[Beam]) -> bool {
        let f = FaceFrame::of(&beams[self.beam], self.face);
        let pose = self.pose(robot, beams);
        let r = pose.rotation.matrix();
        let (x, z): (Vector3<f64>, Vector3<f64>) = (r.column(0).into(), r.column(2).into());
        let (hx, hz) = (0.5 * robot.geometry.p, 0.5 * robot.collision.foot_depth);
        let centre = f.point(self.at);
        [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
            .iter()
            .all(|(a, b)| f.holds(&(centre + x * (a * hx) + z * (b * hz))))
    }

    /// A total order of footholds (beam, face, then the bits of u, v and
    /// the yaw): which of two footholds holds in their pair's test.
    pub(crate) fn order_key(&self) -> (usize, Face, u64, u64, u64) {
        let bits = |v: f64| (v + 0.0).to_bits();
        (
            self.beam,
            self.face,
            bits(self.at[0]),
            bits(self.at[1]),
            bits(self.yaw_deg),
        )
    }

    /// A label such as `beam 2 +y (10.0, 0.0) yaw 90°`.
    pub fn label(&self, beams: &[Beam]) -> String {
        format!(
            "{} {} ({:.1}, {:.1}) yaw {:.0}°",
            beams[self.beam].name, self.face, self.at[0], self.at[1], self.yaw_deg
        )
    }
}

/// How the candidate footholds of a face are laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Lattice {
    /// Spacing of the points along u and v (cm, > 0), from the face's centre.
    pub spacing: f64,
    /// Step of the yaws, from 0 (degrees, in (0, 360]); magnets allow any
    /// yaw, a larger step restricts them.
    pub yaw_step_deg: f64,
}

impl Default for Lattice {
    /// Points 5 cm apart, yaws 90° apart.
    fn default() -> Self {
        Lattice {
            spacing: 5.0,
            yaw_step_deg: 90.0,
        }
    }
}

impl Lattice {
    /// Checks the options; the error names the field and the value.
    pub(crate) fn validate(&self) -> Result<()> {
        if !(self.spacing.is_finite() && self.spacing > 0.0) {
            return Err(Error::invalid(
                "spacing",
                format!("{} cm: a positive length", self.spacing),
            ));
        }
        let y = self.yaw_step_deg;
        if !(y.is_finite() && y > 0.0 && y <= 360.0) {
            return Err(Error::invalid(
                "yaw_step_deg",
                format!("{y}°: an angle in (0, 360]"),
            ));
        }
        Ok(())
    }

    /// n: the values k·spacing within [−half, half] are those of |k| ≤ n.
    fn reach(&self, half: f64) -> i64 {
        (half / self.spacing + 1e-9).floor() as i64
    }

    /// The values k·spacing within [−half, half].
    fn points(&self, half: f64) -> Vec<f64> {
        let n = self.reach(half);
        (-n..=n).map(|k| k as f64 * self.spacing).collect()
    }

    /// Every foothold of the lattice on the colliding beams' faces whose
    /// sole lies wholly on its face, beam by beam, face by face.
    pub(crate) fn footholds(&self, robot: &Robot, beams: &[Beam]) -> Vec<Foothold> {
        (0..beams.len())
            .filter(|&b| beams[b].collide)
            .flat_map(|b| self.footholds_on(robot, beams, b))
            .collect()
    }

    /// The footholds of [`Lattice::footholds`] on beam `b` alone (none
    /// on a beam that does not collide), face by face.
    pub(crate) fn footholds_on(&self, robot: &Robot, beams: &[Beam], b: usize) -> Vec<Foothold> {
        let mut out = Vec::new();
        if !beams[b].collide {
            return out;
        }
        for face in Face::ALL {
            let f = FaceFrame::of(&beams[b], face);
            for u in self.points(f.half[0]) {
                for v in self.points(f.half[1]) {
                    for k in 0..self.yaws() {
                        let h = Foothold {
                            beam: b,
                            face,
                            at: [u, v],
                            yaw_deg: k as f64 * self.yaw_step_deg,
                        };
                        if h.sole_on_face(robot, beams) {
                            out.push(h);
                        }
                    }
                }
            }
        }
        out
    }

    /// The yaws per point: 360° over the step, at least 1.
    fn yaws(&self) -> usize {
        (360.0 / self.yaw_step_deg).round().max(1.0) as usize
    }

    /// An upper bound on the lattice's footholds on the colliding beams
    /// (points × yaws on every face, before the sole test), counted
    /// without making them: what a climb may have to hold.
    pub(crate) fn count_bound(&self, beams: &[Beam]) -> f64 {
        let along = |half: f64| 2.0 * self.reach(half) as f64 + 1.0;
        let per_beam = |b: &Beam| -> f64 {
            Face::ALL
                .iter()
                .map(|&face| {
                    let f = FaceFrame::of(b, face);
                    along(f.half[0]) * along(f.half[1])
                })
                .sum()
        };
        let points: f64 = beams.iter().filter(|b| b.collide).map(per_beam).sum();
        points * self.yaws() as f64
    }
}
