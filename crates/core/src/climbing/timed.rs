//! A climb timed by the time law (`timing`), in the physical labels of the
//! start (leg a = the start's foot A): each sample's arrival time, which
//! feet hold when, and the actuator table the robot is sent
//! (`hyrecro climb --actuators FILE.csv`).

use std::io::Write;
use std::ops::Range;

use super::file::Foot;
use super::search::Climb;
use super::swap::swap_roles;
use crate::error::Result;
use crate::robot::Robot;
use crate::timing::{JointLimits, Timeline, joints_of, write_actuators};

/// A climb's samples on one timeline, physical labels.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimbTimeline {
    /// Every sample of every step, in order (a step's first sample repeats
    /// the previous step's last: the same posture, a segment of no time).
    pub timeline: Timeline,
    /// The samples of each step (indices into the timeline).
    pub steps: Vec<Range<usize>>,
    /// The physical foot each step moves.
    pub moving: Vec<Foot>,
}

impl ClimbTimeline {
    /// Times `climb` for `robot`; an error names the first speed or
    /// acceleration key the robot file lacks.
    pub fn new(robot: &Robot, climb: &Climb) -> Result<ClimbTimeline> {
        let limits = JointLimits::of(robot)?;
        let mut points = Vec::new();
        let mut steps = Vec::new();
        for st in &climb.steps {
            let first = points.len();
            for m in &st.motion.steps {
                // Physical labels: leg a is the start's foot A.
                let q = match st.moving {
                    Foot::B => m.posture,
                    Foot::A => swap_roles(&m.posture),
                };
                points.push(joints_of(robot, &q));
            }
            steps.push(first..points.len());
        }
        Ok(ClimbTimeline {
            timeline: Timeline::new(&points, &limits),
            steps,
            moving: climb.steps.iter().map(|s| s.moving).collect(),
        })
    }

    /// Step `k`'s duration (s): from its first sample to its last.
    pub(crate) fn step_duration(&self, k: usize) -> f64 {
        let r = &self.steps[k];
        if r.is_empty() {
            return 0.0;
        }
        self.timeline.times[r.end - 1] - self.timeline.times[r.start]
    }

    /// The feet on the structure at time `t` (s): both before the first
    /// step, after the last and between steps; during a step (strictly
    /// between its first and last samples' times) the fixed foot only.
    pub(crate) fn attached(&self, t: f64) -> &'static str {
        let times = &self.timeline.times;
        for (r, moving) in self.steps.iter().zip(&self.moving) {
            if r.is_empty() {
                continue;
            }
            let (start, end) = (times[r.start], times[r.end - 1]);
            if start < t && t < end {
                return match moving {
                    Foot::A => "B",
                    Foot::B => "A",
                };
            }
        }
        "AB"
    }

    /// Writes the actuator table ([`write_actuators`]) with the feet
    /// attached as `ClimbTimeline::attached` says.
    pub fn write_csv(&self, out: &mut dyn Write, rate: f64) -> std::io::Result<()> {
        write_actuators(out, &self.timeline, rate, &|t| self.attached(t))
    }
}
