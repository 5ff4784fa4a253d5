//! The options of each subcommand (beside the shared groups of `args`).

use std::path::PathBuf;

use clap::Args;
use hyrecro::climbing::ClimbOptions;
use hyrecro::planning::PosePlanOptions;

use super::args::{SceneArgs, SinkArgs, SliceArgs};

/// The actuator table of a motion (`plan`, `climb`).
#[derive(Debug, Clone, Args)]
pub struct ActuatorArgs {
    /// Also write the actuator table the robot is sent: rows at --rate Hz
    /// (and at every sample's time) of t_s, the eight actuator lengths
    /// (mm), the hip angles (degrees, continuous) and the feet attached,
    /// timed by the time law (docs/model.md).
    #[arg(long, value_name = "FILE.csv")]
    pub actuators: Option<PathBuf>,
    /// Rows per second of --actuators.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 50.0,
        allow_negative_numbers = true
    )]
    pub rate: f64,
}

/// Options of `plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// The slice or stack, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Start pose of foot B "x,y[,z][@…]" (cm) [default: the scene's
    /// [plan]]. After @: γ in degrees on a stack (without it, the layer
    /// nearest γ = 0), or a rotation ᴬR_B — "rx=A,ry=B,rz=C" (degrees, R
    /// the product in the written order, e.g. @rz=90) or "m=R11,…,R33"
    /// (rows, orthonormal). A pose that no layer of the slice holds is
    /// planned in the joint space, between the two poses, with approach
    /// and retreat along the normal of a beam face foot B stands on.
    #[arg(long, value_name = "X,Y[,Z][@…]", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Goal pose of foot B "x,y[,z][@…]", as --from [default: the scene's
    /// [plan]; without @ any orientation of the stack].
    #[arg(long, value_name = "X,Y[,Z][@…]", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Start branch σ1 (case 1) [default: the scene's, else any branch the
    /// start is reachable on].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma1: Option<i64>,
    /// Start branch σ2 [default: the scene's, else any].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma2: Option<i64>,
    /// Largest step of foot B (cm); the continuity bound is 20°·step and
    /// 2·step cm [default: the scene's, else 0.5].
    #[arg(long, value_name = "CM")]
    pub step: Option<f64>,
    /// The plan as JSON (written to a temporary file, renamed at the end).
    #[arg(long, value_name = "FILE.json", default_value = "plan.json")]
    pub out: PathBuf,
    /// Cost of turning foot B by one degree of γ, in cm of travel.
    #[arg(long, value_name = "CM", default_value_t = hyrecro::planning::PlanOptions::default().gamma_cost_per_deg)]
    pub gamma_cost: f64,
    /// Clearance margin: nodes closer than this many steps to a boundary or
    /// barrier node cost more to enter (0: none).
    #[arg(long, value_name = "NODES", default_value_t = hyrecro::planning::PlanOptions::default().clearance_nodes)]
    pub clearance: usize,
    /// Replans allowed after the follower blocks on an edge.
    #[arg(long, value_name = "N", default_value_t = hyrecro::planning::PlanOptions::default().max_replans)]
    pub max_replans: usize,
    /// Joint-space planner: RRT-Connect iterations of each connection on
    /// the slice where the follower blocks, or of the whole search between
    /// two poses no slice holds [default: 1500, and 20000 between poses].
    #[arg(long, value_name = "N")]
    pub iterations: Option<usize>,
    /// The actuator table.
    #[command(flatten)]
    pub table: ActuatorArgs,
    /// Between poses: how far foot B leaves and approaches a beam face
    /// along its normal (cm; 0: no approach and retreat).
    #[arg(long, value_name = "CM", default_value_t = PosePlanOptions::default().approach_cm)]
    pub approach: f64,
}

/// Options of `workspace`.
#[derive(Debug, Clone, Args)]
pub struct WorkspaceArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Output directory (created): summary.json and nodes.parquet, the
    /// node table (columns and types in docs/tables.md).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also write the node table as nodes.csv (the same columns; slower to
    /// write and read, and large for 3D slices).
    #[arg(long)]
    pub csv: bool,
    /// Also write nodes.bin, the compact binary form (flags and f32
    /// witnesses; format in hyrecro::workspace::output).
    #[arg(long)]
    pub bin: bool,
    /// Result cache: the same workspace (robot, scene, method, grid, seed,
    /// options, tables, crate version) computed before is read back
    /// instead of recomputed (entries are checksummed; a corrupt or partial
    /// one is recomputed).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
}

/// Options of `trajectory`.
#[derive(Debug, Clone, Args)]
pub struct TrajectoryArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Start position of foot B "x,y[,z]" in cm (default: the scene's).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Goal position of foot B "x,y[,z]" in cm (default: the scene's).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Branch σ1 (case 1 only; required there unless the scene gives it).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma1: Option<i64>,
    /// Branch σ2 [default: the scene's, else 1].
    #[arg(long, allow_negative_numbers = true)]
    pub sigma2: Option<i64>,
    /// Largest step along the path (cm) [default: the scene's, else 0.5].
    #[arg(long, value_name = "CM")]
    pub step: Option<f64>,
}

/// Options of `node`.
#[derive(Debug, Clone, Args)]
pub struct NodeArgs {
    /// The slice (its orientation, structure and the robot; the workspace
    /// is computed for the 2D views).
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Position of foot B "x,y[,z]" in cm (z: the slice's, when omitted).
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    pub at: String,
    /// Step of φ1B (and αB in case 2) over [−180°, 180°) (degrees)
    /// [default: 1° in case 1, 4° in case 2].
    #[arg(long, value_name = "DEG")]
    pub angle_step: Option<f64>,
    /// Levels of ψB over the range of any leg length [default: 61 in case
    /// 1, 31 in case 2].
    #[arg(long, value_name = "N")]
    pub psi_levels: Option<usize>,
    /// Feasible postures shown per branch (timeline `solution`).
    #[arg(long, value_name = "N", default_value_t = 24)]
    pub solutions: usize,
}

/// Options of `forward`.
#[derive(Debug, Clone, Args)]
pub struct ForwardArgs {
    /// The scene whose IK workspace (fast method, the scene's budget) is
    /// shown beside the cloud, and whose structure the postures must miss.
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Seed of the joint-space samples and of the IK workspace [default:
    /// the scene's, else 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Joint-space samples (the seed is --seed).
    #[arg(long, value_name = "N", default_value_t = 200_000)]
    pub samples: usize,
}

/// Options of the main job (`hyrecro` or `hyrecro run`).
#[derive(Debug, Clone, Args)]
pub struct MainArgs {
    /// The slice, the method and its budgets.
    #[command(flatten)]
    pub slice: SliceArgs,
    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// Barrier nodes whose closest-to-collision posture is logged (0: none).
    #[arg(long, value_name = "N", default_value_t = 12)]
    pub inspect_barriers: usize,
    /// Skip the trajectory attempt.
    #[arg(long)]
    pub no_trajectory: bool,
    /// Skip the scene's [plan] (a route around the barriers, or why there
    /// is none).
    #[arg(long)]
    pub no_plan: bool,
    /// Per branch, postures of the robot alone that the structure forbids
    /// (timeline `structure`; those where the hip hits a beam first).
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub closed_postures: usize,
    /// Skip the decision spaces R_σ of the blocked step and of a barrier
    /// node (timeline `solution`).
    #[arg(long)]
    pub no_decision_spaces: bool,
}

/// Options of `climb`.
#[derive(Debug, Clone, Args)]
pub struct ClimbArgs {
    /// The structure file (TOML, see assets/structures/): beams in a world
    /// frame and `[climb]` with the start stance and the goal.
    #[arg(long, value_name = "FILE")]
    pub structure: PathBuf,
    /// The goal instead of the file's: a beam's name (any foothold on it,
    /// either foot) or FOOT:BEAM:FACE:U,V[:YAW] (foot A or B on that
    /// foothold; cm from the face's centre, degrees), e.g. `beam 2` or
    /// `B:beam 2:-x:-5,0`.
    #[arg(
        long,
        value_name = "BEAM|FOOT:BEAM:FACE:U,V[:YAW]",
        allow_hyphen_values = true
    )]
    pub goal: Option<String>,
    /// The robot description.
    #[command(flatten)]
    pub robot: super::RobotArgs,
    /// Gravity, over the structure file's (world frame).
    #[command(flatten)]
    pub gravity: super::args::GravityArgs,
    /// Spacing of the candidate footholds on every face (cm).
    #[arg(long, value_name = "CM", default_value_t = ClimbOptions::default().lattice.spacing)]
    pub spacing: f64,
    /// Step of the feet's yaws on a face (degrees; magnets allow any yaw,
    /// a larger step restricts them).
    #[arg(long, value_name = "DEG", default_value_t = ClimbOptions::default().lattice.yaw_step_deg)]
    pub yaw_step: f64,
    /// Monte Carlo-equivalent draws per branch of the emptiness test of a
    /// foothold pair.
    #[arg(long, value_name = "N", default_value_t = ClimbOptions::default().samples)]
    pub samples: usize,
    /// Most steps of the climb: this, or three times the fewest steps the
    /// distance to the goal allows, whichever is more.
    #[arg(long, value_name = "N", default_value_t = ClimbOptions::default().max_steps)]
    pub max_steps: usize,
    /// Most memory the footholds may take (MiB): a lattice (--spacing,
    /// --yaw-step) whose footholds on the whole structure could take more
    /// is refused before any is made.
    #[arg(long, value_name = "MIB", default_value_t = ClimbOptions::default().max_memory_mib)]
    pub max_memory: u64,
    /// Pairs the search for the fewest steps over the whole climb may test
    /// before the climb is planned in legs (each the fewest steps to half a
    /// step's reach nearer the goal; docs/climbing.md); 0: no limit.
    #[arg(long, value_name = "N", default_value_t = ClimbOptions::default().exact_pairs)]
    pub exact_pairs: usize,
    /// Decision boxes per branch the certified method may examine to prove
    /// a foothold the test rejected unreachable (0: no proofs; proved
    /// footholds are drawn red, and a `no_path` is a proof only when every
    /// rejected pair is proved).
    #[arg(long, value_name = "N", default_value_t = ClimbOptions::default().proof_boxes)]
    pub proof_boxes: usize,
    /// Seed of every random draw.
    #[arg(long, value_name = "S", default_value_t = ClimbOptions::default().seed)]
    pub seed: u64,
    /// The climb as JSON (written to a temporary file, renamed at the end).
    #[arg(long, value_name = "FILE.json", default_value = "climb.json")]
    pub out: PathBuf,
    /// The actuator table.
    #[command(flatten)]
    pub table: ActuatorArgs,

    /// Where the recording goes (file, spawned viewer, or connection).
    #[command(flatten)]
    pub sink: SinkArgs,
    /// No progress and no report on the terminal.
    #[arg(short, long)]
    pub quiet: bool,
}
