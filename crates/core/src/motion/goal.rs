//! Postures at a pose of foot B (a goal set, or a start set): the
//! closed-form IK on every branch at sampled decision points (the kernel's
//! draws), spread so that distinct posture families are represented; and,
//! when no posture is found, the constraint that stops them.

use std::f64::consts::PI;

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::space::Space;
use super::stance::StanceSpace;
use crate::error::Error;
use crate::feasibility::BranchSetup;
use crate::feasibility::{Constraint, first_failure_of, posture_is_feasible, statics_on_foot_b};
use crate::kinematics::{Branch, Decision, InverseKinematics, Pose, Posture};
use crate::mechanism::leg_length_range;
use crate::robot::Robot;
use crate::structure::Structure;

/// ψB draws per (φ1B, αB) over a full-length ψB interval: the kernel's
/// `weight` (fewer where its narrowed interval is shorter).
const PSI_WEIGHT: f64 = 2.0;

/// Feasible candidates kept per branch before the spread is chosen.
const CANDIDATES_PER_BRANCH: usize = 2000;

/// How the postures of a pose are drawn and spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSetOptions {
    /// Most postures kept (≥ 1).
    pub size: usize,
    /// Decision points (φ1B, αB) drawn per branch (≥ 1), each completed
    /// with ψB drawn in the kernel's narrowed interval.
    pub draws_per_branch: usize,
    /// Postures closer than this to a kept one are not kept (continuity
    /// steps of the stance's distance, ≥ 0).
    pub min_distance: f64,
    /// Under gravity, keep only postures that also hold with foot B as the
    /// support (gravity in its frame, the posture's roles swapped): a
    /// posture with both feet on faces, between two steps of a climb.
    pub both_feet: bool,
}

impl Default for PoseSetOptions {
    /// 12 postures at least 2 steps apart from 4 000 draws per branch.
    fn default() -> Self {
        PoseSetOptions {
            size: 12,
            draws_per_branch: 4000,
            min_distance: 2.0,
            both_feet: false,
        }
    }
}

impl PoseSetOptions {
    /// Checks the options; the error names the field (prefixed by `prefix`,
    /// e.g. `"goal_set."`) and the value.
    pub(crate) fn validate(&self, prefix: &str) -> crate::Result<()> {
        if self.size == 0 {
            return Err(Error::invalid(
                format!("{prefix}size"),
                "0: keep at least one posture",
            ));
        }
        if self.draws_per_branch == 0 {
            return Err(Error::invalid(
                format!("{prefix}draws_per_branch"),
                "0: draw at least one decision point per branch",
            ));
        }
        if !(self.min_distance.is_finite() && self.min_distance >= 0.0) {
            return Err(Error::invalid(
                format!("{prefix}min_distance"),
                format!("{}: a distance ≥ 0 in continuity steps", self.min_distance),
            ));
        }
        Ok(())
    }
}

/// A feasible posture at a pose of foot B, with its IK branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PosePosture {
    /// The posture (rad, cm); its forward kinematics is the pose.
    pub posture: Posture,
    /// The IK branch it was solved on.
    pub branch: Branch,
    /// Its decision variables (φ1B, αB rad; ψB cm).
    pub decision: Decision,
}

/// No feasible posture at a pose: the furthest constraint that the drawn
/// decision points reached, and how many stopped at each.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no feasible posture at the {role} pose on any branch ({draws} decision points drawn): the furthest constraint reached is `{label}` ({} of them stop there)",
    counts.last().map_or(0, |c| c.2)
)]
pub struct NoPosture {
    /// Which pose: `"start"` or `"goal"`.
    pub role: &'static str,
    /// The furthest constraint reached (the greatest [`Constraint`]).
    pub deepest: Constraint,
    /// Its label ([`Constraint::label`]).
    pub label: String,
    /// Every constraint reached, in order, with its label and the number of
    /// draws that fail it first.
    pub counts: Vec<(Constraint, String, usize)>,
    /// Decision points drawn for the diagnosis (all branches).
    pub draws: usize,
}

/// Why [`pose_postures`] returned no posture.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PoseSetError {
    /// An option is invalid (the error names it).
    #[error(transparent)]
    Options(#[from] Error),
    /// No posture is feasible at the pose.
    #[error(transparent)]
    NoPosture(#[from] NoPosture),
}

/// A generator for (seed, stream, index): splitmix64 of the three.
pub(crate) fn stream_rng(seed: u64, stream: u64, index: usize) -> SmallRng {
    let mut z = seed
        ^ stream.wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    SmallRng::seed_from_u64(z ^ (z >> 31))
}

/// Stream ids of [`stream_rng`] for the draws and the diagnosis of a pose.
const POSE_STREAM: u64 = 0x5053;
const DIAGNOSIS_STREAM: u64 = 0x4449;

/// Feasible postures of `space`'s robot at `pose` (foot B in {A}, R a
/// rotation), on every branch: `options.draws_per_branch` decision points
/// per branch (φ1B and φ2B = αB − φ1B uniform within φ_max, ψB drawn by
/// the kernel in its narrowed interval), each branch from its own stream
/// of `seed`; each feasible posture re-checked by [`posture_is_feasible`].
/// Then spread: the first posture of each branch (branch order), then
/// repeatedly the candidate farthest (stance distance) from those kept,
/// while it is at least `options.min_distance` away, up to
/// `options.size`. With no feasible posture, the diagnosis draws as many
/// points per branch uniformly over the paper's Monte Carlo ranges and
/// names the furthest constraint reached ([`NoPosture`], `role` says which
/// pose).
pub fn pose_postures(
    space: &StanceSpace,
    pose: &Pose,
    options: &PoseSetOptions,
    seed: u64,
    role: &'static str,
) -> Result<Vec<PosePosture>, PoseSetError> {
    options.validate("")?;
    let (robot, structure) = (space.robot(), space.structure());
    let ik = InverseKinematics::new(robot, pose);
    // Foot B as the support: gravity in its frame.
    let on_b = structure
        .support()
        .filter(|_| options.both_feet && !structure.both_feet())
        .map(|s| s.on_foot_b(pose.rotation.matrix()));
    let holds = |q: &Posture| {
        posture_is_feasible(robot, structure, q)
            && on_b.is_none_or(|s| s.holds(robot, &q.swapped()))
    };
    // Statics leaves a thin part of the decision space: under gravity a
    // pose with no posture in the first draws is drawn ten times as densely.
    let passes: &[usize] = if structure.support().is_some() {
        &[1, GRAVITY_DRAWS]
    } else {
        &[1]
    };
    let mut candidates: Vec<Vec<PosePosture>> = Vec::new();
    for &factor in passes {
        // Each pass its own draws (the second does not repeat the first's).
        let pass_seed = seed.wrapping_add(factor as u64 - 1);
        candidates = draw_postures(
            ik.branches(),
            options.draws_per_branch * factor,
            space,
            pose,
            pass_seed,
            &holds,
        );
        if candidates.iter().any(|c| !c.is_empty()) {
            break;
        }
    }
    if candidates.iter().all(Vec::is_empty) {
        // The diagnosis's uniform draws: postures, or why there are none.
        candidates = diagnose(robot, structure, pose, &ik, options, (seed, role), &holds)?;
    }
    Ok(spread(space, &candidates, options))
}

/// Draws per branch of [`pose_postures`]'s second pass under gravity, as a
/// multiple of the first's.
const GRAVITY_DRAWS: usize = 10;

/// The kernel's `draws` points per branch at `pose`: feasible postures (as `holds`
/// says), up to [`CANDIDATES_PER_BRANCH`] each.
fn draw_postures(
    branches: &[Branch],
    draws: usize,
    space: &StanceSpace,
    pose: &Pose,
    seed: u64,
    holds: &dyn Fn(&Posture) -> bool,
) -> Vec<Vec<PosePosture>> {
    let (robot, structure) = (space.robot(), space.structure());
    let rotation = pose.rotation.matrix();
    let position = pose.translation.vector;
    let mut candidates: Vec<Vec<PosePosture>> = Vec::new();
    for (k, &branch) in branches.iter().enumerate() {
        let setup = BranchSetup::new(robot, rotation, branch, structure);
        let problem = setup.node(&position);
        let mut rng = stream_rng(seed, POSE_STREAM, k);
        let mut found = Vec::new();
        let m = robot.phi_max();
        for _ in 0..draws {
            let phi1_b = rng.random_range(-m..=m);
            let alpha_b = phi1_b + rng.random_range(-m..=m);
            let Some(dv) = problem.try_point(phi1_b, alpha_b, PSI_WEIGHT, &mut rng) else {
                continue;
            };
            if let Some(q) = problem.evaluate(&dv)
                && holds(&q)
            {
                found.push(PosePosture {
                    posture: q,
                    branch,
                    decision: dv,
                });
                if found.len() == CANDIDATES_PER_BRANCH {
                    break;
                }
            }
        }
        candidates.push(found);
    }
    candidates
}

/// The spread of [`pose_postures`]: farthest-point selection.
fn spread(
    space: &StanceSpace,
    candidates: &[Vec<PosePosture>],
    options: &PoseSetOptions,
) -> Vec<PosePosture> {
    let all: Vec<&PosePosture> = candidates.iter().flatten().collect();
    let mut nearest = vec![f64::INFINITY; all.len()];
    let mut kept: Vec<PosePosture> = Vec::new();
    let keep = |k: usize, kept: &mut Vec<PosePosture>, nearest: &mut [f64]| {
        kept.push(*all[k]);
        for (n, c) in nearest.iter_mut().zip(&all) {
            *n = n.min(space.distance(&c.posture, &all[k].posture));
        }
    };
    // The first of each branch.
    let mut offset = 0;
    for branch in candidates {
        if !branch.is_empty() && kept.len() < options.size {
            keep(offset, &mut kept, &mut nearest);
        }
        offset += branch.len();
    }
    while kept.len() < options.size {
        let (k, d) = nearest
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (k, &d)| {
                    if d > b.1 { (k, d) } else { b }
                },
            );
        if d < options.min_distance || d <= 0.0 {
            break;
        }
        keep(k, &mut kept, &mut nearest);
    }
    kept
}

/// The diagnosis of a pose where the kernel's draws found no posture:
/// uniform draws over φ1B, αB ∈ [−π, π] and ψB over the range of any leg,
/// each classified by [`first_failure_of`]; the feasible ones (re-checked by
/// [`posture_is_feasible`]) per branch when there are any, else the
/// furthest constraint reached.
fn diagnose(
    robot: &Robot,
    structure: &Structure,
    pose: &Pose,
    ik: &InverseKinematics,
    options: &PoseSetOptions,
    (seed, role): (u64, &'static str),
    holds: &dyn Fn(&Posture) -> bool,
) -> Result<Vec<Vec<PosePosture>>, NoPosture> {
    let psi = leg_length_range(robot);
    let mut counts: Vec<(Constraint, usize)> = Vec::new();
    let mut feasible: Vec<Vec<PosePosture>> = Vec::new();
    let mut draws = 0;
    for (k, &branch) in ik.branches().iter().enumerate() {
        let bik = ik.branch(branch);
        let mut rng = stream_rng(seed, DIAGNOSIS_STREAM, k);
        let mut found = Vec::new();
        for _ in 0..options.draws_per_branch {
            let dv = Decision {
                phi1_b: rng.random_range(-PI..=PI),
                psi_b: rng.random_range(psi.lo..=psi.hi),
                alpha_b: rng.random_range(-PI..=PI),
            };
            draws += 1;
            match first_failure_of(robot, structure, pose, &bik, &dv) {
                Constraint::Feasible => {
                    let Ok(q) = bik.solve(&dv) else { continue };
                    if holds(&q) {
                        found.push(PosePosture {
                            posture: q,
                            branch,
                            decision: Decision {
                                alpha_b: bik.fixed_alpha_b().unwrap_or(dv.alpha_b),
                                ..dv
                            },
                        });
                    } else if let Some(s) = structure.support().filter(|_| options.both_feet) {
                        // It holds on foot A, not on foot B.
                        let b = statics_on_foot_b(robot, s, pose, &q);
                        match counts.iter_mut().find(|c| c.0 == b) {
                            Some(c) => c.1 += 1,
                            None => counts.push((b, 1)),
                        }
                    }
                }
                b => match counts.iter_mut().find(|c| c.0 == b) {
                    Some(c) => c.1 += 1,
                    None => counts.push((b, 1)),
                },
            }
        }
        feasible.push(found);
    }
    if feasible.iter().any(|f| !f.is_empty()) {
        return Ok(feasible);
    }
    counts.sort();
    let deepest = counts.last().map_or(Constraint::LegBAngles, |c| c.0);
    Err(NoPosture {
        role,
        deepest,
        label: deepest.label(structure),
        counts: counts
            .into_iter()
            .map(|(b, n)| (b, b.label(structure), n))
            .collect(),
        draws,
    })
}
