//! The climb: a stance graph searched for the fewest steps. A stance is
//! the footholds of the physical feet A and B; an edge moves one foot to
//! a foothold that is reachable while the other holds. Lazy A*
//! (heuristic: the nearer foot's distance to the goal over the most a step
//! brings it nearer; among equals the deeper stance, then the shorter
//! travel of the feet): an edge is tested only when the stance it reaches is
//! popped — the engine's emptiness test at the footholds' relative pose
//! ([`reachable_at`](crate::workspace::reachable_at), cached, symmetric under the role swap, batches in
//! parallel), after a necessary condition on the distances. The motions
//! (joint-space planner, retreat and approach) are planned only on the
//! route found, step after step, each starting from the posture the
//! previous one ended with (swapped when the other foot moves); an edge
//! whose motion fails is removed and the search resumed.

use super::face::{Foothold, Lattice};
use super::file::{ClimbStructure, Foot, Goal};
use super::stance::Reach;
use super::store::{BYTES_PER_FOOTHOLD, Holds};
use crate::certify::CertifyOptions;
use crate::error::{Error, Result};
use crate::kinematics::{Pose, Posture};
use crate::planning::{Plan, PosePlanOptions};
use crate::robot::Robot;

/// How a climb is searched and planned.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ClimbOptions {
    /// The candidate footholds of every face.
    pub lattice: Lattice,
    /// Monte Carlo-equivalent budget of the emptiness test of a foothold
    /// pair (draws per branch).
    pub samples: usize,
    /// Each step's motion: the joint-space planner, approach and retreat.
    pub motion: PosePlanOptions,
    /// Most steps of a climb: this, or three times the fewest steps the
    /// distance from the start to the goal allows (2·ψ_max + t a step),
    /// whichever is more, so that a long span is not cut by the default.
    pub max_steps: usize,
    /// Most motions planned (failed ones included).
    pub max_motions: usize,
    /// Most stances the search expands before it gives up.
    pub max_stances: usize,
    /// Seed of the emptiness tests and the motions.
    pub seed: u64,
    /// Decision boxes per branch the certified method may examine to prove
    /// a foothold unreachable when the emptiness test found no posture
    /// (0: no proofs).
    pub proof_boxes: usize,
    /// Most memory (MiB) the footholds may take: a lattice whose footholds
    /// on the whole structure could exceed it is refused before any is
    /// made (`Lattice::count_bound` × 160 bytes a foothold).
    pub max_memory_mib: u64,
    /// Pairs the search for the fewest steps over the whole climb may test
    /// before the climb is planned in legs (each leg the fewest steps to
    /// one reach nearer the goal); 0: no limit, the fewest steps always.
    pub exact_pairs: usize,
}

impl ClimbOptions {
    /// Checks the options before any work: the lattice, the motions'
    /// planner and at least one draw per test (the error names the field).
    pub fn validate(&self) -> Result<()> {
        self.lattice.validate()?;
        self.motion.validate()?;
        if self.samples == 0 {
            return Err(Error::invalid(
                "samples",
                "0: the test needs at least one draw",
            ));
        }
        Ok(())
    }

    /// The emptiness test of the footholds `a` and `b`, whichever order
    /// they come in: the foothold that holds (the first of the two by
    /// [`Foothold::order_key`]), the one that moves, and the test's seed,
    /// from [`ClimbOptions::seed`] and both footholds (not from the order
    /// in which a search met them).
    pub(crate) fn pair_test(&self, a: Foothold, b: Foothold) -> (Foothold, Foothold, u64) {
        let (fixed, moving) = if a.order_key() <= b.order_key() {
            (a, b)
        } else {
            (b, a)
        };
        let mut bytes = Vec::with_capacity(80);
        for h in [&fixed, &moving] {
            let (beam, face, u, v, yaw) = h.order_key();
            bytes.extend((beam as u64).to_le_bytes());
            bytes.push(face as u8);
            for x in [u, v, yaw] {
                bytes.extend(x.to_le_bytes());
            }
        }
        (fixed, moving, self.seed ^ crate::cache::fnv64(&bytes))
    }

    /// The certified method's budget of a foothold's proof (`None`: no
    /// proofs): the default widths, [`ClimbOptions::proof_boxes`] boxes.
    pub(crate) fn proof(&self) -> Option<CertifyOptions> {
        (self.proof_boxes > 0).then(|| CertifyOptions {
            max_boxes: self.proof_boxes,
            ..CertifyOptions::default()
        })
    }
}

impl Default for ClimbOptions {
    /// The default lattice (5 cm, 90°), 500 samples per test, the pose
    /// planner's defaults but [`STEP_ITERATIONS`], at most 16 steps, 64 motions and 20 000 stances
    /// expanded, seed 1, proofs of at most 300 boxes per branch, footholds
    /// within 4096 MiB, legs past 4000 pairs tested.
    fn default() -> Self {
        let mut motion = PosePlanOptions::default();
        motion.joint.budget.max_iterations = STEP_ITERATIONS;
        ClimbOptions {
            lattice: Lattice::default(),
            samples: 500,
            motion,
            max_steps: 16,
            max_motions: 64,
            max_stances: 20_000,
            seed: 1,
            proof_boxes: 300,
            max_memory_mib: 4096,
            exact_pairs: 4000,
        }
    }
}

/// RRT-Connect iterations of one step's motion: a quarter of the pose
/// planner's 20 000. A step that fails is replaced (another foothold,
/// another stance), so a hard one is better given up early than searched
/// long (docs/benchmarks.md, "Climbing").
pub const STEP_ITERATIONS: usize = 5000;

/// One step of a climb.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbStep {
    /// The physical foot that moves.
    pub moving: Foot,
    /// The foothold the other foot holds on.
    pub fixed: Foothold,
    /// The fixed foot's world pose.
    pub fixed_pose: Pose,
    /// Where the moving foot leaves from and where it goes.
    pub from: Foothold,
    /// Where the moving foot goes.
    pub to: Foothold,
    /// The motion: postures in this step's labels (leg A the fixed foot),
    /// poses in the fixed foot's frame.
    pub motion: Plan,
    /// The footholds the search tested for the moving foot while the fixed
    /// foot holds on [`ClimbStep::fixed`], and what each test found.
    pub candidates: Vec<(Foothold, Reach)>,
    /// The leg of a tour the step belongs to (an index into
    /// [`Climb::goals_order`]; 0 for a climb).
    pub leg: usize,
}

impl ClimbStep {
    /// The robot's posture at the step's end (in this step's labels, leg A
    /// the fixed foot), with the physical foot that holds in it.
    pub(crate) fn end_posture(&self) -> (Foot, Posture) {
        let q = self
            .motion
            .steps
            .last()
            .expect("a found plan has steps")
            .posture;
        (self.moving.other(), q)
    }
}

/// How a climb ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ClimbOutcome {
    /// The goal is reached.
    Found,
    /// No climb: why.
    NoPath {
        /// The reason, with the numbers (`to_string()`: climb.json's).
        reason: NoClimb,
    },
}

/// Why a climb has no path: which stage stopped it, with what it found.
/// Its `Display` is the sentence climb.json's `reason` gives.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NoClimb {
    /// No chain of footholds within a step's reach gets to the goal.
    OutOfReach(String),
    /// The stance graph has no route (what was tested and proved).
    NoRoute(String),
    /// The motions' budget is used up.
    MotionBudget {
        /// Motions planned.
        planned: usize,
        /// Of them, failed.
        failed: usize,
        /// The last failure.
        last: String,
    },
    /// The first steps failed from the posture the leg started in.
    Stuck(String),
    /// A leg of a climb in legs found none.
    InLeg {
        /// The leg (from 1).
        leg: usize,
        /// Steps found before it.
        after_steps: usize,
        /// Why that leg found none.
        why: Box<NoClimb>,
    },
    /// No order of a tour's goals visits them all.
    Tour {
        /// The tour's goals.
        goals: usize,
        /// Legs planned.
        legs: usize,
        /// The last leg's failure (`None`: none failed).
        last: Option<String>,
    },
}

impl std::fmt::Display for NoClimb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoClimb::OutOfReach(why) | NoClimb::NoRoute(why) | NoClimb::Stuck(why) => {
                f.write_str(why)
            }
            NoClimb::MotionBudget {
                planned,
                failed,
                last,
            } => write!(
                f,
                "the motions' budget is used up ({planned} planned, {failed} failed); the last failure: {last}"
            ),
            NoClimb::InLeg {
                leg,
                after_steps,
                why,
            } => write!(f, "leg {leg} (after {after_steps} steps): {why}"),
            NoClimb::Tour { goals, legs, last } => write!(
                f,
                "no order of the {goals} goals visits them all ({legs} legs planned); the last failure: {}",
                last.as_deref().unwrap_or("none")
            ),
        }
    }
}

/// A planned climb and the work it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Climb {
    /// How it ended.
    pub outcome: ClimbOutcome,
    /// The steps, in order.
    pub steps: Vec<ClimbStep>,
    /// Candidate footholds on the structure.
    pub footholds: usize,
    /// Foothold pairs tested by the emptiness test.
    pub footholds_tried: usize,
    /// Of these, the pairs the certified method proved unreachable.
    pub footholds_proved: usize,
    /// Motions planned (each once: a route planned again re-uses the
    /// motions of its steps found before from the same posture).
    pub motions_planned: usize,
    /// Motions that failed.
    pub motions_failed: usize,
    /// Moves failed without planning: two or more moves like them had
    /// failed (docs/climbing.md, "Failed motions").
    pub motions_skipped: usize,
    /// Legs the climb was planned in: 1 when the search for the fewest
    /// steps over the whole climb ended within
    /// [`ClimbOptions::exact_pairs`], else one per reach of progress.
    pub legs: usize,
    /// A tour's goals in the order visited (indices into
    /// [`ClimbStructure::tour`]); empty for a climb.
    pub goals_order: Vec<usize>,
    /// Wall time (s).
    pub time_s: f64,
}

impl Climb {
    /// One line for a terminal: found, steps, beams visited, work, time.
    pub fn describe(&self, s: &ClimbStructure) -> String {
        match &self.outcome {
            ClimbOutcome::Found => {
                let mut beams: Vec<&str> = Vec::new();
                for h in s.start.iter().chain(self.steps.iter().map(|st| &st.to)) {
                    let name = s.beams[h.beam].name.as_str();
                    if !beams.contains(&name) {
                        beams.push(name);
                    }
                }
                format!(
                    "climb: found, {} step(s), beams visited: {}; {} footholds, {} pairs tested, {} motions planned ({} failed, {} more skipped), {:.2} s",
                    self.steps.len(),
                    beams.join(", "),
                    self.footholds,
                    self.footholds_tried,
                    self.motions_planned,
                    self.motions_failed,
                    self.motions_skipped,
                    self.time_s
                )
            }
            ClimbOutcome::NoPath { reason } => format!("climb: no path: {reason}"),
        }
    }
}

/// The candidate footholds of a climb, in the search's order: the start's
/// (feet A and B), the exact goal's, then the lattice's on every colliding
/// beam's faces whose foot box is in no beam.
pub fn candidate_footholds(robot: &Robot, s: &ClimbStructure, lattice: &Lattice) -> Vec<Foothold> {
    let mut out = s.start.to_vec();
    if let Goal::Foothold(_, h) = &s.goal {
        out.push(*h);
    }
    // A foothold whose foot box is inside a beam (at a joint of two beams)
    // can hold no foot.
    let free = |h: &Foothold| Holds::is_free(robot, &s.beams, h);
    out.extend(lattice.footholds(robot, &s.beams).into_iter().filter(free));
    out
}

/// `Err` naming the lattice's options when the footholds of `lattice` on
/// `beams` could take more than `max_mib` MiB.
pub(super) fn check_memory(
    lattice: &Lattice,
    beams: &[crate::structure::Beam],
    max_mib: u64,
) -> Result<()> {
    let count = lattice.count_bound(beams);
    let bytes = count * BYTES_PER_FOOTHOLD as f64;
    let limit = max_mib as f64 * 1024.0 * 1024.0;
    if bytes > limit {
        return Err(Error::invalid(
            "spacing",
            format!(
                "a lattice of {} cm and {}° could make {count:.3e} footholds ({:.0} MiB), more than --max-memory {max_mib} MiB: raise --spacing or --yaw-step (or --max-memory)",
                lattice.spacing,
                lattice.yaw_step_deg,
                bytes / 1024.0 / 1024.0
            ),
        ));
    }
    Ok(())
}
