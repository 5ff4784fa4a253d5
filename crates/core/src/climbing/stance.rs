//! A stance: one foot fixed on a foothold, the structure seen from it, and
//! whether a foothold is reachable by the other foot — the engine's own
//! posture test (every branch, sampled decision variables: the goal sets
//! of the joint-space planner) with the structure as obstacle, both feet
//! flush on their faces.

use nalgebra::{Matrix3, Vector3};

use super::face::Foothold;
use super::swap::relative_pose;
use crate::certify::{CertifyOptions, Verdict, certify_pose};
use crate::collision::Obb;
use crate::error::Result;
use crate::feasibility::robot_reach;
use crate::kinematics::{InverseKinematics, Pose};
use crate::motion::{
    ContinuityBound, NoPosture, PosePosture, PoseSetError, PoseSetOptions, StanceSpace,
    pose_postures,
};
use crate::robot::Robot;
use crate::statics::{StaticsParams, Support};
use crate::structure::{Beam, BeamSet, Structure};
use crate::workspace::reachable_at;

/// What the climb's test found of a foothold seen from a stance (the
/// moving foot's pose relative to the fixed one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reach {
    /// A feasible posture was found (the stratified search's witness).
    Reachable,
    /// No posture within the test's draws, and no proof: the certified
    /// method left some branch undecided within its budget, or was not
    /// asked.
    Unreachable,
    /// Proved: the certified method shows R_σ empty on every branch at the
    /// relative pose (no posture within the limits, free of interference
    /// and of the beams, exists).
    Proved,
}

/// Whether the moving foot can stand at world pose `target` while the
/// other holds at world pose `fixed`, among `beams` (under gravity with
/// either foot as the support): the fast method's
/// stratified search (`samples` draws per branch, seeded):
/// [`Reach::Reachable`] with a witness, else [`Reach::Unreachable`] (also
/// for a fixed foot inside a beam).
pub fn foothold_reach(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Pose,
    target: &Pose,
    samples: usize,
    seed: u64,
) -> Reach {
    let seen = seen_by(robot, beams, fixed);
    reach_seen(robot, seen.as_ref(), fixed, target, samples, seed)
}

/// The obstacle of the stance whose fixed foot is at world pose `fixed`,
/// as [`foothold_reach`] and [`certify_reach`] see it ([`structure_in`],
/// both feet holding under gravity); `None` when that foot's box is inside
/// a beam. Built once per fixed foothold by the climb's search.
pub(crate) fn seen_by(robot: &Robot, beams: &BeamSet, fixed: &Pose) -> Option<Structure> {
    // The moving foot stands on its face there: both feet hold.
    structure_in(robot, fixed, beams)
        .ok()
        .map(Structure::with_both_feet)
}

/// [`foothold_reach`] with the stance's obstacle `seen` ([`seen_by`] of
/// `fixed`).
pub(crate) fn reach_seen(
    robot: &Robot,
    seen: Option<&Structure>,
    fixed: &Pose,
    target: &Pose,
    samples: usize,
    seed: u64,
) -> Reach {
    let Some(structure) = seen else {
        return Reach::Unreachable;
    };
    let rel = relative_pose(fixed, target);
    match reachable_at(robot, structure, &rel, samples, seed) {
        Some(_) => Reach::Reachable,
        None => Reach::Unreachable,
    }
}

/// What the certified method finds, within `options`' budget, of the
/// moving foot at world pose `target` while the other holds at `fixed`,
/// with the stance's obstacle `seen` ([`seen_by`] of `fixed`):
/// [`Reach::Reachable`] when its search meets a witness on some branch (a
/// posture the sampled test missed; under gravity one that holds on both
/// feet, as the kernel tests every witness), [`Reach::Proved`] when R_σ is
/// empty on every branch at the relative pose (by the geometry alone, so
/// under any gravity), else [`Reach::Unreachable`] (undecided, or a fixed
/// foot inside a beam: no claim).
pub(crate) fn certify_reach(
    robot: &Robot,
    seen: Option<&Structure>,
    fixed: &Pose,
    target: &Pose,
    options: &CertifyOptions,
) -> Reach {
    let Some(structure) = seen else {
        return Reach::Unreachable;
    };
    let rel = relative_pose(fixed, target);
    let mut all_empty = true;
    for &branch in InverseKinematics::new(robot, &rel).branches() {
        // The pruning knows only the geometry (an empty R_σ holds under
        // any gravity); a witness passes the whole kernel, statics under
        // both feet included.
        match certify_pose(robot, structure, &rel, branch, options, false).0 {
            Verdict::Reachable(_) => return Reach::Reachable,
            Verdict::Unreachable { .. } => {}
            Verdict::Undecided { .. } => all_empty = false,
        }
    }
    if all_empty {
        Reach::Proved
    } else {
        Reach::Unreachable
    }
}

/// The beams in the frame of a foot at world pose `fixed` (the model's
/// frame {A} when that foot holds).
pub(crate) fn beams_in(fixed: &Pose, beams: &[Beam]) -> Vec<Beam> {
    let inverse = fixed.inverse();
    beams
        .iter()
        .map(|b| Beam {
            centre: inverse.transform_point(&b.centre.into()).coords,
            rotation: inverse.rotation * b.rotation,
            ..b.clone()
        })
        .collect()
}

/// The structure as the obstacle of the stance whose fixed foot is at
/// world pose `fixed`: the beams within `stance_reach` of the fixed
/// foot's pivot (found by the broad phase; no box of the robot can meet
/// the others), in its frame, with the set's gravity seen from that foot
/// (support on the fixed foot). `Err` when that foot's box is inside a
/// beam (it must stand on a face), or under gravity when the robot file
/// lacks a statics key.
pub fn structure_in(robot: &Robot, fixed: &Pose, beams: &BeamSet) -> Result<Structure> {
    let near: Vec<Beam> = beams
        .near(&fixed.translation.vector, stance_reach(robot))
        .into_iter()
        .map(|k| beams[k as usize].clone())
        .collect();
    let foot_a = Obb::foot(robot, &Vector3::zeros(), &Matrix3::identity());
    let support = beams
        .gravity()
        .map(|g| {
            Ok::<_, crate::error::Error>(Support {
                gravity: fixed.rotation.inverse() * g,
                params: StaticsParams::of(robot)?,
            })
        })
        .transpose()?;
    Ok(Structure::new(&beams_in(fixed, &near), &foot_a)?.with_support(support))
}

/// A radius (cm) around the fixed foot's pivot that holds every box of the
/// robot in any posture: [`robot_reach`] for legs no longer than h + 2·L1
/// (each mechanism's ψ ≤ √(L1² − K) ≤ L1, MODEL.md's I(φ)), plus 1 cm.
pub(crate) fn stance_reach(robot: &Robot) -> f64 {
    let psi_bound = robot.geometry.h + 2.0 * robot.l_max();
    robot_reach(robot, psi_bound) + 1.0
}

/// `Err` naming `field` when no feasible posture holds the feet on
/// `fixed` (a world pose) and `target` at once, with the furthest
/// constraint the draws reached (as `hyrecro node` names it): a start
/// stance the robot cannot stand in. Under the set's gravity the posture
/// must hold with either foot as the support (both are on their faces).
pub(crate) fn check_stance(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Pose,
    target: &Foothold,
    field: &str,
) -> Result<()> {
    let sets = PoseSetOptions {
        both_feet: true,
        ..PoseSetOptions::default()
    };
    let Err(why) = pose_set(robot, beams, fixed, target, &sets, 1, "start")? else {
        return Ok(());
    };
    // Under gravity: say whether the geometry alone would stand there.
    let geometric = beams.clone().with_gravity(None);
    let reason = match beams.gravity() {
        Some(g) if pose_set(robot, &geometric, fixed, target, &sets, 1, "start")?.is_ok() => {
            format!(
                "the start stance holds under no posture with gravity ({}, {}, {}) m/s² (the \
                 geometry alone has postures; a stronger magnet or actuators, or no gravity): \
                 {why}",
                g.x, g.y, g.z
            )
        }
        _ => format!("the start stance has no valid posture: {why}"),
    };
    Err(crate::error::Error::invalid(field, reason))
}

#[cfg(test)]
/// The feasible postures that put the moving foot on `target` while the
/// fixed foot holds at world pose `fixed` (in the model's labels, leg A
/// the fixed one): [`pose_postures`] at the relative pose, among the
/// beams. `Ok(None)` when there is none (the foothold is unreachable from
/// this stance, within the draws of `sets`).
pub(crate) fn postures_at(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Pose,
    target: &Foothold,
    sets: &PoseSetOptions,
    seed: u64,
) -> Result<Option<Vec<PosePosture>>> {
    Ok(pose_set(robot, beams, fixed, target, sets, seed, "goal")?.ok())
}

/// [`pose_postures`] of the stance at `target`: `Ok(Err(why))` when no
/// posture is feasible there, with the furthest constraint reached.
fn pose_set(
    robot: &Robot,
    beams: &BeamSet,
    fixed: &Pose,
    target: &Foothold,
    sets: &PoseSetOptions,
    seed: u64,
    role: &'static str,
) -> Result<std::result::Result<Vec<PosePosture>, NoPosture>> {
    let structure = structure_in(robot, fixed, beams)?;
    let space = StanceSpace::new(robot, &structure, ContinuityBound::default_step());
    let pose = relative_pose(fixed, &target.pose(robot, beams));
    match pose_postures(&space, &pose, sets, seed, role) {
        Ok(set) => Ok(Ok(set)),
        Err(PoseSetError::NoPosture(why)) => Ok(Err(why)),
        Err(PoseSetError::Options(e)) => Err(e),
    }
}
