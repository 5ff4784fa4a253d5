//! Where the follower blocks, a plan goes on in the joint space — on the
//! slice's IK manifold ([`PlaneSpace`]): foot B stays on the slice (its
//! fixed coordinates and the layer's orientation) and on the branch, and
//! RRT-Connect joins the robot's posture to postures at the next route
//! node (its witness and other feasible decisions there), or at the goal.
//! Every step found is a feasible posture within the continuity bound of
//! the previous one in every joint.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand::rngs::SmallRng;

use super::step::{PlanStep, Planner, StepKind};
use crate::feasibility::assess_in;
use crate::kinematics::{Branch, Case, Decision};
use crate::motion::{Budget, PlanePoint, PlaneSpace, RrtOptions, Space, Turn, rrt_connect};
use crate::robot::Robot;
use crate::workspace::Workspace;

/// Extra goal decisions drawn at a target position (besides its witness).
const GOAL_DRAWS: usize = 400;

/// Most goal configurations kept per target position.
const GOAL_KEPT: usize = 12;

/// Random shortcut attempts on a joint segment.
const SHORTCUTS: usize = 100;

/// The budget and seed of one connection on the manifold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Connect {
    /// Iterations of RRT-Connect.
    pub iterations: usize,
    /// Seed of the search and of the goal draws.
    pub seed: u64,
}

/// What one connection did: its path, or the iterations it used.
pub(crate) enum Connected {
    /// The steps after `from`, the last at a target.
    Found(Vec<PlanStep>),
    /// No goal configuration at any target is feasible.
    NoGoal,
    /// The budget ran out.
    Budget {
        /// Iterations used.
        iterations: usize,
    },
}

/// Where a connection should end: foot B's position and γ, with known
/// feasible decisions there and whether to draw more.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Aim {
    /// Foot B's position in {A} (cm).
    pub position: Vector3<f64>,
    /// γ of the orientation (degrees; 0 without a stack).
    pub gamma_deg: f64,
    /// Decisions to end at (e.g. the node's witness).
    pub decisions: Vec<Decision>,
    /// Whether other feasible decisions there are drawn too.
    pub draw: bool,
    /// σ2 to end on (the decisions' branch; σ1 is the robot's): `None`,
    /// either.
    pub sigma2: Option<i8>,
}

/// Whether a connection from `from` may end on `to`: the same branch, or,
/// in case 1, the other σ2 of the same σ1 — the two sheets the search
/// spans there, joined where cos θA = 0 (a hip flip). σ1 never changes on
/// a slice or stack of one case.
pub(crate) fn reaches_branch(ws: &Workspace, from: Branch, to: Branch) -> bool {
    from == to || (ws.case == Case::One && from.sigma1() == to.sigma1())
}

/// The slice's box of foot B's positions: per axis [min, max] (cm).
fn slice_box(ws: &Workspace) -> [[f64; 2]; 3] {
    ws.slice.grid.axes.map(|a| [a.min, a.max])
}

/// Goal configurations at `position`: the given decisions first, then
/// feasible draws, at most [`GOAL_KEPT`].
fn goal_points(space: &PlaneSpace, target: &Aim, rng: &mut SmallRng) -> Vec<PlanePoint> {
    let (position, gamma_deg) = (target.position, target.gamma_deg);
    let mut out: Vec<PlanePoint> = target
        .decisions
        .iter()
        .map(|d| {
            let c = space.point(position, gamma_deg, *d);
            PlanePoint {
                sigma2: target.sigma2.unwrap_or(c.sigma2),
                ..c
            }
        })
        .filter(|c| space.is_valid(c))
        .collect();
    let draws = if target.draw { GOAL_DRAWS } else { 0 };
    for _ in 0..draws {
        if out.len() >= GOAL_KEPT {
            break;
        }
        let drawn = space.sample(rng);
        let c = PlanePoint {
            position,
            gamma_deg,
            sigma2: target.sigma2.unwrap_or(drawn.sigma2),
            ..drawn
        };
        if space.is_valid(&c) {
            out.push(c);
        }
    }
    out
}

/// Joins `from` to a posture at one of `targets` (foot B's positions on
/// the slice, each with known feasible decisions, e.g. the node's witness)
/// on `from`'s branch and orientation; the steps are [`Planner::Joint`].
pub(crate) fn connect(
    robot: &Robot,
    ws: &Workspace,
    from: &PlanStep,
    targets: &[Aim],
    (step, turn_step_deg): (f64, f64),
    bound: crate::motion::ContinuityBound,
    budget: Connect,
) -> Connected {
    let mut space = PlaneSpace::new(
        robot,
        &ws.structure,
        &from.rotation,
        from.branch,
        slice_box(ws),
        step,
        bound,
    );
    if let Some(sweep) = &ws.slice.sweep {
        let turn = Turn {
            axis: sweep.axis,
            base: ws.slice.rotation,
            range: (!sweep.wraps()).then_some([sweep.from_deg, sweep.to_deg]),
            step_deg: turn_step_deg,
        };
        space = space.with_turn(from.gamma_deg, turn);
    }
    // In case 1 the two branches of the robot's σ1 join where cos θA = 0:
    // the search may cross there (a hip flip), anywhere on the slice.
    if reaches_branch(
        ws,
        from.branch,
        from.branch.with_sigma2(-from.branch.sigma2()),
    ) {
        space = space.with_both_sheets();
    }
    let mut rng = SmallRng::seed_from_u64(budget.seed);
    let goals: Vec<PlanePoint> = targets
        .iter()
        .flat_map(|t| goal_points(&space, t, &mut rng))
        .collect();
    if goals.is_empty() {
        return Connected::NoGoal;
    }
    let start = space.point(from.position, from.gamma_deg, from.decision);
    let options = RrtOptions {
        seed: budget.seed,
        budget: Budget {
            max_iterations: budget.iterations,
            time_limit: None,
        },
        extend: 4.0,
        resolution: 1.0,
        shortcut_attempts: SHORTCUTS,
    };
    let Ok(search) = rrt_connect(&space, &[start], &goals, &options) else {
        return Connected::NoGoal;
    };
    match search.outcome {
        Ok(c) => Connected::Found(steps_of(robot, ws, &space, from, &c.path)),
        Err(_) if search.stats.goal_nodes == 0 => Connected::NoGoal,
        Err(_) => Connected::Budget {
            iterations: search.stats.iterations,
        },
    }
}

/// The plan steps of a manifold path (its first point is `from`'s); where
/// the path passes from one sheet to the other, the fold configuration on
/// the first sheet and then, at the same pose, on the second (a branch
/// change).
fn steps_of(
    robot: &Robot,
    ws: &Workspace,
    space: &PlaneSpace,
    from: &PlanStep,
    path: &[PlanePoint],
) -> Vec<PlanStep> {
    let mut out: Vec<PlanStep> = Vec::with_capacity(path.len() + 2);
    for pair in path.windows(2) {
        let [a, c] = [&pair[0], &pair[1]];
        if a.sigma2 != c.sigma2 {
            let (fa, fb) = space
                .fold_between(a, c)
                .expect("the path's sheet changes were checked");
            push_step(robot, ws, space, from, &mut out, &fa, StepKind::Move);
            push_step(
                robot,
                ws,
                space,
                from,
                &mut out,
                &fb,
                StepKind::BranchChange,
            );
        }
        push_step(robot, ws, space, from, &mut out, c, StepKind::Move);
    }
    out
}

/// Appends the step at configuration `c`: a self-motion when foot B has
/// not moved since the previous step (a move otherwise, or `kind` for a
/// branch change).
fn push_step(
    robot: &Robot,
    ws: &Workspace,
    space: &PlaneSpace,
    from: &PlanStep,
    out: &mut Vec<PlanStep>,
    c: &PlanePoint,
    kind: StepKind,
) {
    let prev = out.last().unwrap_or(from);
    let posture = space.posture(c).expect("the path's points were checked");
    let still = (c.position - prev.position).norm() < 1e-12
        && ws.slice.gamma_change(prev.gamma_deg, c.gamma_deg).abs() < 1e-12;
    let kind = match kind {
        StepKind::Move if still => StepKind::SelfMotion,
        k => k,
    };
    let jump = space.bound().posture_distance(&prev.posture, &posture);
    out.push(PlanStep {
        position: c.position,
        gamma_deg: ws.slice.normalise_gamma(c.gamma_deg),
        rotation: space.rotation(c),
        branch: space.branch_of(c),
        decision: posture.decision(),
        posture,
        jump,
        assessment: assess_in(robot, &posture, &ws.structure),
        kind,
        planner: Planner::Joint,
    });
}
