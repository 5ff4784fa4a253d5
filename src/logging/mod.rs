//! The Rerun logging layer: the robot, the workspace, trajectory attempts
//! and barrier inspections, streamed live or saved to an `.rrd` file.
//!
//! Entity tree (frame {A}, cm, y up):
//! - `world` — view coordinates (right-handed, y up);
//! - `world/scene/beams` — beams of the scene (grey boxes, static);
//! - `world/workspace/<branch>/{reachable,boundary,barrier,closed_by_structure,undecided,uncertain_barrier}` (branch:
//!   [`Branch::path`], e.g. `sigma2_pos`, `sigma1_neg_sigma2_pos`) — static
//!   point clouds per IK branch; `reachable` carries component class ids;
//! - `world/trajectory/robot/*`, `world/trajectory/trace` — on timeline `step`;
//!   `world/trajectory/blocked/*` — the blocked posture, static;
//! - `world/inspection/robot/*`, `world/inspection/node` — on timeline `barrier`;
//! - `world/structure/robot/*`, `world/structure/node` — on timeline
//!   `structure`: postures of the robot alone that the structure forbids;
//! - `plots/actuators/<u1_a…>`, `plots/separation` — scalars on `step`;
//! - `world/workspace/branch_changes` — nodes where two branches meet
//!   within the continuity bound, static (a stack: layer 0);
//! - `stack/<branch>/{boundary,barrier}_surface`, `stack/branch_changes`,
//!   `stack/plan/*` — a stack of planes as the space (p_x, p_y, γ·0.5 cm/°);
//! - `world/plan/{route,robot/*,foot_b,branch_changes}` — a planned motion,
//!   the robot on timeline `step`; `plots/gamma` its γ;
//! - `world/forward/points` — foot B's positions sampled by forward
//!   kinematics (`hyrecro forward`), static;
//! - `events` — text log (start, blocked step, inspections); `summary` — static text.

mod blueprint;
mod climb;
mod clouds;
mod compare;
mod decision;
mod error;
mod follow;
mod layout;
mod plan;
mod pose_plan;
mod robot;
mod slice2d;
pub mod surface;
pub mod sweep;
mod ticks;
mod trajectory;
mod workspace;

use std::path::PathBuf;
use std::time::Duration;

use hyrecro_core::files::Unfinished;
use rerun::{Color, Quaternion, RecordingStream};

pub use self::climb::log_climb;
pub use self::compare::{Compared, log_compare, summary as compare_summary};
pub use self::error::{Error, Result};
pub use self::follow::{FOLLOW_CAMERA, FOLLOW_FOV_DEG};
pub use self::plan::{log_plan, log_plan_in};
pub use self::pose_plan::log_pose_plan;
pub(crate) use self::robot::RobotColumns;
pub use self::robot::{log_robot, log_robot_as};
pub use self::trajectory::{log_attempt_static, log_closed, log_inspections, log_trajectory};
pub use self::workspace::{log_forward, log_scene, log_workspace};
use crate::decision::PoseSolutions;
use crate::forward::ForwardCloud;
use crate::inspect::{BarrierInspection, ClosedPosture};
use crate::kinematics::Branch;
use crate::planning::Plan;
use crate::robot::Robot;
use crate::scene::Scene;
use crate::trajectory::{Outcome, Trajectory};
use crate::workspace::Workspace;

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Sink {
    /// Save to an `.rrd` file (written to a temporary file, renamed by [`Recorder::finish`]).
    Save(PathBuf),
    /// Start the `rerun` viewer (must be on PATH) and stream to it; the
    /// viewer listens for further streams on `bind` only (e.g. 127.0.0.1).
    Spawn {
        /// The address the spawned viewer's gRPC server binds to.
        bind: String,
    },
    /// Stream to a running viewer at this gRPC URL.
    Connect(String),
}

/// The address a spawned viewer binds to unless told otherwise: this
/// machine only (the `rerun` CLI's own default, 0.0.0.0, would let anyone on
/// the network stream to it).
pub const DEFAULT_SPAWN_BIND: &str = "127.0.0.1";

/// How long [`Recorder::finish`] waits for a viewer to take the recording.
pub const DELIVERY_TIMEOUT: Duration = Duration::from_secs(10);

/// An open recording and, when saving, its temporary and final paths.
pub struct Recorder {
    /// The Rerun recording stream.
    pub rec: RecordingStream,
    save: Option<(tempfile::TempPath, PathBuf, Unfinished)>,
    /// Where a streamed recording goes, for messages.
    target: String,
}

/// Application id of every recording (the viewer groups recordings by it).
pub const APP_ID: &str = "hyrecro";

impl Recorder {
    /// Opens a recording on `sink`. For [`Sink::Save`] the output directory is
    /// checked (a temporary file is created in it) before anything is computed.
    pub fn new(sink: &Sink) -> Result<Self> {
        let builder = rerun::RecordingStreamBuilder::new(APP_ID);
        match sink {
            Sink::Save(path) => {
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let tmp = tempfile::Builder::new()
                    .prefix(".hyrecro-")
                    .suffix(".rrd.tmp")
                    .tempfile_in(&dir)
                    .map_err(|e| Error::io(&dir, e))?
                    .into_temp_path();
                let listed = Unfinished::new(&tmp);
                let rec = builder.save(&tmp)?;
                Ok(Recorder {
                    rec,
                    save: Some((tmp, path.clone(), listed)),
                    target: path.display().to_string(),
                })
            }
            Sink::Spawn { bind } => {
                if !on_path("rerun") {
                    return Err(Error::Viewer(
                        "--spawn needs the `rerun` viewer on PATH: pip install rerun-sdk==0.36.3"
                            .into(),
                    ));
                }
                let options = rerun::SpawnOptions {
                    extra_args: vec![format!("--bind={bind}")],
                    ..Default::default()
                };
                Ok(Recorder {
                    rec: builder.spawn_opts(&options)?,
                    save: None,
                    target: "the spawned viewer".into(),
                })
            }
            Sink::Connect(url) => Ok(Recorder {
                rec: builder.connect_grpc_opts(url.clone())?,
                save: None,
                target: url.clone(),
            }),
        }
    }

    /// Flushes the recording and, when saving, renames the temporary file to
    /// its final path. Returns the saved path. A viewer that does not take
    /// the recording within [`DELIVERY_TIMEOUT`] is an error.
    pub fn finish(self) -> Result<Option<PathBuf>> {
        let Recorder { rec, save, target } = self;
        match save {
            Some((tmp, path, _listed)) => {
                rec.flush_blocking()?;
                drop(rec);
                hyrecro_core::files::make_readable(&tmp).map_err(|e| Error::io(&path, e))?;
                tmp.persist(&path).map_err(|e| Error::io(&path, e.error))?;
                Ok(Some(path))
            }
            None => {
                if let Err(e) = rec.flush_with_timeout(DELIVERY_TIMEOUT) {
                    // The stream cannot be shut down cleanly without a
                    // viewer (its sink would keep retrying): leave it to
                    // the end of the process.
                    std::mem::forget(rec);
                    return Err(Error::Viewer(format!(
                        "could not deliver the recording to {target} ({e}; waited at most {} s): is a viewer running there?",
                        DELIVERY_TIMEOUT.as_secs()
                    )));
                }
                drop(rec);
                Ok(None)
            }
        }
    }
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// Colour of a branch, in the order of `docs/model.md`: blue and red as in
/// the paper's figures for σ2 = +1 / −1, then green and orange.
pub fn branch_color(branch: Branch) -> [u8; 3] {
    match (branch.sigma1(), branch.sigma2()) {
        (None | Some(1), 1) => [40, 110, 230],
        (None | Some(1), _) => [220, 50, 50],
        (_, 1) => [40, 170, 80],
        _ => [240, 150, 30],
    }
}

/// Colours of everything else the viewer draws (RGBA).
pub mod colors {
    /// Internal barrier nodes: bright yellow, unlike every branch.
    pub const BARRIER: [u8; 3] = [255, 225, 0];
    /// Leg A's boxes (teal).
    pub const LEG_A: [u8; 4] = [0, 150, 136, 255];
    /// Leg B's boxes (purple).
    pub const LEG_B: [u8; 4] = [150, 90, 200, 255];
    /// Leg A's actuators (dark teal).
    pub const ACTUATOR_A: [u8; 3] = [20, 90, 80];
    /// Leg B's actuators (dark purple).
    pub const ACTUATOR_B: [u8; 3] = [90, 40, 130];
    /// Colliding boxes, actuators outside their limits, a blocked target.
    pub const COLLISION: [u8; 4] = [255, 0, 0, 255];
    /// The hip box.
    pub const HIP_BOX: [u8; 4] = [60, 60, 60, 255];
    /// Hip axis A, hip axis B.
    pub const HIP_AXES: [[u8; 3]; 2] = [[0, 120, 110], [120, 60, 170]];
    /// Beams of the structure that are obstacles (drawn translucent).
    pub const BEAM: [u8; 4] = [150, 150, 150, 110];
    /// Beams that are drawn only (`collide = false`, `--no-structure`).
    pub const BEAM_DRAWN_ONLY: [u8; 4] = [200, 200, 200, 50];
    /// Nodes the robot alone reaches and the structure closes.
    pub const CLOSED: [u8; 3] = [110, 110, 110];
    /// Certified method: nodes neither proved unreachable nor found
    /// reachable (magenta, unlike every branch and the barriers).
    pub const UNDECIDED: [u8; 3] = [235, 0, 235];
    /// Certified method: barrier nodes next to undecided ones (cyan: a
    /// barrier that may be a gap in the proof).
    pub const UNCERTAIN: [u8; 3] = [0, 225, 255];
    /// Foot B's positions sampled by forward kinematics.
    pub const FORWARD: [u8; 3] = [120, 200, 120];
    /// Foot B's trace and target.
    pub const TRACE: [u8; 3] = [20, 20, 20];
    /// Nodes reachable without gravity that gravity closes (brown).
    pub const CLOSED_BY_GRAVITY: [u8; 3] = [140, 80, 30];
    /// Reachable nodes under gravity whose witness holds just (k* = s).
    pub const LOAD_LOW: [u8; 3] = [240, 120, 0];
    /// Reachable nodes under gravity whose witness holds with three times
    /// the safety factor or more.
    pub const LOAD_HIGH: [u8; 3] = [0, 110, 220];
}

/// Under the workspace's gravity, the colours of the reachable `nodes` of
/// branch `bw` by their witnesses' load factors ([`load_colour`]); `None`
/// without gravity.
pub(crate) fn load_colours(
    ws: &crate::Workspace,
    bw: &crate::BranchWorkspace,
    nodes: &[usize],
) -> Option<Vec<Color>> {
    let s = ws.structure.support()?.params.safety_factor;
    Some(
        nodes
            .iter()
            .map(|&i| load_colour(bw.load_factor(i).unwrap_or(0.0), s))
            .collect(),
    )
}

/// The colour of a reachable node whose witness has load factor `k` under
/// safety factor `s`: from [`colors::LOAD_LOW`] at k = s to
/// [`colors::LOAD_HIGH`] at k ≥ 3s.
fn load_colour(k: f64, s: f64) -> Color {
    let t = (((k / s) - 1.0) / 2.0).clamp(0.0, 1.0) as f32;
    let (a, b) = (colors::LOAD_LOW, colors::LOAD_HIGH);
    let mix = |i: usize| (f32::from(a[i]) * (1.0 - t) + f32::from(b[i]) * t) as u8;
    Color::from_rgb(mix(0), mix(1), mix(2))
}

/// Opacity of the body boxes (they enclose the actuators drawn inside).
const BODY_ALPHA: u8 = 70;
/// Opacity of the feet boxes.
const FOOT_ALPHA: u8 = 220;

pub(crate) fn shade(c: [u8; 3], f: f32) -> Color {
    let s = |x: u8| (f32::from(x) * f).min(255.0) as u8;
    Color::from_rgb(s(c[0]), s(c[1]), s(c[2]))
}

/// Sends `columns` (as an archetype serialises them) to entity `path` at
/// the times `index` gives.
pub(crate) fn send_columns<C: IntoIterator<Item = rerun::SerializedComponentColumn>>(
    rec: &RecordingStream,
    path: String,
    index: &[rerun::TimeColumn],
    columns: std::result::Result<C, rerun::SerializationError>,
) -> Result<()> {
    let columns = columns.map_err(rerun::RecordingStreamError::from)?;
    rec.send_columns(path, index.to_vec(), columns)?;
    Ok(())
}

pub(crate) fn vec3(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

pub(crate) fn quat(q: &nalgebra::UnitQuaternion<f64>) -> Quaternion {
    Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// Everything one run logs: the scene, the computed workspace and, when
/// attempted, the trajectory and the barrier inspections.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// The scene (beams, name, description).
    pub scene: &'a Scene,
    /// The robot.
    pub robot: &'a Robot,
    /// The computed workspace of the scene's slice.
    pub workspace: &'a Workspace,
    /// The trajectory attempt, if any (with a plan: the straight line it
    /// is compared with, drawn static).
    pub trajectory: Option<&'a Trajectory>,
    /// A planned and executed motion, if any (timeline `step`).
    pub plan: Option<&'a Plan>,
    /// Barrier inspections (may be empty).
    pub inspections: &'a [BarrierInspection],
    /// Postures the structure forbids (may be empty).
    pub closed: &'a [ClosedPosture],
    /// Foot B's positions sampled by forward kinematics (paper Fig. 1a).
    pub forward: Option<&'a ForwardCloud>,
    /// The IK solutions of single poses (`hyrecro node`; the main job's
    /// blocked step and one barrier node).
    pub decisions: &'a [PoseSolutions],
    /// Log the reachable nodes of a 3D slice as points too (by default its
    /// workspace is drawn as surfaces, the interior would hide them).
    pub interior_points: bool,
}

impl<'a> Run<'a> {
    /// A run of `workspace` on `scene` for `robot`, with nothing else yet.
    pub fn new(scene: &'a Scene, robot: &'a Robot, workspace: &'a Workspace) -> Self {
        Run {
            scene,
            robot,
            workspace,
            trajectory: None,
            plan: None,
            inspections: &[],
            closed: &[],
            forward: None,
            decisions: &[],
            interior_points: false,
        }
    }
}

/// Logs a whole run with the default layout: blueprint, scene and summary,
/// workspace, trajectory (timeline `step`), inspections (timeline
/// `barrier`), postures the structure forbids (timeline `structure`). The
/// time panel opens on the first of these timelines that has data.
pub fn log_run(rec: &RecordingStream, run: &Run) -> Result<()> {
    let (root, time) = layout::layout(run);
    blueprint::send(rec, &root, &time)?;
    log_scene(rec, &run.scene.slice.beams, &summary_markdown(run), true)?;
    log_workspace(rec, run.workspace, run.interior_points)?;
    slice2d::log_slices(rec, run.robot, run.workspace, &layout::timelines(run))?;
    // A plan that moves owns timeline `step`; the trajectory is then its
    // straight line, drawn static.
    match (run.plan, run.trajectory) {
        (Some(p), t) if !p.steps.is_empty() => {
            log_plan(rec, run.robot, run.workspace, p)?;
            slice2d::log_plan_route(rec, run.workspace, p)?;
            if let Some(t) = t {
                log_attempt_static(rec, run.robot, t)?;
            }
        }
        (p, t) => {
            if let Some(t) = t {
                log_trajectory(rec, run.robot, t)?;
                slice2d::log_trace(rec, run.workspace, t)?;
            }
            if let Some(p) = p {
                log_plan(rec, run.robot, run.workspace, p)?;
            }
        }
    }
    log_inspections(rec, run.robot, run.inspections)?;
    log_closed(rec, run.robot, run.workspace, run.closed)?;
    if let Some(cloud) = run.forward {
        log_forward(rec, cloud)?;
    }
    decision::log_decisions(rec, run.robot, run.decisions)?;
    Ok(())
}

/// The recording's summary document (Markdown): the scene, the robot, the
/// workspace's report, the colour legend and the trajectory's outcome.
pub fn summary_markdown(run: &Run) -> String {
    let (scene, ws) = (run.scene, run.workspace);
    let mut s = format!(
        "# {}\n\n{}\n\nRobot: {}\n\n",
        scene.name, scene.description, run.robot.name
    );
    s += &format!("```\n{}\n```\n\n", ws.report(&scene.name));
    s += "Colours: blue σ2=+1 (case 2) or (σ1,σ2)=(1,1); red σ2=−1 or (1,−1); green (−1,1); orange (−1,−1). \
          Darker: boundary. **Yellow: internal barrier.** Robot: leg A teal, leg B purple, colliding boxes red.\n\n";
    if let Some(support) = ws.structure.support() {
        let g = support.gravity;
        let closed: usize = ws
            .branches
            .iter()
            .map(|b| b.closed_by_gravity.count())
            .sum();
        s += &format!(
            "**Gravity** ({}, {}, {}) m/s² in {{A}}: every witness holds with load factor k* ≥ {} \
             (`hyrecro node` lists every term); {closed} (node, branch) pairs reachable without \
             gravity are closed by it (brown). Reachable nodes are coloured by their witness's k*: \
             orange at {}, blue at three times it.\n\n",
            g.x, g.y, g.z, support.params.safety_factor, support.params.safety_factor
        );
    }
    if let Some(c) = run.forward {
        s += &format!(
            "**Forward kinematics (paper Fig. 1a)**, `world/forward/points`: {} samples of the ten joint \
             coordinates, uniform within their limits; {} kept ({} do not assemble within φ_max, {} interfere, \
             {} meet the structure). Foot B's orientation is not filtered: the cloud fills the space around \
             the slice and hides its barriers, which only the inverse kinematics on a grid reveals.\n\n",
            c.samples,
            c.kept(),
            c.unassembled,
            c.interfering,
            c.in_structure
        );
    }
    if let Some(p) = run.plan {
        s += &format!("**{}**\n\n", p.describe());
    }
    if let Some(t) = run.trajectory
        && run.plan.is_some_and(|p| !p.steps.is_empty())
    {
        s += &format!(
            "The straight line it is compared with (red): {}\n\n",
            t.describe(ws).replace('\n', " ")
        );
    } else if let Some(t) = run.trajectory {
        s += &format!(
            "Trajectory on {}: {} steps, ",
            t.branch.label(),
            t.steps.len()
        );
        s += &match &t.outcome {
            Outcome::Reached => "goal reached.".to_string(),
            Outcome::Blocked { step, reason, .. } => format!("blocked at step {step}: {reason}."),
            Outcome::NoStart { reason } => format!("no start: {reason}."),
            other => format!("{other:?}."),
        };
    }
    s
}
