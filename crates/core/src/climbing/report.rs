//! climb.json: a climb as serde types any tool can re-check — every step's
//! moving foot, the fixed foot's world pose, the footholds left and
//! reached, and every motion sample's posture (model labels, leg a the
//! fixed foot; degrees, cm) with the world poses of the physical feet.

use serde::Serialize;

use super::face::Foothold;
use super::file::{ClimbStructure, Foot};
use super::search::{Climb, ClimbOutcome, ClimbStep};
use super::timed::ClimbTimeline;
use crate::formats::{PostureRecord, rotation_rows};
use crate::kinematics::{Pose, forward};
use crate::robot::Robot;
use crate::statics::{StaticsParams, Support};

/// A pose in the world: position (cm) and ᵂR as rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseRecord {
    /// Position (cm).
    pub position: [f64; 3],
    /// Rotation, rows.
    pub rotation: [[f64; 3]; 3],
}

impl From<&Pose> for PoseRecord {
    fn from(p: &Pose) -> Self {
        let t = p.translation.vector;
        PoseRecord {
            position: [t.x, t.y, t.z],
            rotation: rotation_rows(p.rotation.matrix()),
        }
    }
}

/// A foothold by name, with the foot's world pose on it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootholdRecord {
    /// The beam's name.
    pub beam: String,
    /// The face: `+x` … `-z`.
    pub face: String,
    /// [u, v] from the face's centre (cm).
    pub at: [f64; 2],
    /// Yaw (degrees).
    pub yaw_deg: f64,
    /// The foot's world pose there.
    pub pose: PoseRecord,
}

impl FootholdRecord {
    fn new(robot: &Robot, s: &ClimbStructure, h: &Foothold) -> Self {
        FootholdRecord {
            beam: s.beams[h.beam].name.clone(),
            face: h.face.name().to_string(),
            at: h.at,
            yaw_deg: h.yaw_deg,
            pose: (&h.pose(robot, &s.beams)).into(),
        }
    }
}

/// One motion sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleRecord {
    /// The posture, leg a the fixed foot (degrees, cm).
    pub posture: PostureRecord,
    /// The world pose of the physical foot A.
    pub foot_a: PoseRecord,
    /// The world pose of the physical foot B.
    pub foot_b: PoseRecord,
    /// Under gravity, the posture's load factor k* with support on the
    /// step's fixed foot; `null` without gravity.
    pub load_factor: Option<f64>,
    /// The sample's arrival time from the climb's start by the time law
    /// (s); `null` when the robot file gives no speeds and accelerations.
    pub t: Option<f64>,
}

/// One step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// `A` or `B`: the physical foot that moves (as labelled at the start).
    pub moving: &'static str,
    /// The fixed foot's world pose.
    pub fixed_pose: PoseRecord,
    /// The moving foot's foothold before the step.
    pub from: FootholdRecord,
    /// Its foothold after the step.
    pub to: FootholdRecord,
    /// Every motion sample, in order.
    pub motion: Vec<SampleRecord>,
    /// The tour's leg (an index into `goals_order`; 0 for a climb).
    pub leg: usize,
    /// Under gravity, the least load factor of the step's samples; `null`
    /// without gravity.
    pub min_load_factor: Option<f64>,
    /// The step's duration by the time law (s), `null` as `t`.
    pub duration_s: Option<f64>,
}

/// A file the climb used: its name, path and the FNV-1a hash of its bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Source {
    /// Its name.
    pub name: String,
    /// Its path (`embedded` for the default robot).
    pub path: String,
    /// FNV-1a 64 of its contents, hex.
    pub hash: String,
}

impl Source {
    /// The source `name` at `path` with `contents`.
    pub fn new(name: &str, path: &str, contents: &[u8]) -> Self {
        Source {
            name: name.to_string(),
            path: path.to_string(),
            hash: format!("{:016x}", crate::cache::fnv64(contents)),
        }
    }
}

/// The whole of climb.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClimbReport {
    /// `found` or `no_path`.
    pub status: &'static str,
    /// Why there is no climb.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Planning time (s).
    pub time_s: f64,
    /// Candidate footholds generated: made lazily on the beams within a
    /// step of the stances the search expanded, not on the whole structure.
    pub footholds: usize,
    /// The same number, under the name that says what it counts.
    pub footholds_generated: usize,
    /// Legs the climb was planned in (1: the fewest steps over the whole
    /// climb; more: one per half step's reach of progress, docs/climbing.md).
    pub legs: usize,
    /// A tour's goals in the order visited (indices into `[climb] goals`);
    /// absent for a climb.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goals_order: Option<Vec<usize>>,
    /// Foothold pairs tested.
    pub footholds_tried: usize,
    /// Of these, the pairs the certified method proved unreachable.
    pub footholds_proved: usize,
    /// Motions planned (each once: a route planned again re-uses the
    /// motions of its steps found before from the same posture).
    pub motions_planned: usize,
    /// Motions that failed.
    pub motions_failed: usize,
    /// Moves failed without planning, like two or more that failed.
    pub motions_skipped: usize,
    /// The steps.
    pub steps: Vec<StepRecord>,
    /// The robot used.
    pub robot: Source,
    /// The structure used.
    pub structure: Source,
    /// Gravity (m/s², world frame) the climb was planned under; `null` for
    /// none.
    pub gravity: Option<[f64; 3]>,
    /// The whole climb's duration by the time law (s), `null` as `t`.
    pub duration_s: Option<f64>,
}

/// Step `k` of a climb as climb.json writes it: its samples' poses in the
/// world, load factors with support on the step's fixed foot (under
/// gravity, with the robot's statics `params`) and times (`timed`).
fn step_record(
    robot: &Robot,
    s: &ClimbStructure,
    st: &ClimbStep,
    params: Option<StaticsParams>,
    timed: Option<&ClimbTimeline>,
    k: usize,
) -> StepRecord {
    let first = timed.map(|tl| tl.steps[k].start);
    // Support on the step's fixed foot: gravity in its frame.
    let support = s.beams.gravity().zip(params).map(|(g, params)| Support {
        gravity: st.fixed_pose.rotation.inverse() * g,
        params,
    });
    let motion: Vec<SampleRecord> = st
        .motion
        .steps
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let fixed: PoseRecord = (&st.fixed_pose).into();
            let moving: PoseRecord = (&(st.fixed_pose * forward(robot, &m.posture))).into();
            let (foot_a, foot_b) = match st.moving {
                Foot::A => (moving, fixed),
                Foot::B => (fixed, moving),
            };
            SampleRecord {
                posture: (&m.posture).into(),
                foot_a,
                foot_b,
                load_factor: support.map(|sp| sp.load_factor(robot, &m.posture).value()),
                t: timed
                    .as_ref()
                    .zip(first)
                    .map(|(tl, first)| tl.timeline.times[first + i]),
            }
        })
        .collect();
    let min_load_factor = support.map(|_| {
        motion
            .iter()
            .filter_map(|m| m.load_factor)
            .fold(f64::INFINITY, f64::min)
    });
    StepRecord {
        moving: if st.moving == Foot::A { "A" } else { "B" },
        fixed_pose: (&st.fixed_pose).into(),
        from: FootholdRecord::new(robot, s, &st.from),
        to: FootholdRecord::new(robot, s, &st.to),
        motion,
        leg: st.leg,
        min_load_factor,
        duration_s: timed.map(|tl| tl.step_duration(k)),
    }
}

impl ClimbReport {
    /// The report of `climb` on `s` for `robot`.
    pub fn new(robot: &Robot, s: &ClimbStructure, climb: &Climb, sources: [Source; 2]) -> Self {
        let [robot_source, structure_source] = sources;
        let params = StaticsParams::of(robot).ok();
        let timed = ClimbTimeline::new(robot, climb).ok();
        let steps = climb
            .steps
            .iter()
            .enumerate()
            .map(|(k, st)| step_record(robot, s, st, params, timed.as_ref(), k))
            .collect();
        ClimbReport {
            status: if climb.outcome == ClimbOutcome::Found {
                "found"
            } else {
                "no_path"
            },
            reason: match &climb.outcome {
                ClimbOutcome::NoPath { reason } => Some(reason.to_string()),
                ClimbOutcome::Found => None,
            },
            time_s: climb.time_s,
            footholds: climb.footholds,
            footholds_generated: climb.footholds,
            legs: climb.legs,
            goals_order: (!s.tour.is_empty()).then(|| climb.goals_order.clone()),
            footholds_tried: climb.footholds_tried,
            footholds_proved: climb.footholds_proved,
            motions_planned: climb.motions_planned,
            motions_failed: climb.motions_failed,
            motions_skipped: climb.motions_skipped,
            steps,
            robot: robot_source,
            structure: structure_source,
            gravity: s.beams.gravity().map(|g| [g.x, g.y, g.z]),
            duration_s: timed.as_ref().map(|tl| tl.timeline.duration()),
        }
    }

    /// climb.json's text: pretty JSON, keys in alphabetical order.
    pub fn to_json_text(&self) -> String {
        let value = serde_json::to_value(self).expect("plain values serialise");
        serde_json::to_string_pretty(&value).expect("a JSON value prints")
    }
}
