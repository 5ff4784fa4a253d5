//! Climbing a structure (the paper's stated future work): structure files
//! (`file.rs`), beam faces and footholds (`face.rs`), the role swap between the feet (`swap.rs`), and
//! stances — one foot fixed, whether a foothold is reachable by the other
//! (`stance.rs`), and one step: the moving foot's motion from foothold to
//! foothold, retreat and approach along the faces' normals (`step.rs`);
//! the climb: the stance graph searched for the fewest steps, the motions
//! planned on the route (`search.rs`). Frames: the world frame of the structure; a stance's
//! model frame {A} is the fixed foot's. Lengths in cm, angles in radians
//! in postures and degrees in footholds' yaws.

mod face;
mod file;
mod graph;
mod members;
mod moves;
mod open;
mod plan;
mod report;
mod search;
mod sections;
mod stance;
mod step;
mod store;
mod swap;
#[cfg(test)]
mod tests;
mod timed;
mod tour;

pub use face::{Face, FaceFrame, Foothold, Lattice};
pub use file::{ClimbStructure, Foot, Goal};
pub use plan::climb_from;
pub use report::{ClimbReport, FootholdRecord, PoseRecord, SampleRecord, Source, StepRecord};
pub use search::{
    Climb, ClimbOptions, ClimbOutcome, ClimbStep, NoClimb, STEP_ITERATIONS, candidate_footholds,
};
pub use sections::Section;
pub use stance::{Reach, foothold_reach, structure_in};
#[cfg(test)]
pub(crate) use stance::{certify_reach, postures_at, seen_by};
#[cfg(test)]
pub(crate) use step::plan_step;
pub use step::world_pose;
pub use swap::{relative_pose, swap_roles};
pub use timed::ClimbTimeline;
pub use tour::{EXACT_GOALS, climb};
