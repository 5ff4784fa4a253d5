//! What forward kinematics shows (paper Fig. 1a): sample the ten joint
//! coordinates uniformly within their limits, keep the postures that do not
//! interfere (with themselves or the structure), and collect foot B's
//! positions.
//!
//! The cloud has no orientation filter: foot B's orientation varies from
//! sample to sample, so the cloud fills the space around a constant-
//! orientation slice and hides its barriers. That is the paper's point:
//! sampling the joint space shows the outer boundary only.

use nalgebra::Vector3;
use rand::Rng;
use rayon::prelude::*;

use crate::collision::RobotBoxes;
use crate::kinematics::{Posture, forward};
use crate::mechanism::assemblies;
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::structure::Structure;

/// Samples drawn per generator (one generator per chunk, so that results do
/// not depend on the thread count).
const CHUNK: usize = 4096;

/// Foot B's positions of sampled postures, and what became of the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardCloud {
    /// Foot B's positions in {A} (cm) of the kept postures, in sample order.
    pub positions: Vec<Vector3<f64>>,
    /// Samples drawn.
    pub samples: usize,
    /// Samples whose actuator lengths assemble no mechanism within φ_max.
    pub unassembled: usize,
    /// Assembled postures whose boxes interfere with each other.
    pub interfering: usize,
    /// Assembled, self-clear postures with a box in a beam of the structure.
    pub in_structure: usize,
}

impl ForwardCloud {
    /// Postures kept (their foot B positions are [`ForwardCloud::positions`]).
    pub fn kept(&self) -> usize {
        self.positions.len()
    }
}

/// What one sample became.
enum Fate {
    Kept(Vector3<f64>),
    Unassembled,
    Interfering,
    InStructure,
}

/// Draws `samples` joint coordinates — the eight actuator lengths uniform
/// in [p0, p0 + Δp], the two hip angles uniform in [−180°, 180°] — solves
/// each mechanism's direct kinematics (`assemblies`; one assembly mode
/// chosen uniformly when there are several) and keeps the postures whose
/// boxes interfere neither with each other nor with `structure`. Seeded by
/// `seed` only.
pub fn sample(robot: &Robot, structure: &Structure, samples: usize, seed: u64) -> ForwardCloud {
    let fates: Vec<Fate> = (0..samples.div_ceil(CHUNK))
        .into_par_iter()
        .flat_map_iter(|chunk| {
            let mut rng = rng(seed, chunk, Stream::Forward);
            let n = CHUNK.min(samples - chunk * CHUNK);
            (0..n)
                .map(|_| fate(robot, structure, &mut rng))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut cloud = ForwardCloud {
        positions: Vec::new(),
        samples,
        unassembled: 0,
        interfering: 0,
        in_structure: 0,
    };
    for f in fates {
        match f {
            Fate::Kept(p) => cloud.positions.push(p),
            Fate::Unassembled => cloud.unassembled += 1,
            Fate::Interfering => cloud.interfering += 1,
            Fate::InStructure => cloud.in_structure += 1,
        }
    }
    cloud
}

/// A posture from joint coordinates drawn uniformly within their limits
/// (eight actuator lengths, two hip angles), if every mechanism assembles
/// (one assembly mode chosen uniformly); `None` otherwise.
pub fn sample_posture(robot: &Robot, rng: &mut impl Rng) -> Option<Posture> {
    let (lo, hi) = (robot.l_min(), robot.l_max());
    let mechanism = |rng: &mut dyn rand::RngCore| {
        let (u, v) = (rng.random_range(lo..=hi), rng.random_range(lo..=hi));
        let modes = assemblies(robot, u, v);
        (!modes.is_empty()).then(|| modes[rng.random_range(0..modes.len())])
    };
    let leg = |rng: &mut dyn rand::RngCore| {
        let (phi1, psi1) = mechanism(rng)?;
        let (phi2, psi2) = mechanism(rng)?;
        Some((phi1, phi2, psi1 + robot.geometry.h + psi2))
    };
    let a = leg(rng);
    let b = leg(rng);
    let theta_a = rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI);
    let theta_b = rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI);
    let ((phi1_a, phi2_a, psi_a), (phi1_b, phi2_b, psi_b)) = (a?, b?);
    Some(Posture {
        phi1_a,
        phi2_a,
        psi_a,
        theta_a,
        phi1_b,
        phi2_b,
        psi_b,
        theta_b,
    })
}

fn fate(robot: &Robot, structure: &Structure, rng: &mut impl Rng) -> Fate {
    let Some(q) = sample_posture(robot, rng) else {
        return Fate::Unassembled;
    };
    let pose = forward(robot, &q);
    let boxes = RobotBoxes::with_foot_b(robot, &pose, &q);
    if boxes.interferes() {
        Fate::Interfering
    } else if !structure.hits(&boxes).is_empty() {
        Fate::InStructure
    } else {
        Fate::Kept(pose.translation.vector)
    }
}
