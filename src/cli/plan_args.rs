//! What a plan is asked from the flags: the motion (`--from`, `--to`,
//! `--sigma1`, `--sigma2`, `--step` over the scene's `[plan]`), the
//! joint-space budget, and the actuator table (`--actuators`, `--rate`).

use anyhow::{Result, bail};
use hyrecro::files::write_atomically;
use hyrecro::planning::{Plan, PlanRequest};
use hyrecro::trajectory::TrajectoryRequest;
use hyrecro::{Branch, Robot, Scene, Workspace};

use super::{PlanArgs, parse_target};

/// The motion to plan: `--from`/`--to`/`--sigma1`/`--sigma2`/`--step` over
/// the scene's `[plan]`; `None` when neither gives one.
pub(super) fn plan_request(
    scene: &Scene,
    ws: &Workspace,
    args: Option<&PlanArgs>,
) -> Result<Option<PlanRequest>> {
    let spec = scene.plan.as_ref();
    let z = ws.slice.grid.axes[2].min;
    let flag = |f: fn(&PlanArgs) -> Option<&String>| args.and_then(f);
    let (from, to) = match (flag(|a| a.from.as_ref()), flag(|a| a.to.as_ref())) {
        (Some(f), Some(t)) => (
            parse_target(f, "--from", z, &ws.slice)?,
            parse_target(t, "--to", z, &ws.slice)?,
        ),
        (None, None) => match spec {
            Some(s) => (s.from, s.to),
            None => return Ok(None),
        },
        _ => bail!("give both --from and --to (or neither, for the scene's [plan])"),
    };
    let (sigma1, sigma2) = (args.and_then(|a| a.sigma1), args.and_then(|a| a.sigma2));
    let branch = match (sigma1, sigma2) {
        (None, None) => spec.and_then(|s| s.branch),
        (_, Some(s2)) => Some(Branch::from_signs(sigma1, s2, ws.case, "--")?),
        (Some(_), None) => bail!("invalid --sigma1: give --sigma2 with it"),
    };
    let step = args
        .and_then(|a| a.step)
        .or(spec.map(|s| s.step))
        .unwrap_or(TrajectoryRequest::DEFAULT_STEP);
    Ok(Some(PlanRequest::new(ws, from, to, branch, step, "--")?))
}

/// `--iterations`, refused at zero.
pub(super) fn checked_iterations(n: usize) -> Result<usize> {
    if n == 0 {
        bail!(
            "invalid --iterations: 0: the joint-space planner needs a budget of at least one iteration"
        );
    }
    Ok(n)
}

impl super::commands::ActuatorArgs {
    /// The path of `--actuators` once `--rate` and the robot's speed and
    /// acceleration keys are known good (checked before any work); `None`
    /// without `--actuators`.
    pub(super) fn checked(&self, robot: &Robot) -> Result<Option<&std::path::Path>> {
        let Some(path) = self.actuators.as_deref() else {
            return Ok(None);
        };
        let rate = self.rate;
        if !(rate.is_finite() && rate > 0.0 && rate <= 1e4) {
            bail!("invalid `--rate`: {rate} Hz must be a number in (0, 10000]");
        }
        hyrecro::timing::JointLimits::of(robot)?;
        Ok(Some(path))
    }
}

/// Writes `--actuators` for a found plan (foot A holds throughout).
pub(super) fn write_plan_actuators(args: &PlanArgs, robot: &Robot, plan: &Plan) -> Result<()> {
    let Some(path) = args.table.checked(robot)? else {
        return Ok(());
    };
    if plan.steps.is_empty() {
        return Ok(());
    }
    let Some(timeline) = hyrecro::planning::plan_timeline(robot, plan) else {
        return Ok(());
    };
    write_atomically(path, |out| {
        hyrecro::timing::write_actuators(out, &timeline, args.table.rate, &|_| "A")
    })?;
    Ok(())
}
