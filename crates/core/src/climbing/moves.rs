//! A route's motions, step by step (`plan.rs` searches the routes): each
//! step planned from the posture the one before ended in, a motion found
//! before from the same posture re-used, and a move like failed ones given
//! a fifth of the budget, or skipped past [`SKIP_AFTER`] of them.

use super::face::Foothold;
use super::file::Foot;
use super::graph::Graph;
use super::open::Stance;
use super::search::{Climb, ClimbStep};
use super::step::plan_step_from;
use super::swap::{relative_pose, swap_roles};
use crate::kinematics::Posture;
use crate::motion::Start;
use crate::planning::{PlanOutcome, PosePlanOptions};

/// How far (cm) two footholds on one face may lie apart and count as
/// the same place for [`motion_options`].
const SIMILAR_CM: f64 = 10.0;

/// The share of the step's RRT-Connect budget a motion gets when one like
/// it failed: 1/5.
const SIMILAR_BUDGET_SHARE: usize = 5;

/// Failed moves like a move past which it is failed without planning
/// (while [`Graph::skip_similar`]).
pub(super) const SKIP_AFTER: usize = 2;

/// How many of the moves that failed are like the move of one foot from
/// `from` to `to` while the other holds on `fixed`: each of the three
/// footholds on the same face within [`SIMILAR_CM`] of the failed move's,
/// whatever the yaw. Failures cluster: the footholds a lattice puts a few
/// cm apart around an obstacle fail alike, and a route planned again after
/// a failure tries the next of them.
pub(super) fn similar_failures(
    failed: &[(Foothold, Foothold, Foothold)],
    (fixed, from, to): (&Foothold, &Foothold, &Foothold),
) -> usize {
    let near = |a: &Foothold, b: &Foothold| {
        a.beam == b.beam
            && a.face == b.face
            && (a.at[0] - b.at[0]).hypot(a.at[1] - b.at[1]) <= SIMILAR_CM
    };
    failed
        .iter()
        .filter(|(f, a, t)| near(f, fixed) && near(a, from) && near(t, to))
        .count()
}

/// The pose planner's options for a move `similar` failed moves are like
/// ([`similar_failures`]): the climb's, but a fifth of the RRT-Connect
/// budget when there is one. A move that succeeds mostly does so well
/// within the smaller budget (the bridge's successful steps take
/// 0.005–0.08 s, a failure at the whole budget 0.3–0.4 s), and one that
/// does not is one more failed edge, found five times cheaper.
fn motion_options(graph: &Graph, similar: usize) -> PosePlanOptions {
    let mut options = graph.options.motion;
    if similar > 0 {
        let budget = &mut options.joint.budget.max_iterations;
        *budget = (*budget / SIMILAR_BUDGET_SHARE).max(1);
    }
    options
}

/// The exact bits of a posture, to key the motions planned from it.
fn posture_bits(q: &Posture) -> [u64; 8] {
    [
        q.phi1_a, q.phi2_a, q.psi_a, q.theta_a, q.phi1_b, q.phi2_b, q.psi_b, q.theta_b,
    ]
    .map(f64::to_bits)
}

/// The motions of `route`, step after step, from `posture` (the robot's,
/// with the physical foot that holds in it; `None`: any posture at the
/// route's first stance); on a failure, the edge and why. A motion found
/// before from the same posture is taken from [`Graph::motions`].
pub(super) fn execute(
    graph: &mut Graph,
    route: &[Stance],
    out: &mut Climb,
    mut posture: Option<(Foot, Posture)>,
) -> std::result::Result<Vec<ClimbStep>, ((Stance, Stance), String)> {
    let (robot, beams) = (graph.robot, &graph.s.beams);
    let mut steps: Vec<ClimbStep> = Vec::new();
    for w in route.windows(2) {
        let (st, to) = (w[0], w[1]);
        let moving = if st[0] != to[0] { Foot::A } else { Foot::B };
        let (m, f) = match moving {
            Foot::A => (0, 1),
            Foot::B => (1, 0),
        };
        let fixed_foot = moving.other();
        let start = match posture {
            Some((held, q)) if held == fixed_foot => Start::Postures(vec![q]),
            Some((_, q)) => Start::Postures(vec![swap_roles(&q)]),
            None => Start::Pose(relative_pose(
                &graph.holds.poses[st[f]],
                &graph.holds.poses[st[m]],
            )),
        };
        let list = &graph.holds.list;
        let (fixed, from, target) = (list[st[f]], list[st[m]], list[to[m]]);
        let key = ((st, to), posture.map(|(held, q)| (held, posture_bits(&q))));
        let motion = match graph.motions.get(&key) {
            Some(motion) => motion.clone(),
            None => {
                let similar = similar_failures(&graph.failed_moves, (&fixed, &from, &target));
                if graph.skip_similar && similar >= SKIP_AFTER {
                    out.motions_skipped += 1;
                    graph.skipped.insert((st, to));
                    return Err((
                        (st, to),
                        format!(
                            "not planned: {similar} moves like it failed (each foothold on the same face within {SIMILAR_CM} cm)"
                        ),
                    ));
                }
                out.motions_planned += 1;
                let options = motion_options(graph, similar);
                let planned = match plan_step_from(robot, beams, &fixed, &start, &target, &options)
                {
                    Ok(p) if p.plan.outcome == PlanOutcome::Found => Ok(p.plan),
                    Ok(p) => Err(p.plan.describe()),
                    Err(e) => Err(e.to_string()),
                };
                match planned {
                    Ok(motion) => {
                        graph.motions.insert(key, motion.clone());
                        motion
                    }
                    Err(why) => {
                        out.motions_failed += 1;
                        graph.failed_moves.push((fixed, from, target));
                        return Err(((st, to), why));
                    }
                }
            }
        };
        let step = ClimbStep {
            moving,
            fixed,
            fixed_pose: graph.holds.poses[st[f]],
            from,
            to: target,
            motion,
            candidates: Vec::new(),
            leg: 0,
        };
        posture = Some(step.end_posture());
        steps.push(step);
    }
    Ok(steps)
}
