//! The time law (`docs/model.md`, "Statics under gravity"): a checked
//! sequence of postures is timed so that every actuator length and hip
//! angle stays within its speed and acceleration limits. Between two
//! samples the path is linear in the ten joint coordinates (eight
//! actuator lengths, two hip angles); along it the robot starts and stops
//! at every sample (it rests where the direction may change) with the
//! fastest trapezoidal profile every joint allows. A sample's `t` is its
//! arrival time from the start.

use crate::error::{Error, Result};
use crate::kinematics::{Posture, wrap_angle};
use crate::leg::LegCoords;
use crate::robot::Robot;
use crate::statics::M_PER_CM;

/// The ten joint coordinates: u1_a, v1_a, u2_a, v2_a, u1_b, v1_b, u2_b,
/// v2_b (m) and θA, θB (rad).
pub type Joints = [f64; 10];

/// The joint coordinates of posture `q` (legs in its own labels): the
/// actuator lengths with ψ1j at the middle of its feasible interval (of
/// the body's travel for a leg outside its limits), the hip angles as
/// they are.
pub(crate) fn joints_of(robot: &Robot, q: &Posture) -> Joints {
    let leg = |l: &LegCoords| {
        let j = l.joints_at(robot, l.display_psi1(robot));
        [j.u1, j.v1, j.u2, j.v2].map(|x| x * M_PER_CM)
    };
    let (a, b) = (leg(&q.leg_a()), leg(&q.leg_b()));
    [
        a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3], q.theta_a, q.theta_b,
    ]
}

/// Each joint's largest speed (m/s, rad/s) and acceleration (m/s²,
/// rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Speed limits, in the order of [`Joints`].
    pub speed: Joints,
    /// Acceleration limits, in the same order.
    pub accel: Joints,
}

impl JointLimits {
    /// The robot file's actuator and hip limits (an error names the first
    /// missing key: only these four are needed).
    pub fn of(robot: &Robot) -> Result<JointLimits> {
        let a = &robot.actuators;
        let h = robot.hip.unwrap_or_default();
        let mut v = [0.0; 4];
        for (slot, (key, value)) in v.iter_mut().zip([
            ("actuators.max_speed_mm_s", a.max_speed_mm_s),
            ("actuators.max_accel_mm_s2", a.max_accel_mm_s2),
            ("hip.max_speed_deg_s", h.max_speed_deg_s),
            ("hip.max_accel_deg_s2", h.max_accel_deg_s2),
        ]) {
            *slot = value.ok_or_else(|| {
                Error::invalid(
                    key,
                    "required to time a motion (the time law, docs/model.md)",
                )
            })?;
        }
        let mut speed = [v[0] * 1e-3; 10];
        let mut accel = [v[1] * 1e-3; 10];
        speed[8..].fill(v[2].to_radians());
        accel[8..].fill(v[3].to_radians());
        Ok(JointLimits { speed, accel })
    }
}

/// One segment between two samples: s(τ) from 0 to 1 with speed at most
/// `speed` and acceleration at most `accel` (1/s, 1/s²), rest to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    speed: f64,
    accel: f64,
    duration: f64,
}

impl Segment {
    /// The fastest profile moving every joint by `delta` within `limits`.
    fn new(delta: &Joints, limits: &JointLimits) -> Segment {
        let mut speed = f64::INFINITY;
        let mut accel = f64::INFINITY;
        for ((d, v), a) in delta.iter().zip(&limits.speed).zip(&limits.accel) {
            let d = d.abs();
            if d > 0.0 {
                speed = speed.min(v / d);
                accel = accel.min(a / d);
            }
        }
        if speed.is_infinite() {
            return Segment {
                speed,
                accel,
                duration: 0.0,
            };
        }
        let duration = if speed * speed >= accel {
            // A triangle: accelerate to the middle, then brake.
            2.0 / accel.sqrt()
        } else {
            1.0 / speed + speed / accel
        };
        Segment {
            speed,
            accel,
            duration,
        }
    }

    /// s at time `tau` ∈ [0, duration] of the segment.
    fn s(&self, tau: f64) -> f64 {
        if self.duration == 0.0 {
            return 1.0;
        }
        let tau = tau.clamp(0.0, self.duration);
        let ramp = (self.speed / self.accel).min(0.5 * self.duration);
        let peak = self.accel * ramp;
        if tau <= ramp {
            0.5 * self.accel * tau * tau
        } else if tau < self.duration - ramp {
            0.5 * self.accel * ramp * ramp + peak * (tau - ramp)
        } else {
            let rest = self.duration - tau;
            1.0 - 0.5 * self.accel * rest * rest
        }
    }
}

/// A sequence of joint coordinates timed by the time law.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// The samples' joint coordinates, hip angles unwrapped (continuous).
    pub points: Vec<Joints>,
    /// Each sample's arrival time from the start (s); the first is 0.
    pub times: Vec<f64>,
    segments: Vec<Segment>,
}

impl Timeline {
    /// Times `points` (hip angles in any turn: each is unwrapped to the
    /// nearest of the previous one) within `limits`.
    pub(crate) fn new(points: &[Joints], limits: &JointLimits) -> Timeline {
        let mut unwrapped: Vec<Joints> = Vec::with_capacity(points.len());
        for p in points {
            let mut q = *p;
            if let Some(prev) = unwrapped.last() {
                for k in 8..10 {
                    q[k] = prev[k] + wrap_angle(p[k] - prev[k]);
                }
            }
            unwrapped.push(q);
        }
        let mut times = Vec::with_capacity(points.len());
        let mut segments = Vec::new();
        let mut t = 0.0;
        for (k, p) in unwrapped.iter().enumerate() {
            if k > 0 {
                let delta: Joints = std::array::from_fn(|j| p[j] - unwrapped[k - 1][j]);
                let segment = Segment::new(&delta, limits);
                t += segment.duration;
                segments.push(segment);
            }
            times.push(t);
        }
        Timeline {
            points: unwrapped,
            times,
            segments,
        }
    }

    /// The whole duration (s).
    pub(crate) fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The index of the segment being travelled at time `t` (s): the
    /// segment from sample k to k + 1 holds t ∈ [t_k, t_k+1].
    pub(crate) fn segment_at(&self, t: f64) -> usize {
        let k = self.times.partition_point(|&x| x <= t);
        k.saturating_sub(1)
            .min(self.segments.len().saturating_sub(1))
    }

    /// The joint coordinates at time `t` (s), clamped to the timeline.
    pub(crate) fn at(&self, t: f64) -> Joints {
        if self.segments.is_empty() {
            return self.points.first().copied().unwrap_or([0.0; 10]);
        }
        let k = self.segment_at(t);
        let s = self.segments[k].s(t - self.times[k]);
        let (a, b) = (&self.points[k], &self.points[k + 1]);
        std::array::from_fn(|j| a[j] + s * (b[j] - a[j]))
    }

    /// The times of rows at `rate` Hz from 0 to the end, with every
    /// sample's own time among them (s, ascending, no repeats).
    pub(crate) fn row_times(&self, rate: f64) -> Vec<f64> {
        let n = (self.duration() * rate).floor() as usize;
        let mut times: Vec<f64> = (0..=n).map(|k| k as f64 / rate).collect();
        times.extend(&self.times);
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
        times
    }
}

/// The columns of the actuator table, in order.
pub const ACTUATOR_COLUMNS: [&str; 12] = [
    "t_s",
    "u1_a_mm",
    "v1_a_mm",
    "u2_a_mm",
    "v2_a_mm",
    "u1_b_mm",
    "v1_b_mm",
    "u2_b_mm",
    "v2_b_mm",
    "theta_a_deg",
    "theta_b_deg",
    "attached",
];

/// Writes the actuator table of `timeline`: a header of
/// [`ACTUATOR_COLUMNS`], then rows at `rate` Hz and at every sample's
/// time, lengths in mm, hip angles in degrees and continuous (not
/// wrapped), and the feet `attached` at each row's time (`A`, `B`, `AB`).
pub fn write_actuators(
    out: &mut dyn std::io::Write,
    timeline: &Timeline,
    rate: f64,
    attached: &dyn Fn(f64) -> &'static str,
) -> std::io::Result<()> {
    writeln!(out, "{}", ACTUATOR_COLUMNS.join(","))?;
    for t in timeline.row_times(rate) {
        let q = timeline.at(t);
        write!(out, "{t}")?;
        for x in &q[..8] {
            write!(out, ",{}", x * 1e3)?;
        }
        writeln!(
            out,
            ",{},{},{}",
            q[8].to_degrees(),
            q[9].to_degrees(),
            attached(t)
        )?;
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits {
            speed: [0.02; 10],
            accel: [0.2; 10],
        }
    }

    #[test]
    fn every_joint_stays_within_its_limits_and_samples_are_met() {
        let mut l = limits();
        l.speed[8] = 4.8;
        l.accel[8] = 17.0;
        let points: Vec<Joints> = (0..30)
            .map(|k| {
                let x = k as f64;
                let mut p = [0.2 + 0.001 * (x * 0.7).sin(); 10];
                p[3] += 0.05 * (x / 29.0);
                p[8] = 3.0 * (x * 0.3).cos();
                p
            })
            .collect();
        let tl = Timeline::new(&points, &l);
        for (k, t) in tl.times.iter().enumerate() {
            let at = tl.at(*t);
            for j in 0..10 {
                assert!(
                    (at[j] - tl.points[k][j]).abs() < 1e-12,
                    "sample {k} joint {j}"
                );
            }
        }
        let dt = 1e-3;
        let n = (tl.duration() / dt) as usize;
        let q: Vec<Joints> = (0..=n).map(|i| tl.at(i as f64 * dt)).collect();
        for w in q.windows(3) {
            for j in 0..10 {
                let v = (w[1][j] - w[0][j]) / dt;
                let a = (w[2][j] - 2.0 * w[1][j] + w[0][j]) / (dt * dt);
                assert!(v.abs() <= l.speed[j] * (1.0 + 1e-9), "joint {j}: v {v}");
                assert!(a.abs() <= l.accel[j] * (1.0 + 1e-6), "joint {j}: a {a}");
            }
        }
    }

    #[test]
    fn a_trapezoid_takes_the_textbook_time() {
        let l = limits();
        let mut b = [0.0; 10];
        b[0] = 0.1; // 100 mm at 20 mm/s, 200 mm/s²: 5 s + 0.1 s.
        let tl = Timeline::new(&[[0.0; 10], b], &l);
        assert!((tl.duration() - 5.1).abs() < 1e-12, "{}", tl.duration());
        b[0] = 0.001; // 1 mm: a triangle of 2·√(1/200) s.
        let tl = Timeline::new(&[[0.0; 10], b], &l);
        assert!((tl.duration() - 2.0 * (0.001f64 / 0.2).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn hip_angles_are_unwrapped() {
        let l = limits();
        let mut a = [0.0; 10];
        let mut b = [0.0; 10];
        a[8] = 3.1;
        b[8] = -3.1;
        let tl = Timeline::new(&[a, b], &l);
        assert!((tl.points[1][8] - (2.0 * std::f64::consts::PI - 3.1)).abs() < 1e-12);
    }
}
