//! A library user's motion plan: the paper's Fig. 5 question — foot B from
//! (40, 20) to (−40, 20) cm in Example 1 on σ2 = +1, which a barrier
//! blocks in the plane p_z = 0 — asked over a volume where foot B may lift
//! out of the plane (`assets/scenes/example1_lift.toml`): the planner
//! goes round through a branch change at p_z = ±t (A* over the grid, the
//! joint-space planner where the follower blocks), every step a checked
//! posture.
//!
//!     cargo run --release --example plan_motion

use hyrecro::planning::{self, PlanOptions, PlanRequest, StepKind};
use hyrecro::{Robot, Scene, compute};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::default();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/example1_lift.toml"
    );
    let scene = Scene::from_file(path.as_ref())?;
    // The plan runs over the scene's workspace: compute it first.
    let ws = compute(&robot, &scene.slice, &scene.options())?;
    println!("{}", ws.report(&scene.name));
    let asked = scene.plan.as_ref().ok_or("the scene has a [plan]")?;
    let request = PlanRequest::new(&ws, asked.from, asked.to, asked.branch, asked.step, "")?;
    let plan = planning::plan(&robot, &ws, &request, &PlanOptions::default())?;
    println!("{}", plan.describe());
    // Where the motion changes kind, and the end.
    let mut last = None;
    for (k, step) in plan.steps.iter().enumerate() {
        if last != Some(step.kind) || k + 1 == plan.steps.len() {
            let p = step.position;
            println!(
                "  step {k:4}: {:<14} foot B at ({:6.1}, {:6.1}, {:6.1}) cm on {}",
                format!("{:?}", step.kind),
                p.x,
                p.y,
                p.z,
                step.branch.label()
            );
        }
        last = Some(step.kind);
    }
    let changes = plan
        .steps
        .iter()
        .filter(|s| s.kind == StepKind::BranchChange);
    println!(
        "{} branch change(s), {:.1} cm of foot B's path",
        changes.count(),
        plan.length_cm()
    );
    Ok(())
}
