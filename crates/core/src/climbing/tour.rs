//! Tours (`[climb] goals = [...]`): visit every goal from the start, in the
//! order of fewest total steps, each leg a climb (`plan.rs`) from the stance
//! and posture the previous leg ended in. Up to [`EXACT_GOALS`] goals the
//! order is exact over all orders: a depth-first search over orders, the
//! nearest goal first, a prefix dropped when its steps plus a lower bound
//! of the rest (the farthest remaining goal's distance over a step's reach)
//! cannot beat the best tour found. Beyond, the nearest goal next (by that
//! bound), a stated heuristic.

use std::time::Instant;

use super::face::Foothold;
use super::file::{ClimbStructure, Foot, Goal};
use super::graph::goal_distance;
use super::plan::climb_from;
use super::search::{Climb, ClimbOptions, ClimbOutcome, NoClimb};
use crate::error::Result;
use crate::kinematics::Posture;
use crate::mechanism::leg_length_range;
use crate::robot::Robot;

/// Most goals whose order is searched exactly.
pub const EXACT_GOALS: usize = 8;

/// Plans a climb of `s` (`plan.rs`), or its tour when it has one (this
/// module's docs). `Err` for invalid options; no climb is
/// [`ClimbOutcome::NoPath`] with the reason.
pub fn climb(robot: &Robot, s: &ClimbStructure, options: &ClimbOptions) -> Result<Climb> {
    if s.beams.gravity().is_some() {
        // Every statics key, before any work (the error names the first
        // missing), and a start stance that holds under gravity.
        crate::statics::StaticsParams::of(robot)?;
        let fixed = s.start[0].pose(robot, &s.beams);
        super::stance::check_stance(robot, &s.beams, &fixed, &s.start[1], "climb.start")?;
    }
    if s.tour.len() > 1 {
        return plan_tour(robot, s, options);
    }
    climb_from(robot, s, options, None)
}

/// Where a tour stands between legs: the physical feet's footholds and the
/// robot's posture (with the foot that holds in it).
#[derive(Clone)]
struct Stand {
    holds: [Foothold; 2],
    posture: Option<(Foot, Posture)>,
}

/// The tour's search state.
struct Search<'a> {
    robot: &'a Robot,
    s: &'a ClimbStructure,
    options: &'a ClimbOptions,
    reach: f64,
    /// The best tour: total steps, order, legs.
    best: Option<(usize, Vec<usize>, Vec<Climb>)>,
    /// The legs planned, and the last failure's reason.
    planned: usize,
    last_failure: Option<String>,
}

impl Search<'_> {
    /// The climb from `stand` to goal `g`.
    fn leg(&mut self, stand: &Stand, g: usize) -> Result<Climb> {
        let s = ClimbStructure {
            start: stand.holds,
            goal: self.s.tour[g].clone(),
            tour: Vec::new(),
            ..self.s.clone()
        };
        self.planned += 1;
        climb_from(self.robot, &s, self.options, stand.posture)
    }

    /// A lower bound on the steps from `stand` to goal `g`: 0 on it, else
    /// the nearer foot's distance over a step's reach (at least 1).
    fn bound(&self, stand: &Stand, g: usize) -> usize {
        let (robot, beams, goal) = (self.robot, &self.s.beams, &self.s.tour[g]);
        let on = |h: &Foothold| match goal {
            Goal::Beam(b) => h.beam == *b,
            Goal::Foothold(_, f) => f == h,
        };
        if stand.holds.iter().any(on) {
            return 0;
        }
        let d = stand
            .holds
            .iter()
            .map(|h| goal_distance(robot, beams, goal, &h.pose(robot, beams)))
            .fold(f64::INFINITY, f64::min);
        ((d / self.reach).ceil() as usize).max(1)
    }

    /// The remaining goals, nearest (by [`Search::bound`]) first.
    fn by_bound(&self, stand: &Stand, left: &[usize]) -> Vec<(usize, usize)> {
        let mut v: Vec<(usize, usize)> = left.iter().map(|&g| (self.bound(stand, g), g)).collect();
        v.sort_unstable();
        v
    }

    /// Depth-first over the orders of `left` from `stand`, after `steps`
    /// steps and the legs `done` (their goals `order`).
    fn explore(
        &mut self,
        stand: &Stand,
        left: &[usize],
        steps: usize,
        order: &mut Vec<usize>,
        done: &mut Vec<Climb>,
    ) -> Result<()> {
        if left.is_empty() {
            if self.best.as_ref().is_none_or(|b| steps < b.0) {
                self.best = Some((steps, order.clone(), done.clone()));
            }
            return Ok(());
        }
        let ranked = self.by_bound(stand, left);
        let farthest = ranked.last().map_or(0, |r| r.0);
        if self.best.as_ref().is_some_and(|b| steps + farthest >= b.0) {
            return Ok(());
        }
        for (bound, g) in ranked {
            if self.best.as_ref().is_some_and(|b| steps + bound >= b.0) {
                continue;
            }
            let c = self.leg(stand, g)?;
            if c.outcome != ClimbOutcome::Found {
                if let ClimbOutcome::NoPath { reason } = &c.outcome {
                    self.last_failure = Some(format!("goal {g}: {reason}"));
                }
                continue;
            }
            let next = end_of(stand, &c);
            let rest: Vec<usize> = left.iter().copied().filter(|&k| k != g).collect();
            order.push(g);
            let n = c.steps.len();
            done.push(c);
            self.explore(&next, &rest, steps + n, order, done)?;
            done.pop();
            order.pop();
        }
        Ok(())
    }

    /// The nearest remaining goal next, each leg planned once.
    fn greedy(&mut self, start: &Stand) -> Result<()> {
        let mut stand = start.clone();
        let mut left: Vec<usize> = (0..self.s.tour.len()).collect();
        let (mut order, mut done, mut steps) = (Vec::new(), Vec::new(), 0);
        while !left.is_empty() {
            let ranked = self.by_bound(&stand, &left);
            let mut reached = None;
            for (_, g) in ranked {
                let c = self.leg(&stand, g)?;
                match &c.outcome {
                    ClimbOutcome::Found => {
                        reached = Some((g, c));
                        break;
                    }
                    ClimbOutcome::NoPath { reason } => {
                        self.last_failure = Some(format!("goal {g}: {reason}"));
                    }
                }
            }
            let Some((g, c)) = reached else {
                return Ok(());
            };
            stand = end_of(&stand, &c);
            steps += c.steps.len();
            left.retain(|&k| k != g);
            order.push(g);
            done.push(c);
        }
        self.best = Some((steps, order, done));
        Ok(())
    }
}

/// Where a leg ends: its last step's footholds and posture.
fn end_of(stand: &Stand, c: &Climb) -> Stand {
    let mut holds = stand.holds;
    let mut posture = stand.posture;
    for st in &c.steps {
        holds[usize::from(st.moving == Foot::B)] = st.to;
        posture = Some(st.end_posture());
    }
    Stand { holds, posture }
}

/// Plans the tour of `s` (`s.tour`, two goals or more).
fn plan_tour(robot: &Robot, s: &ClimbStructure, options: &ClimbOptions) -> Result<Climb> {
    let clock = Instant::now();
    let mut search = Search {
        robot,
        s,
        options,
        reach: 2.0 * leg_length_range(robot).hi + robot.geometry.t,
        best: None,
        planned: 0,
        last_failure: None,
    };
    let start = Stand {
        holds: s.start,
        posture: None,
    };
    if s.tour.len() <= EXACT_GOALS {
        let all: Vec<usize> = (0..s.tour.len()).collect();
        search.explore(&start, &all, 0, &mut Vec::new(), &mut Vec::new())?;
    } else {
        search.greedy(&start)?;
    }
    let mut out = Climb {
        outcome: ClimbOutcome::Found,
        steps: Vec::new(),
        footholds: 0,
        footholds_tried: 0,
        footholds_proved: 0,
        motions_planned: 0,
        motions_failed: 0,
        motions_skipped: 0,
        legs: 0,
        goals_order: Vec::new(),
        time_s: 0.0,
    };
    match search.best {
        Some((_, order, legs)) => {
            for (k, c) in legs.into_iter().enumerate() {
                out.footholds += c.footholds;
                out.footholds_tried += c.footholds_tried;
                out.footholds_proved += c.footholds_proved;
                out.motions_planned += c.motions_planned;
                out.motions_failed += c.motions_failed;
                out.motions_skipped += c.motions_skipped;
                out.legs += c.legs;
                out.steps.extend(c.steps.into_iter().map(|mut st| {
                    st.leg = k;
                    st
                }));
            }
            out.goals_order = order;
        }
        None => {
            out.outcome = ClimbOutcome::NoPath {
                reason: NoClimb::Tour {
                    goals: s.tour.len(),
                    legs: search.planned,
                    last: search.last_failure,
                },
            };
        }
    }
    out.time_s = clock.elapsed().as_secs_f64();
    Ok(out)
}
