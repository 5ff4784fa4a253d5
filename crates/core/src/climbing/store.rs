//! The climb's footholds, made lazily: a beam's lattice footholds are
//! generated the first time a stance the search expands has it within a
//! step's reach, and kept in a grid of cells by pivot, so that the
//! footholds within reach of a foot are found without looking at the
//! others. A climb's cost so follows its route, not the structure.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::face::{Foothold, Lattice};
use crate::collision::Obb;
use crate::kinematics::Pose;
use crate::robot::Robot;
use crate::structure::BeamSet;

/// Bytes a generated foothold holds (foothold, pose, distance to the goal,
/// its grid entry): the basis of `--max-memory`'s refusal.
pub const BYTES_PER_FOOTHOLD: u64 = 160;

/// The footholds generated so far, their world poses and distances to
/// the goal (index-aligned), and the grid over their pivots.
pub(super) struct Holds<'a> {
    robot: &'a Robot,
    beams: &'a BeamSet,
    lattice: Lattice,
    /// The footholds, in the order they were made.
    pub(super) list: Vec<Foothold>,
    /// Their world poses.
    pub(super) poses: Vec<Pose>,
    /// Each pivot's distance to the goal less its height over a face (cm).
    pub(super) to_goal: Vec<f64>,
    /// Whether beam k's lattice footholds were made.
    made: Vec<bool>,
    /// Cell size (cm) and the footholds whose pivot lies in each cell.
    cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
    goal_distance: Box<dyn Fn(&Pose) -> f64 + Sync + 'a>,
}

impl<'a> Holds<'a> {
    /// The store of `beams`' lattice footholds, seeded with `fixed` (the
    /// start's and an exact goal's, in that order), with cells of `cell`
    /// cm and `goal_distance` for each pivot.
    pub(super) fn new(
        robot: &'a Robot,
        beams: &'a BeamSet,
        lattice: Lattice,
        fixed: &[Foothold],
        cell: f64,
        goal_distance: impl Fn(&Pose) -> f64 + Sync + 'a,
    ) -> Self {
        let mut holds = Holds {
            robot,
            beams,
            lattice,
            list: Vec::new(),
            poses: Vec::new(),
            to_goal: Vec::new(),
            made: vec![false; beams.len()],
            cell,
            cells: HashMap::new(),
            goal_distance: Box::new(goal_distance),
        };
        for h in fixed {
            holds.push(*h);
        }
        holds
    }

    /// Number of footholds made.
    pub(super) fn len(&self) -> usize {
        self.list.len()
    }

    fn key(&self, p: &Vector3<f64>) -> [i64; 3] {
        [0, 1, 2].map(|i| (p[i] / self.cell).floor() as i64)
    }

    fn push(&mut self, h: Foothold) {
        let pose = h.pose(self.robot, self.beams);
        let key = self.key(&pose.translation.vector);
        self.cells
            .entry(key)
            .or_default()
            .push(self.list.len() as u32);
        self.to_goal.push((self.goal_distance)(&pose));
        self.poses.push(pose);
        self.list.push(h);
    }

    /// Whether a foot can stand on `h`: its box is inside no beam (at a
    /// joint, a face point may lie inside the next member).
    pub(super) fn is_free(robot: &Robot, beams: &BeamSet, h: &Foothold) -> bool {
        let pose = h.pose(robot, beams);
        let foot = Obb::foot(robot, &pose.translation.vector, pose.rotation.matrix());
        beams.penetrated_by(&foot).is_empty()
    }

    /// Makes the footholds of every beam within `radius` (cm) of `point`
    /// (world) not made yet, beam by beam in index order, and in parallel.
    pub(super) fn grow(&mut self, point: &Vector3<f64>, radius: f64) {
        use rayon::prelude::*;
        let todo: Vec<usize> = self
            .beams
            .near(point, radius)
            .into_iter()
            .map(|k| k as usize)
            .filter(|&k| !self.made[k] && self.beams[k].collide)
            .collect();
        if todo.is_empty() {
            return;
        }
        let (robot, beams, lattice) = (self.robot, self.beams, self.lattice);
        let made: Vec<Vec<Foothold>> = todo
            .par_iter()
            .map(|&k| {
                let mut on = lattice.footholds_on(robot, beams, k);
                on.retain(|h| Self::is_free(robot, beams, h));
                on
            })
            .collect();
        for (k, on) in todo.into_iter().zip(made) {
            self.made[k] = true;
            for h in on {
                self.push(h);
            }
        }
    }

    /// The footholds (ascending) whose pivot lies within `radius` of
    /// `point`, among those made.
    pub(super) fn near(&self, point: &Vector3<f64>, radius: f64) -> Vec<usize> {
        let lo = self.key(&point.add_scalar(-radius));
        let hi = self.key(&point.add_scalar(radius));
        let mut out = Vec::new();
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let Some(cell) = self.cells.get(&[x, y, z]) else {
                        continue;
                    };
                    out.extend(
                        cell.iter().map(|&j| j as usize).filter(|&j| {
                            (self.poses[j].translation.vector - point).norm() <= radius
                        }),
                    );
                }
            }
        }
        out.sort_unstable();
        out
    }
}
