//! The climbed structure as an obstacle (paper Fig. 7, `docs/model.md`,
//! "The structure as an obstacle"): beams are cuboids in frame {A}; every box of
//! the robot (both feet, both bodies, the hip) is tested against every
//! colliding beam. A box collides with a beam when they overlap by more than
//! [`PENETRATION_DEPTH`]: a foot whose sole lies flush on a beam's face
//! stands on it, penetration always counts. Any number of beams: every
//! query goes through the broad phase (`broad_phase.rs`), a BVH over the
//! beams, and visits only the beams near the box or point asked about.

mod broad_phase;

use nalgebra::{Rotation3, Vector3};

use broad_phase::BeamTree;

use crate::collision::{Obb, Part, RobotBoxes};
use crate::error::{Error, Result};
use crate::statics::Support;

/// τ (cm): a robot box collides with a beam when their penetration depth
/// exceeds this. Far above rounding (1e-12 cm), far below any real overlap.
pub const PENETRATION_DEPTH: f64 = 1e-6;

/// The largest size or coordinate (cm) a structure may have: 10 km, far
/// beyond any bridge, far below where f64 loses the robot's millimetres.
pub const MAX_COORDINATE_CM: f64 = 1e6;

/// `v` (cm) finite and within ±[`MAX_COORDINATE_CM`]; the error names
/// `field`.
pub(crate) fn coordinate(field: &str, v: f64) -> Result<f64> {
    if !v.is_finite() {
        return Err(Error::invalid(field, format!("{v} is not a finite number")));
    }
    if v.abs() > MAX_COORDINATE_CM {
        return Err(Error::invalid(
            field,
            format!("{v} cm is beyond ±{MAX_COORDINATE_CM} cm (10 km)"),
        ));
    }
    Ok(v)
}

/// An error naming `key` when two of `names` are equal.
pub(crate) fn unique_names<'a>(
    names: impl IntoIterator<Item = &'a str>,
    key: impl Fn(usize) -> String,
) -> Result<()> {
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for (i, name) in names.into_iter().enumerate() {
        if let Some(first) = seen.insert(name, i) {
            return Err(Error::invalid(
                key(i),
                format!("the name `{name}` is already that of entry {first}: names must be unique"),
            ));
        }
    }
    Ok(())
}

/// A beam of the climbed structure: a cuboid in frame {A}.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// Label (scene files: `name`, default `beam<k>`).
    pub name: String,
    /// Centre in {A} (cm).
    pub centre: Vector3<f64>,
    /// Full size along the beam's own axes (cm).
    pub size: Vector3<f64>,
    /// Orientation in {A}.
    pub rotation: Rotation3<f64>,
    /// Whether the robot collides with it (`collide = false`: drawn only).
    pub collide: bool,
    /// Whether foot A stands on it.
    pub support: bool,
}

impl Beam {
    /// The beam as a box.
    pub fn obb(&self) -> Obb {
        Obb::cuboid(&self.centre, &self.size, self.rotation.matrix())
    }
}

/// The beams of a climbed structure in its own (world) frame, with their
/// broad phase: dereferences to the beams' slice, in the file's order.
#[derive(Debug, Clone, Default)]
pub struct BeamSet {
    beams: Vec<Beam>,
    /// Each beam as a box (`Beam::obb`), made once.
    boxes: Vec<Obb>,
    tree: BeamTree,
    /// Gravity in the world frame (m/s²), `None` for none.
    gravity: Option<Vector3<f64>>,
}

impl PartialEq for BeamSet {
    /// The same beams in the same order, under the same gravity.
    fn eq(&self, other: &Self) -> bool {
        self.beams == other.beams && self.gravity == other.gravity
    }
}

impl std::ops::Deref for BeamSet {
    type Target = [Beam];
    fn deref(&self) -> &[Beam] {
        &self.beams
    }
}

impl<'a> IntoIterator for &'a BeamSet {
    type Item = &'a Beam;
    type IntoIter = std::slice::Iter<'a, Beam>;
    fn into_iter(self) -> Self::IntoIter {
        self.beams.iter()
    }
}

impl BeamSet {
    /// The set of `beams` (indices as in the list).
    pub fn new(beams: Vec<Beam>) -> Self {
        let boxes: Vec<Obb> = beams.iter().map(Beam::obb).collect();
        BeamSet {
            tree: BeamTree::new(&boxes),
            beams,
            boxes,
            gravity: None,
        }
    }

    /// The same beams under gravity `g` (m/s², world frame; `None`: none).
    pub fn with_gravity(mut self, g: Option<Vector3<f64>>) -> Self {
        self.gravity = g;
        self
    }

    /// Gravity in the world frame (m/s²), if any.
    pub fn gravity(&self) -> Option<Vector3<f64>> {
        self.gravity
    }

    /// Beam `k` as a box (world frame).
    pub(crate) fn obb(&self, k: usize) -> &Obb {
        &self.boxes[k]
    }

    /// The indices, ascending, of the beams (colliding or not) within
    /// `radius` (cm) of the world point `point`: exactly those whose box is
    /// at most `radius` from it.
    pub(crate) fn near(&self, point: &Vector3<f64>, radius: f64) -> Vec<u32> {
        let mut out = Vec::new();
        let keep = |k: usize| self.boxes[k].distance_to_point(point) <= radius;
        self.tree.near_into(point, radius, keep, &mut out);
        out
    }

    /// The indices, ascending, of the beams (colliding or not) whose
    /// bounding box meets that of `b` (world frame): a superset of those
    /// `b` meets.
    pub(crate) fn touching(&self, b: &Obb) -> Vec<u32> {
        self.tree.touching(b).into_vec()
    }

    /// The indices, ascending, of the colliding beams that box `b` (world
    /// frame) penetrates beyond τ ([`PENETRATION_DEPTH`]).
    pub(crate) fn penetrated_by(&self, b: &Obb) -> Vec<u32> {
        self.tree
            .touching(b)
            .into_iter()
            .filter(|&k| {
                let k = k as usize;
                self.beams[k].collide && b.penetrates(&self.boxes[k], PENETRATION_DEPTH)
            })
            .collect()
    }
}

/// A box of the robot penetrating a beam.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamHit {
    /// The robot's box.
    pub part: Part,
    /// Index of the beam in `Structure::beams`.
    pub beam: usize,
    /// The beam's name.
    pub name: String,
}

impl BeamHit {
    /// Name such as `hip/beam 2`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.part.name(), self.name)
    }
}

/// The obstacles a workspace is computed against: the colliding beams of a
/// scene (none for the robot alone), in frame {A}, with their broad phase.
#[derive(Debug, Clone, Default)]
pub struct Structure {
    beams: Vec<(String, Obb)>,
    tree: BeamTree,
    /// Gravity in {A} with the robot's statics parameters, when the
    /// postures must also hold under gravity (the fifth constraint).
    support: Option<Support>,
    /// Under gravity, whether the postures must also hold with foot B as
    /// the support (both feet on faces: between two steps of a climb).
    both_feet: bool,
}

impl PartialEq for Structure {
    /// The same beams (names and boxes) in the same order; the tree
    /// follows from them.
    fn eq(&self, other: &Self) -> bool {
        self.beams == other.beams
            && self.support == other.support
            && self.both_feet == other.both_feet
    }
}

impl Structure {
    /// No obstacles: the robot alone, as in the paper's figures.
    pub fn none() -> Self {
        Structure::default()
    }

    /// The same beams with gravity `support` (in this structure's frame
    /// {A}), or without gravity for `None`: every posture tested against
    /// the structure must then also hold statically.
    pub fn with_support(mut self, support: Option<Support>) -> Self {
        self.support = support;
        self
    }

    /// Gravity in {A} with the robot's statics parameters, if postures must
    /// hold under it.
    pub fn support(&self) -> Option<&Support> {
        self.support.as_ref()
    }

    /// The same structure whose postures must, under gravity, also hold
    /// with foot B as the support (both feet on faces).
    pub fn with_both_feet(mut self) -> Self {
        self.both_feet = true;
        self
    }

    /// Whether, under gravity, postures must also hold on foot B.
    pub(crate) fn both_feet(&self) -> bool {
        self.both_feet
    }

    /// Whether posture `q` of `robot` holds under this structure's gravity
    /// (k* ≥ the safety factor; with [`Structure::both_feet`] on either
    /// foot); always true without gravity.
    pub(crate) fn holds(
        &self,
        robot: &crate::robot::Robot,
        q: &crate::kinematics::Posture,
    ) -> bool {
        self.support.as_ref().is_none_or(|s| {
            s.holds(robot, q)
                && (!self.both_feet
                    || s.on_foot_b(crate::kinematics::forward(robot, q).rotation.matrix())
                        .holds(robot, &q.swapped()))
        })
    }

    /// The colliding beams of `beams`. Errors when foot A's box
    /// penetrates one (foot A must stand on the structure, not in it) —
    /// `foot_a` is its box.
    pub fn new(beams: &[Beam], foot_a: &Obb) -> Result<Self> {
        let structure = Structure::of_boxes(
            beams
                .iter()
                .filter(|b| b.collide)
                .map(|b| (b.name.clone(), b.obb()))
                .collect(),
        );
        if let Some(k) = structure.penetrated_by(foot_a) {
            let (name, _) = &structure.beams[k];
            let index = beams.iter().position(|b| b.collide && &b.name == name);
            return Err(Error::invalid(
                format!("beam[{}]", index.unwrap_or(k)),
                format!(
                    "`{name}` holds foot A's box inside it: foot A must stand on a beam's face (its sole is the plane y = −foot_height of frame A)"
                ),
            ));
        }
        Ok(structure)
    }

    /// The structure of the named boxes `beams` (all colliding), in their
    /// order.
    pub(crate) fn of_boxes(beams: Vec<(String, Obb)>) -> Self {
        let tree = BeamTree::new(beams.iter().map(|(_, b)| b));
        Structure {
            beams,
            tree,
            support: None,
            both_feet: false,
        }
    }

    /// The indices, ascending, of the beams within `radius` (cm) of
    /// `point` (a point of {A}): exactly the beams `b` with
    /// `b.distance_to_point(point) <= radius`.
    pub(crate) fn near(&self, point: &Vector3<f64>, radius: f64) -> Vec<u32> {
        let mut out = Vec::new();
        self.near_into(point, radius, &mut out);
        out
    }

    /// [`Structure::near`] pushed onto `out`.
    pub(crate) fn near_into(&self, point: &Vector3<f64>, radius: f64, out: &mut impl Extend<u32>) {
        let keep = |k: usize| self.beams[k].1.distance_to_point(point) <= radius;
        self.tree.near_into(point, radius, keep, out);
    }

    /// The first beam (lowest index) that box `b` penetrates beyond τ
    /// ([`PENETRATION_DEPTH`]).
    pub(crate) fn penetrated_by(&self, b: &Obb) -> Option<usize> {
        self.tree
            .touching(b)
            .into_iter()
            .map(|k| k as usize)
            .find(|&k| b.penetrates(&self.beams[k].1, PENETRATION_DEPTH))
    }

    /// True when there is no colliding beam.
    pub fn is_empty(&self) -> bool {
        self.beams.is_empty()
    }

    /// Number of colliding beams.
    pub fn len(&self) -> usize {
        self.beams.len()
    }

    /// The colliding beams: name and box, in the scene's order.
    pub(crate) fn beams(&self) -> &[(String, Obb)] {
        &self.beams
    }

    /// Every (robot box, beam) that penetrates, in the order of
    /// [`Part::ALL`] then beams: the reference test (the workspace kernel
    /// applies the same [`Obb::penetrates`] after bounding-volume rejections).
    pub(crate) fn hits(&self, boxes: &RobotBoxes) -> Vec<BeamHit> {
        let mut hits = Vec::new();
        for part in Part::ALL {
            let b = boxes.part(part);
            for k in self.tree.touching(b) {
                let (name, beam) = &self.beams[k as usize];
                if b.penetrates(beam, PENETRATION_DEPTH) {
                    hits.push(BeamHit {
                        part,
                        beam: k as usize,
                        name: name.clone(),
                    });
                }
            }
        }
        hits
    }
}

/// Where a foot stands flush on a beam: its sole on one of the beam's faces.
#[derive(Debug, Clone, PartialEq)]
pub struct Footing {
    /// Index of the beam in `Structure::beams`.
    pub beam: usize,
    /// The face's outward unit normal in {A}: the foot's y axis, the
    /// direction it leaves the face along.
    pub normal: Vector3<f64>,
}

/// How far (cm) a sole may be from a face's plane, and how far its
/// normal's direction cosine from 1, to count as flush on it.
const FLUSH_TOLERANCE: f64 = 1e-6;

impl Structure {
    /// The beam face that the foot box `foot` (an [`Obb::foot`]: its sole
    /// is its −y face) stands flush on: the foot's y axis is the face's
    /// outward normal, the sole lies in the face's plane (within 1e-6 cm)
    /// and the sole's centre on the face. `None` when it stands on none.
    pub(crate) fn footing(&self, foot: &Obb) -> Option<Footing> {
        let normal: Vector3<f64> = foot.axes.column(1).into();
        let sole = foot.centre - foot.half_extents.y * normal;
        let mut reach = *foot;
        reach.half_extents.add_scalar_mut(FLUSH_TOLERANCE);
        self.tree.touching(&reach).into_iter().find_map(|k| {
            let (k, beam) = (k as usize, &self.beams[k as usize].1);
            (0..3).find_map(|i| {
                let axis: Vector3<f64> = beam.axes.column(i).into();
                let side = axis.dot(&normal);
                if (side.abs() - 1.0).abs() > FLUSH_TOLERANCE {
                    return None;
                }
                let outward = axis * side.signum();
                let face = beam.centre + outward * beam.half_extents[i];
                let offset = sole - face;
                let on_plane = offset.dot(&outward).abs() <= FLUSH_TOLERANCE;
                let inside = (0..3).filter(|&j| j != i).all(|j| {
                    let a: Vector3<f64> = beam.axes.column(j).into();
                    offset.dot(&a).abs() <= beam.half_extents[j] + FLUSH_TOLERANCE
                });
                (on_plane && inside).then_some(Footing {
                    beam: k,
                    normal: outward,
                })
            })
        })
    }
}

impl Beam {
    /// The beam as plain JSON (name, centre, size, rotation rows, collide,
    /// support): its identity in cache keys and sweep hashes (every field,
    /// by destructuring).
    pub(crate) fn identity(&self) -> serde_json::Value {
        let Beam {
            name,
            centre,
            size,
            rotation,
            collide,
            support,
        } = self;
        let (centre, size): ([f64; 3], [f64; 3]) = ((*centre).into(), (*size).into());
        let rows: [[f64; 3]; 3] = rotation.matrix().transpose().into();
        serde_json::json!({
            "name": name,
            "centre": centre,
            "size": size,
            "rotation": rows,
            "collide": collide,
            "support": support,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;
    use nalgebra::Matrix3;

    /// Example 2's beams: beam 1 under foot A (top face y = −2), beam 2
    /// upright at x ∈ [67, 77].
    fn example2() -> Structure {
        let robot = Robot::default();
        let foot_a = Obb::foot(&robot, &Vector3::zeros(), &Matrix3::identity());
        let beams = crate::scene::Scene::example(2).unwrap().slice.beams;
        Structure::new(&beams, &foot_a).unwrap()
    }

    fn foot(p: [f64; 3], rz_deg: f64) -> Obb {
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), rz_deg.to_radians());
        Obb::foot(&Robot::default(), &p.into(), r.matrix())
    }

    #[test]
    fn a_foot_on_a_face_stands_on_it_and_leaves_along_its_normal() {
        let s = example2();
        let top = s.footing(&foot([40.0, 0.0, 0.0], 0.0)).unwrap();
        assert_eq!(top.beam, 0);
        assert!((top.normal - Vector3::y()).norm() < 1e-12);
        // Rz(90°) turns the foot's y axis to −x: beam 2's face at x = 67.
        let side = s.footing(&foot([65.0, 40.0, 0.0], 90.0)).unwrap();
        assert_eq!(side.beam, 1);
        assert!((side.normal + Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn a_foot_above_a_face_or_off_it_or_turned_does_not_stand_on_it() {
        let s = example2();
        assert_eq!(s.footing(&foot([40.0, 0.5, 0.0], 0.0)), None);
        assert_eq!(
            s.footing(&foot([90.0, 0.0, 0.0], 0.0)),
            None,
            "past the beam's end"
        );
        assert_eq!(s.footing(&foot([40.0, 0.0, 0.0], 30.0)), None, "tilted");
        assert_eq!(
            s.footing(&foot([65.0, 40.0, 0.0], -90.0)),
            None,
            "facing the beam"
        );
    }
}
