//! Design sweeps (`hyrecro sweep`, `docs/sweeps.md`): the workspace of many
//! robot designs — any numeric key of the robot file varied over a range or
//! a list, full factorial or a seeded random set — over one or more scenes,
//! summarised per (design, scene, branch) in a table.

use std::io::Write;
#[cfg(feature = "parquet")]
use std::sync::Arc;

#[cfg(feature = "parquet")]
use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
#[cfg(feature = "parquet")]
use arrow_array::{ArrayRef, RecordBatch};
#[cfg(feature = "parquet")]
use arrow_schema::{Field, Schema};
use rand::Rng;

use crate::error::{Error, Result};
use crate::motion::FollowerOptions;
use crate::random::{Stream, rng};
use crate::robot::Robot;
use crate::scene::Scene;
use crate::trajectory;
use crate::workspace::{Options, Workspace, compute};

/// One varied key of the robot file (e.g. `geometry.t`) and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted key of the robot file: `section.field`.
    pub key: String,
    /// The values the key takes, in the file's units (cm, degrees).
    pub values: Vec<f64>,
}

impl Vary {
    /// Parses `KEY=FROM:TO:COUNT` (COUNT values evenly spaced, ends
    /// included) or `KEY=A,B,C`; the error names the option and the reason.
    pub fn parse(text: &str) -> Result<Vary> {
        let bad = |reason: String| Error::invalid("--vary", format!("`{text}`: {reason}"));
        let (key, spec) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=FROM:TO:COUNT or KEY=A,B,C".into()))?;
        let key = key.trim().to_string();
        if key.split('.').count() != 2 || key.split('.').any(str::is_empty) {
            return Err(bad(format!(
                "`{key}` is not a `section.field` key of the robot file"
            )));
        }
        let number = |s: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("`{s}` is not a finite number")))
        };
        let values = if let [from, to, count] = spec.split(':').collect::<Vec<_>>()[..] {
            let (from, to) = (number(from)?, number(to)?);
            let count: usize = count
                .trim()
                .parse()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| bad(format!("count `{count}` must be a whole number ≥ 1")))?;
            if count == 1 {
                vec![from]
            } else {
                (0..count)
                    .map(|k| from + (to - from) * k as f64 / (count - 1) as f64)
                    .collect()
            }
        } else {
            spec.split(',').map(number).collect::<Result<Vec<_>>>()?
        };
        Ok(Vary { key, values })
    }

    /// The smallest and largest value (the range of random designs).
    fn range(&self) -> (f64, f64) {
        let lo = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }
}

/// One design: a value per varied key, in the order of the keys.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Design {
    /// Index in the sweep (0-based).
    pub index: usize,
    /// The keys' values.
    pub values: Vec<f64>,
}

/// Every combination of the keys' values (the last key varies fastest).
pub fn factorial(varies: &[Vary]) -> Vec<Design> {
    let mut designs = vec![Vec::new()];
    for v in varies {
        designs = designs
            .into_iter()
            .flat_map(|d| {
                v.values.iter().map(move |x| {
                    let mut d = d.clone();
                    d.push(*x);
                    d
                })
            })
            .collect();
    }
    designs
        .into_iter()
        .enumerate()
        .map(|(index, values)| Design { index, values })
        .collect()
}

/// `count` designs drawn uniformly within each key's range (seeded).
pub fn random_designs(varies: &[Vary], count: usize, seed: u64) -> Vec<Design> {
    let mut r = rng(seed, 0, Stream::Sweep);
    (0..count)
        .map(|index| Design {
            index,
            values: varies
                .iter()
                .map(|v| {
                    let (lo, hi) = v.range();
                    if hi > lo { r.random_range(lo..=hi) } else { lo }
                })
                .collect(),
        })
        .collect()
}

/// The robot of a design: `base` (a robot file's TOML) with the varied keys
/// set, then validated as any robot file.
pub fn robot_for(base: &str, varies: &[Vary], design: &Design) -> Result<Robot> {
    let mut doc: toml::Table = toml::from_str(base)
        .map_err(|e| Error::invalid("robot", format!("the base robot file: {e}")))?;
    for (v, x) in varies.iter().zip(&design.values) {
        let (section, field) = v.key.split_once('.').expect("checked by Vary::parse");
        let table = doc
            .get_mut(section)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| {
                Error::invalid(
                    "--vary",
                    format!("the robot file has no section `{section}`"),
                )
            })?;
        match table.get(field) {
            Some(toml::Value::Float(_) | toml::Value::Integer(_)) | None => {
                table.insert(field.to_string(), toml::Value::Float(*x));
            }
            Some(_) => {
                return Err(Error::invalid(
                    "--vary",
                    format!("`{}` is not a numeric key of the robot file", v.key),
                ));
            }
        }
    }
    let text = toml::to_string(&doc).expect("a TOML table serialises");
    Robot::from_toml_str(&text, &format!("design {}", design.index))
}

/// What one (design, scene, branch) gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepRow {
    /// The design's index and values.
    pub design: Design,
    /// The scene's name.
    pub scene: String,
    /// The branch (σ1, σ2); `None` when the design is invalid.
    pub sigma: Option<[i8; 2]>,
    /// The validation error of an invalid design (then no metrics).
    pub error: Option<String>,
    /// The metrics (absent for an invalid design).
    pub metrics: Option<Metrics>,
}

/// The workspace's figures on one branch of one scene (2D slices: areas in
/// cm², lengths in cm as node counts × grid spacing).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    /// Reachable nodes.
    pub reachable: usize,
    /// Area of the reachable nodes (cm²).
    pub area_cm2: f64,
    /// Components of at least 1 % of the branch's reachable nodes.
    pub components: usize,
    /// Area of the largest component (cm²).
    pub largest_area_cm2: f64,
    /// Boundary nodes.
    pub boundary: usize,
    /// Length of the boundary (cm).
    pub boundary_length_cm: f64,
    /// Internal barrier nodes.
    pub barrier: usize,
    /// Length of the barriers (cm).
    pub barrier_length_cm: f64,
    /// Area reached by at least one branch (cm²).
    pub union_area_cm2: f64,
    /// Whether the scene's trajectory is blocked (`None`: no trajectory).
    pub blocked: Option<bool>,
    /// Where it was last feasible when blocked (cm).
    pub blocked_at: Option<[f64; 3]>,
}

/// The metrics of every branch of a computed workspace.
pub fn metrics(robot: &Robot, scene: &Scene, ws: &Workspace) -> Vec<([i8; 2], Metrics)> {
    let grid = &ws.slice.grid;
    let free: Vec<f64> = grid
        .axes
        .iter()
        .filter(|a| a.is_free())
        .map(|a| a.spacing())
        .collect();
    let cell: f64 = free.iter().product();
    let spacing = free.iter().copied().sum::<f64>() / free.len().max(1) as f64;
    let (blocked, blocked_at) = match &scene.trajectory {
        Some(request) => {
            let options = FollowerOptions {
                seed: ws.seed,
                ..FollowerOptions::default()
            };
            let t = trajectory::attempt(robot, ws, request, &options);
            let at = match &t.outcome {
                trajectory::Outcome::Blocked { last_feasible, .. } => {
                    Some([last_feasible.x, last_feasible.y, last_feasible.z])
                }
                _ => None,
            };
            (Some(t.is_blocked()), at)
        }
        None => (None, None),
    };
    ws.branches
        .iter()
        .map(|b| {
            let reachable = b.reachable.count();
            let big = b
                .component_sizes
                .iter()
                .filter(|&&n| 100 * n >= reachable)
                .count();
            let boundary = b.boundary.count();
            let barrier = b.barrier.count();
            (
                [b.branch.sigma1_or_zero(), b.branch.sigma2()],
                Metrics {
                    reachable,
                    area_cm2: reachable as f64 * cell,
                    components: big,
                    largest_area_cm2: b.component_sizes.first().copied().unwrap_or(0) as f64 * cell,
                    boundary,
                    boundary_length_cm: boundary as f64 * spacing,
                    barrier,
                    barrier_length_cm: barrier as f64 * spacing,
                    union_area_cm2: ws.union.count() as f64 * cell,
                    blocked,
                    blocked_at,
                },
            )
        })
        .collect()
}

/// One scene's outcome for one design: its branches' metrics, or the
/// validation error that stopped it. What the cache stores.
pub type SceneOutcome = std::result::Result<Vec<([i8; 2], Metrics)>, String>;

/// The outcome of one design on one scene.
pub fn scene_outcome(robot: &Robot, scene: &Scene, options: &Options) -> Result<SceneOutcome> {
    match compute(robot, &scene.slice, options) {
        Ok(ws) => Ok(Ok(metrics(robot, scene, &ws))),
        Err(e @ (Error::Invalid { .. } | Error::Toml { .. })) => Ok(Err(e.to_string())),
        Err(e) => Err(e),
    }
}

/// The rows of one design over the scenes: an invalid design gives one
/// row per scene with its error. With `cache`, each (design, scene)
/// outcome is read back when a sound entry exists (`on_corrupt` hears of
/// entries that fail their checks); returns the rows and the cache hits.
pub fn run_design(
    base: &str,
    varies: &[Vary],
    design: &Design,
    scenes: &[Scene],
    options: &dyn Fn(&Scene) -> Options,
    cache: Option<&crate::cache::Cache>,
    on_corrupt: &dyn Fn(&str),
) -> Result<(Vec<SweepRow>, usize)> {
    let row = |scene: &Scene, sigma, error, metrics| SweepRow {
        design: design.clone(),
        scene: scene.name.clone(),
        sigma,
        error,
        metrics,
    };
    let robot = match robot_for(base, varies, design) {
        Ok(r) => r,
        Err(e) => {
            let rows = scenes
                .iter()
                .map(|s| row(s, None, Some(e.to_string()), None))
                .collect();
            return Ok((rows, 0));
        }
    };
    let mut rows = Vec::new();
    let mut hits = 0;
    for scene in scenes {
        let options = options(scene);
        let outcome = match cache {
            None => scene_outcome(&robot, scene, &options)?,
            Some(cache) => {
                let key = crate::cache::key(&[
                    "sweep design",
                    &format!("{robot:?}"),
                    &format!("{:?}", (&scene.name, &scene.slice, &scene.trajectory)),
                    &format!("{options:?}"),
                ]);
                let (bytes, hit) = cache.get_or_compute(
                    &key,
                    || {
                        let outcome = scene_outcome(&robot, scene, &options)?;
                        Ok(serde_json::to_vec(&outcome).expect("plain values"))
                    },
                    on_corrupt,
                )?;
                hits += usize::from(hit);
                match serde_json::from_slice(&bytes) {
                    Ok(outcome) => outcome,
                    // A sound checksum over content of another layout:
                    // recompute, never trust it.
                    Err(_) => scene_outcome(&robot, scene, &options)?,
                }
            }
        };
        match outcome {
            Ok(branches) => {
                for (sigma, m) in branches {
                    rows.push(row(scene, Some(sigma), None, Some(m)));
                }
            }
            Err(e) => rows.push(row(scene, None, Some(e), None)),
        }
    }
    Ok((rows, hits))
}

/// The fixed columns of the sweep table after the varied keys.
pub const FIXED: [&str; 18] = [
    "scene",
    "sigma1",
    "sigma2",
    "error",
    "reachable",
    "area_cm2",
    "components",
    "largest_area_cm2",
    "boundary",
    "boundary_length_cm",
    "barrier",
    "barrier_length_cm",
    "union_area_cm2",
    "trajectory_blocked",
    "blocked_at_x",
    "blocked_at_y",
    "blocked_at_z",
    "design_ok",
];

/// The sweep table's column names: `design`, the varied keys, then
/// [`FIXED`].
pub fn columns(varies: &[Vary]) -> Vec<String> {
    std::iter::once("design".to_string())
        .chain(varies.iter().map(|v| v.key.clone()))
        .chain(FIXED.iter().map(|s| s.to_string()))
        .collect()
}

/// The cells of a row as text (CSV), nulls empty, booleans 0/1.
fn cells(row: &SweepRow) -> Vec<String> {
    let opt = |v: Option<String>| v.unwrap_or_default();
    let m = row.metrics.as_ref();
    let num = |f: &dyn Fn(&Metrics) -> String| opt(m.map(f));
    let mut out = vec![row.design.index.to_string()];
    out.extend(row.design.values.iter().map(|v| v.to_string()));
    out.push(row.scene.clone());
    out.push(opt(row.sigma.map(|s| s[0].to_string())));
    out.push(opt(row.sigma.map(|s| s[1].to_string())));
    out.push(opt(row.error.as_ref().map(|e| csv_text(e))));
    out.push(num(&|m| m.reachable.to_string()));
    out.push(num(&|m| m.area_cm2.to_string()));
    out.push(num(&|m| m.components.to_string()));
    out.push(num(&|m| m.largest_area_cm2.to_string()));
    out.push(num(&|m| m.boundary.to_string()));
    out.push(num(&|m| m.boundary_length_cm.to_string()));
    out.push(num(&|m| m.barrier.to_string()));
    out.push(num(&|m| m.barrier_length_cm.to_string()));
    out.push(num(&|m| m.union_area_cm2.to_string()));
    out.push(opt(m
        .and_then(|m| m.blocked)
        .map(|b| u8::from(b).to_string())));
    for k in 0..3 {
        out.push(opt(m.and_then(|m| m.blocked_at).map(|p| p[k].to_string())));
    }
    out.push(u8::from(row.error.is_none()).to_string());
    out
}

/// Quotes a text cell for CSV when it needs it.
fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes the sweep table as CSV.
pub fn write_csv(out: &mut dyn Write, varies: &[Vary], rows: &[SweepRow]) -> std::io::Result<()> {
    writeln!(out, "{}", columns(varies).join(","))?;
    for row in rows {
        writeln!(out, "{}", cells(row).join(","))?;
    }
    Ok(())
}

/// The sweep table as one Arrow record batch.
#[cfg(feature = "parquet")]
pub fn record_batch(varies: &[Vary], rows: &[SweepRow]) -> RecordBatch {
    let n = rows.len();
    let f = || Float64Builder::with_capacity(n);
    let u = || UInt64Builder::with_capacity(n);
    let mut design = u();
    let mut keys: Vec<Float64Builder> = varies.iter().map(|_| f()).collect();
    let mut scene = StringBuilder::new();
    let (mut s1, mut s2) = (
        arrow_array::builder::Int8Builder::new(),
        arrow_array::builder::Int8Builder::new(),
    );
    let mut error = StringBuilder::new();
    let mut counts: [UInt64Builder; 4] = [u(), u(), u(), u()];
    let mut measures: [Float64Builder; 5] = [f(), f(), f(), f(), f()];
    let mut blocked = BooleanBuilder::new();
    let mut at: [Float64Builder; 3] = [f(), f(), f()];
    let mut ok = BooleanBuilder::new();
    for r in rows {
        design.append_value(r.design.index as u64);
        for (b, v) in keys.iter_mut().zip(&r.design.values) {
            b.append_value(*v);
        }
        scene.append_value(&r.scene);
        s1.append_option(r.sigma.map(|s| s[0]));
        s2.append_option(r.sigma.map(|s| s[1]));
        error.append_option(r.error.as_deref());
        let m = r.metrics.as_ref();
        let c = m.map(|m| [m.reachable, m.components, m.boundary, m.barrier]);
        for (k, b) in counts.iter_mut().enumerate() {
            b.append_option(c.map(|c| c[k] as u64));
        }
        let x = m.map(|m| {
            [
                m.area_cm2,
                m.largest_area_cm2,
                m.boundary_length_cm,
                m.barrier_length_cm,
                m.union_area_cm2,
            ]
        });
        for (k, b) in measures.iter_mut().enumerate() {
            b.append_option(x.map(|x| x[k]));
        }
        blocked.append_option(m.and_then(|m| m.blocked));
        for (k, b) in at.iter_mut().enumerate() {
            b.append_option(m.and_then(|m| m.blocked_at).map(|p| p[k]));
        }
        ok.append_value(r.error.is_none());
    }
    let [reachable, components, boundary, barrier] = counts;
    let [area, largest, boundary_length, barrier_length, union] = measures;
    let mut arrays: Vec<ArrayRef> = vec![Arc::new(design.finish())];
    arrays.extend(keys.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    let finish_u = |mut b: UInt64Builder| Arc::new(b.finish()) as ArrayRef;
    let finish_f = |mut b: Float64Builder| Arc::new(b.finish()) as ArrayRef;
    arrays.push(Arc::new(scene.finish()));
    arrays.push(Arc::new(s1.finish()));
    arrays.push(Arc::new(s2.finish()));
    arrays.push(Arc::new(error.finish()));
    arrays.push(finish_u(reachable));
    arrays.push(finish_f(area));
    arrays.push(finish_u(components));
    arrays.push(finish_f(largest));
    arrays.push(finish_u(boundary));
    arrays.push(finish_f(boundary_length));
    arrays.push(finish_u(barrier));
    arrays.push(finish_f(barrier_length));
    arrays.push(finish_f(union));
    arrays.push(Arc::new(blocked.finish()));
    let [ax, ay, az] = at;
    arrays.push(finish_f(ax));
    arrays.push(finish_f(ay));
    arrays.push(finish_f(az));
    arrays.push(Arc::new(ok.finish()));
    let keys: Vec<String> = varies.iter().map(|v| v.key.clone()).collect();
    let fields: Vec<Field> = columns(varies)
        .into_iter()
        .zip(&arrays)
        .map(|(name, a)| {
            // Nullable by column, not by the data: every sweep has the same schema.
            let nullable = !(name == "design"
                || name == "scene"
                || name == "design_ok"
                || keys.contains(&name));
            Field::new(name, a.data_type().clone(), nullable)
        })
        .collect();
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
        .expect("columns built for the schema")
}

/// Writes the sweep table as Parquet (Snappy).
#[cfg(feature = "parquet")]
pub fn write_parquet(
    out: &mut dyn Write,
    varies: &[Vary],
    rows: &[SweepRow],
) -> std::io::Result<()> {
    let batch = record_batch(varies, rows);
    crate::files::write_parquet(out, batch.schema(), [batch])
}

/// A 64-bit FNV-1a hash of `text`, as 16 hex digits: the identity of a
/// sweep's definition in its shards (stable across runs and machines; a
/// check against mixing shards, not a security measure).
pub fn definition_hash(text: &str) -> String {
    format!("{:016x}", crate::cache::fnv64(text.as_bytes()))
}

/// Which part of a sweep a process computes: designs k with k mod `of` =
/// `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard (0-based).
    pub index: usize,
    /// The number of shards.
    pub of: usize,
}

impl Shard {
    /// Parses `K/N` with 0 ≤ K < N; the error names `--shard`.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            Error::invalid(
                "--shard",
                format!("`{text}`: expected K/N with 0 ≤ K < N, e.g. 0/4"),
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, of) = (
            k.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if of == 0 || index >= of {
            return Err(bad());
        }
        Ok(Shard { index, of })
    }

    /// Whether design `design` belongs to this shard.
    pub fn holds(&self, design: usize) -> bool {
        design % self.of == self.index
    }

    /// The shard file's name in an output directory.
    pub fn file_name(&self) -> String {
        format!("shard-{}-of-{}.json", self.index, self.of)
    }
}

/// A shard file: its sweep's hash and keys, its place, its rows.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardFile {
    /// [`definition_hash`] of the sweep.
    pub sweep: String,
    /// Which shard.
    pub shard: Shard,
    /// The number of designs of the whole sweep.
    pub designs: usize,
    /// The varied keys, in order.
    pub keys: Vec<String>,
    /// The rows of this shard's designs, in design order.
    pub rows: Vec<SweepRow>,
}

/// Assembles the rows of a sweep from all its shards, in design order (as
/// a single process writes them). Refuses shards of different sweeps,
/// missing shards and shards given twice, naming them.
pub fn merge(files: &[(String, ShardFile)]) -> Result<(Vec<String>, Vec<SweepRow>)> {
    let bad = |reason: String| Error::invalid("merge", reason);
    let Some((first_name, first)) = files.first() else {
        return Err(bad("no shard files given".into()));
    };
    let of = first.shard.of;
    let mut seen: Vec<Option<&str>> = vec![None; of];
    for (name, f) in files {
        if f.sweep != first.sweep || f.keys != first.keys || f.designs != first.designs {
            return Err(bad(format!(
                "{name} belongs to another sweep (definition {}, not {} of {first_name})",
                f.sweep, first.sweep
            )));
        }
        if f.shard.of != of {
            return Err(bad(format!(
                "{name} is shard {}/{} but {first_name} is one of {of}",
                f.shard.index, f.shard.of
            )));
        }
        if let Some(other) = seen[f.shard.index] {
            return Err(bad(format!(
                "shard {}/{of} is given twice: {other} and {name}",
                f.shard.index
            )));
        }
        seen[f.shard.index] = Some(name);
    }
    let missing: Vec<String> = (0..of)
        .filter(|&k| seen[k].is_none())
        .map(|k| format!("{k}/{of}"))
        .collect();
    if !missing.is_empty() {
        return Err(bad(format!("missing shard(s) {}", missing.join(", "))));
    }
    let mut rows: Vec<SweepRow> = files
        .iter()
        .flat_map(|(_, f)| f.rows.iter().cloned())
        .collect();
    // Stable: within a design, the scene and branch order of the shard.
    rows.sort_by_key(|r| r.design.index);
    Ok((first.keys.clone(), rows))
}

/// The varied keys as [`Vary`] values for the table's columns (the values
/// themselves are in the rows).
pub fn keys_as_columns(keys: &[String]) -> Vec<Vary> {
    keys.iter()
        .map(|k| Vary {
            key: k.clone(),
            values: Vec::new(),
        })
        .collect()
}
