//! A whole sweep as one library job: its definition ([`SweepSpec`]), the
//! hash that tells its shards from another sweep's, and [`run`].

use std::path::PathBuf;

use crate::cache::Cache;
use crate::error::{Error, Result};
use crate::kinematics::Branch;
use crate::robot::Robot;

use super::design::{Design, Vary, factorial, random_designs};
use super::row::{SweepRow, SweepScene, run_design};
use super::shard::{Shard, ShardFile, ShardScene};

/// Which designs a sweep computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignSet {
    /// Every combination of the keys' values ([`factorial`]).
    Factorial,
    /// `count` designs drawn uniformly within each key's range, seeded
    /// ([`random_designs`]).
    Random {
        /// How many designs.
        count: usize,
        /// The seed of the draw.
        seed: u64,
    },
}

/// Everything a sweep is: the scenes (each with its options), the varied
/// keys, the designs, the base robot file; and how this process runs it
/// (one shard of it, a result cache), which does not change its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The scenes, in order.
    pub scenes: Vec<SweepScene>,
    /// The varied keys of the robot file, in order.
    pub varies: Vec<Vary>,
    /// Full factorial or a seeded random set.
    pub designs: DesignSet,
    /// The base robot file's TOML text.
    pub base_robot: String,
    /// Where the base robot came from, for its errors (a path, or "the
    /// default robot").
    pub base_origin: String,
    /// Compute only this shard's designs (`None`: all).
    pub shard: Option<Shard>,
    /// The result cache directory (`None`: no cache).
    pub cache: Option<PathBuf>,
}

/// What defines a sweep's rows: hashed into [`SweepSpec::definition_hash`].
#[derive(serde::Serialize)]
struct Definition<'a> {
    version: &'a str,
    base_robot: &'a str,
    varies: &'a [Vary],
    designs: &'a [Design],
    scenes: Vec<serde_json::Value>,
}

impl SweepSpec {
    /// Checks the spec before any work: at least one scene, each a 2D
    /// slice with valid options, a valid base robot, a valid shard. The
    /// errors name the values at fault (field `scenes`, `scene`, `shard`,
    /// the options' and the robot file's fields).
    pub(crate) fn validate(&self) -> Result<()> {
        if self.scenes.is_empty() {
            return Err(Error::invalid(
                "scenes",
                "give at least one scene to sweep over",
            ));
        }
        for SweepScene { scene, options } in &self.scenes {
            if scene.slice.grid.dimension() != 2 || scene.slice.grid.layers > 1 {
                return Err(Error::invalid(
                    "scene",
                    format!(
                        "`{}` is not a 2D slice (sweeps report areas and lengths in the plane)",
                        scene.name
                    ),
                ));
            }
            options.validate()?;
        }
        // The base design itself must be valid: a typo there is not a design.
        Robot::from_toml_str(&self.base_robot, &self.base_origin)?;
        if let Some(shard) = self.shard {
            shard.check()?;
        }
        Ok(())
    }

    /// The designs, in order (all of them, whatever the shard).
    pub(crate) fn designs(&self) -> Vec<Design> {
        match self.designs {
            DesignSet::Factorial => factorial(&self.varies),
            DesignSet::Random { count, seed } => random_designs(&self.varies, count, seed),
        }
    }

    /// The identity of the sweep in its shards: the [`crate::cache::digest`]
    /// of the serde JSON of everything that defines the rows — the crate's
    /// version, the base robot file, the keys and their values, every
    /// design, and every scene's name, slice, trajectory and options — but
    /// not the shard or the cache.
    pub(crate) fn definition_hash(&self) -> Result<String> {
        let designs = self.designs();
        let definition = Definition {
            version: env!("CARGO_PKG_VERSION"),
            base_robot: &self.base_robot,
            varies: &self.varies,
            designs: &designs,
            scenes: self
                .scenes
                .iter()
                .map(|s| {
                    serde_json::json!({
                        "name": s.scene.name,
                        "slice": s.scene.slice.identity(),
                        "trajectory": s.scene.trajectory.as_ref().map(crate::trajectory::TrajectoryRequest::identity),
                        "options": s.options,
                    })
                })
                .collect(),
        };
        let text = serde_json::to_string(&definition)
            .map_err(|e| Error::invalid("sweep", format!("its definition: {e}")))?;
        Ok(crate::cache::digest(&text))
    }

    /// The scenes as shard files record them (name and branch count).
    pub(crate) fn shard_scenes(&self) -> Vec<ShardScene> {
        self.scenes
            .iter()
            .map(|s| ShardScene {
                name: s.scene.name.clone(),
                branches: s.scene.slice.case().map_or(0, |p| Branch::all(p).len()),
            })
            .collect()
    }
}

/// Hears how a sweep goes (the command line prints it); every method
/// defaults to silence.
pub trait Observer {
    /// Design `design` (the `position`-th of `total`, 0-based) starts.
    fn design(&self, position: usize, total: usize, design: &Design) {
        let _ = (position, total, design);
    }
    /// A cache entry failed its checks (`why`): it is recomputed.
    fn corrupt_entry(&self, why: &str) {
        let _ = why;
    }
}

/// Silence.
impl Observer for () {}

/// What [`run`] gives.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// `SweepSpec::definition_hash`.
    pub definition: String,
    /// Every design of the sweep (also those of other shards).
    pub designs: Vec<Design>,
    /// The rows of the computed designs, in design order.
    pub rows: Vec<SweepRow>,
    /// (design, scene) outcomes read from the cache.
    pub hits: usize,
}

impl SweepRun {
    /// Computed designs without a single valid row.
    pub fn invalid(&self) -> usize {
        let mut valid: Vec<usize> = self
            .rows
            .iter()
            .filter(|r| r.error.is_none())
            .map(|r| r.design.index)
            .collect();
        valid.dedup();
        let computed = {
            let mut all: Vec<usize> = self.rows.iter().map(|r| r.design.index).collect();
            all.dedup();
            all.len()
        };
        computed - valid.len()
    }

    /// The shard file of this run of `spec` (`None` without a shard).
    pub fn shard_file(&self, spec: &SweepSpec) -> Option<ShardFile> {
        Some(ShardFile {
            sweep: self.definition.clone(),
            shard: spec.shard?,
            designs: self.designs.len(),
            keys: spec.varies.iter().map(|v| v.key.clone()).collect(),
            scenes: spec.shard_scenes(),
            command: Vec::new(),
            rows: self.rows.clone(),
        })
    }
}

/// Runs a sweep: validates `spec`, then computes every design of its shard
/// (all without one) on every scene, through the cache when it has one.
/// An invalid design gets its error in its rows; an error that is no
/// design's fault (memory, I/O) stops the sweep.
pub fn run(spec: &SweepSpec, observer: &dyn Observer) -> Result<SweepRun> {
    spec.validate()?;
    let designs = spec.designs();
    let definition = spec.definition_hash()?;
    let cache = spec.cache.as_deref().map(Cache::open).transpose()?;
    let on_corrupt = |why: &str| observer.corrupt_entry(why);
    let mut rows = Vec::new();
    let mut hits = 0;
    for (k, design) in designs.iter().enumerate() {
        if spec.shard.is_some_and(|s| !s.holds(design.index)) {
            continue;
        }
        observer.design(k, designs.len(), design);
        let (design_rows, design_hits) = run_design(
            &spec.base_robot,
            &spec.varies,
            design,
            &spec.scenes,
            cache.as_ref(),
            &on_corrupt,
        )?;
        rows.extend(design_rows);
        hits += design_hits;
    }
    Ok(SweepRun {
        definition,
        designs,
        rows,
        hits,
    })
}
