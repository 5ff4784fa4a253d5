//! Files written by `hyrecro workspace`: `summary.json` and the node table
//! (`nodes.parquet`, and on request `nodes.csv`, `nodes.bin`; see
//! [`crate::workspace::table`]), each written to a temporary file in the
//! output directory and renamed into place, so no half-written file remains.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::error::Result;
pub use crate::files::{create_dir, write_atomically};
use crate::robot::Robot;
use crate::workspace::Workspace;
#[cfg(feature = "parquet")]
pub use crate::workspace::parquet::write_nodes_parquet;
pub use crate::workspace::table::write_nodes_csv;

/// The summary of a workspace as JSON (see the README for the fields).
pub fn summary_json(ws: &Workspace, robot: &Robot, scene_name: &str) -> Value {
    let r = ws.slice.rotation.matrix();
    let axes: Vec<Value> = ["x", "y", "z"]
        .iter()
        .zip(ws.slice.grid.axes.iter())
        .map(|(name, a)| {
            if a.is_free() {
                json!({"axis": name, "min": a.min, "max": a.max, "n": a.n})
            } else {
                json!({"axis": name, "value": a.min})
            }
        })
        .collect();
    let branches: Vec<Value> = ws
        .branches
        .iter()
        .map(|b| {
            let boundary = b.boundary.count();
            let barrier = b.barrier.count();
            json!({
                "sigma1": b.branch.sigma1_or_zero(),
                "sigma2": b.branch.sigma2(),
                "reachable": b.reachable.count(),
                "boundary": boundary,
                "barrier": barrier,
                "external_boundary": boundary - barrier,
                "components": b.component_sizes.len(),
                "component_sizes": b.component_sizes,
                "closed_by_structure": b.closed_by_structure.count(),
                "closed_by_gravity": b.closed_by_gravity.count(),
                "certified": b.proof.map(|p| json!({
                    "unreachable": p.unreachable,
                    "undecided": p.undecided,
                    "found_reachable": p.found,
                    "uncertain_barrier": b.uncertain_barrier.count(),
                    "boxes": p.boxes,
                    "undecided_volume": p.undecided_volume,
                    "time_s": p.time_s,
                })),
            })
        })
        .collect();
    json!({
        "scene": scene_name,
        "robot": robot.name,
        "slice": {
            // `+ 0.0` writes a negative zero as 0.0.
            "rotation": (0..3).map(|i| [0, 1, 2].map(|j| r[(i, j)] + 0.0)).collect::<Vec<_>>(),
            "case": ws.case.number(),
            "grid": axes,
        },
        "method": ws.method.name(),
        "samples": ws.samples,
        "seed": ws.seed,
        "grid": ws.slice.grid.dims(),
        "sweep": ws.slice.sweep.map(|sw| json!({
            "axis": [sw.axis.x, sw.axis.y, sw.axis.z],
            "from_deg": sw.from_deg,
            "to_deg": sw.to_deg,
            "layers": sw.n,
            "wraps": sw.wraps(),
            "gamma_deg": (0..sw.n).map(|k| sw.gamma_deg(k)).collect::<Vec<_>>(),
        })),
        "nodes": ws.slice.grid.len(),
        "time_s": ws.elapsed.as_secs_f64(),
        "union_reachable": ws.union.count(),
        "structure": {
            "colliding_beams": ws.structure.beams().iter().map(|(name, _)| name.clone()).collect::<Vec<_>>(),
            "closed_by_structure": ws.branches.iter().map(|b| b.closed_by_structure.count()).sum::<usize>(),
        },
        "gravity": ws.slice.gravity.map(|g| [g.x, g.y, g.z]),
        "closed_by_gravity": ws.branches.iter().map(|b| b.closed_by_gravity.count()).sum::<usize>(),
        "branches": branches,
        "branch_changes": branch_changes_json(ws),
    })
}

/// The branch changes of a workspace per pair of branches that can meet.
fn branch_changes_json(ws: &Workspace) -> Value {
    let pairs: Vec<Value> = crate::workspace::branch_change::meeting_pairs(ws)
        .into_iter()
        .map(|pair| {
            let nodes = ws
                .branch_changes
                .iter()
                .filter(|c| c.branches == pair)
                .count();
            json!({
                "from": {"sigma1": ws.branches[pair[0]].branch.sigma1_or_zero(), "sigma2": ws.branches[pair[0]].branch.sigma2()},
                "to": {"sigma1": ws.branches[pair[1]].branch.sigma1_or_zero(), "sigma2": ws.branches[pair[1]].branch.sigma2()},
                "nodes": nodes,
            })
        })
        .collect();
    json!({"count": ws.branch_changes.len(), "pairs": pairs})
}

/// Writes `nodes.bin`, the compact form for 3D slices and stacks: the magic
/// `HYRECRO2`, then u32 little-endian nx, ny, nz, layers, branch count, then per branch σ1, σ2
/// (i8) and per node one flags byte (bit 0 reachable, 1 boundary, 2 barrier,
/// 3 closed by the structure, 4 undecided by the certified method)
/// followed, for reachable nodes, by the witness φ1B (deg), ψB (cm), αB (deg)
/// as f32.
pub fn write_nodes_bin(out: &mut dyn Write, ws: &Workspace) -> std::io::Result<()> {
    out.write_all(b"HYRECRO2")?;
    let grid = &ws.slice.grid;
    for n in grid.dims().into_iter().chain([grid.layers]) {
        out.write_all(&(n as u32).to_le_bytes())?;
    }
    out.write_all(&(ws.branches.len() as u32).to_le_bytes())?;
    for b in &ws.branches {
        out.write_all(&[b.branch.sigma1_or_zero() as u8, b.branch.sigma2() as u8])?;
        for i in 0..ws.slice.grid.len() {
            let flags = u8::from(b.reachable.contains(i))
                | u8::from(b.boundary.contains(i)) << 1
                | u8::from(b.barrier.contains(i)) << 2
                | u8::from(b.closed_by_structure.contains(i)) << 3
                | u8::from(b.undecided.contains(i)) << 4;
            out.write_all(&[flags])?;
            if let Some(dv) = b.witness(i) {
                for v in [dv.phi1_b.to_degrees(), dv.psi_b, dv.alpha_b.to_degrees()] {
                    out.write_all(&(v as f32).to_le_bytes())?;
                }
            }
        }
    }
    Ok(())
}

/// Which node tables [`write_all`] writes beside summary.json.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub struct Tables {
    /// `nodes.parquet` (the default).
    pub parquet: bool,
    /// `nodes.csv`.
    pub csv: bool,
    /// `nodes.bin` (the compact binary form).
    pub bin: bool,
}

impl Default for Tables {
    /// nodes.parquet only.
    fn default() -> Self {
        Tables {
            parquet: true,
            csv: false,
            bin: false,
        }
    }
}

/// Writes summary.json and the chosen node tables into `dir`; returns the
/// files written.
pub fn write_all(
    dir: &Path,
    ws: &Workspace,
    robot: &Robot,
    scene_name: &str,
    tables: Tables,
) -> Result<Vec<PathBuf>> {
    create_dir(dir)?;
    let mut written = Vec::new();
    let summary = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary_json(ws, robot, scene_name))
        .expect("JSON of plain values");
    write_atomically(&summary, |out| writeln!(out, "{text}"))?;
    written.push(summary);
    if tables.parquet {
        let path = dir.join("nodes.parquet");
        write_parquet_table(&path, ws, robot)?;
        written.push(path);
    }
    if tables.csv {
        let path = dir.join("nodes.csv");
        write_atomically(&path, |out| write_nodes_csv(out, ws, robot))?;
        written.push(path);
    }
    if tables.bin {
        let path = dir.join("nodes.bin");
        write_atomically(&path, |out| write_nodes_bin(out, ws))?;
        written.push(path);
    }
    Ok(written)
}

/// Writes `nodes.parquet` at `path`.
#[cfg(feature = "parquet")]
fn write_parquet_table(path: &Path, ws: &Workspace, robot: &Robot) -> Result<()> {
    write_atomically(path, |out| write_nodes_parquet(out, ws, robot))
}

/// Without the `parquet` feature there is no Parquet writer: an error
/// naming the file.
#[cfg(not(feature = "parquet"))]
fn write_parquet_table(path: &Path, _: &Workspace, _: &Robot) -> Result<()> {
    Err(crate::error::Error::invalid(
        "tables.parquet",
        format!(
            "{}: this build has no Parquet writer (feature `parquet` of hyrecro-core)",
            path.display()
        ),
    ))
}

/// The names of the files [`write_all`] writes for `tables`, in its order.
pub(crate) fn file_names(tables: Tables) -> Vec<&'static str> {
    let mut names = vec!["summary.json"];
    for (on, name) in [
        (tables.parquet, "nodes.parquet"),
        (tables.csv, "nodes.csv"),
        (tables.bin, "nodes.bin"),
    ] {
        if on {
            names.push(name);
        }
    }
    names
}

/// The cache key of the files of the workspace of `robot` on `slice`
/// (scene `scene_name`) with `options` and `tables`.
pub fn job_key(
    robot: &Robot,
    scene_name: &str,
    slice: &crate::workspace::Slice,
    options: &crate::workspace::Options,
    tables: Tables,
) -> Result<String> {
    // What decides the files: the robot, the scene, the options, the tables.
    crate::cache::key(
        "workspace",
        &json!({
            "robot": robot,
            "scene": scene_name,
            "slice": slice.identity(),
            "options": options,
            "tables": tables,
        }),
    )
}

/// The files of a workspace job ([`write_all_cached`]).
#[derive(Debug)]
pub struct Written {
    /// The files written, in [`write_all`]'s order.
    pub files: Vec<PathBuf>,
    /// The workspace when it was computed; `None` when the files came
    /// from the cache (as first written: `time_s` is the first run's).
    pub workspace: Option<Workspace>,
}

/// How a cached job's files were had.
enum Got {
    Cached(Vec<(String, Vec<u8>)>),
    Computed(Box<Workspace>, Vec<PathBuf>),
}

/// [`write_all`] through `cache`: with a sound entry for this job (key
/// [`job_key`]) its files are written into `dir` as stored; otherwise
/// `compute` gives the workspace, its files are written and stored. An
/// entry that fails its checks — including one whose bundle names other
/// files than `file_names`, or a name that is not a plain file name
/// ([`crate::cache::unbundle`]) — goes to `on_corrupt` and is recomputed:
/// nothing read from the cache is written outside `dir`.
#[allow(clippy::too_many_arguments)]
pub fn write_all_cached(
    dir: &Path,
    cache: &crate::cache::Cache,
    robot: &Robot,
    scene_name: &str,
    slice: &crate::workspace::Slice,
    options: &crate::workspace::Options,
    tables: Tables,
    compute: impl FnOnce() -> Result<Workspace>,
    on_corrupt: impl FnOnce(&str),
) -> Result<Written> {
    create_dir(dir)?;
    let key = job_key(robot, scene_name, slice, options, tables)?;
    let expected = file_names(tables);
    let decode = |bytes: &[u8]| {
        let files = crate::cache::unbundle(bytes)?;
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        if names != expected {
            return Err(format!(
                "the entry holds {names:?}, not the job's files {expected:?}"
            ));
        }
        Ok(Got::Cached(files))
    };
    let fresh = || {
        let ws = compute()?;
        let files = write_all(dir, &ws, robot, scene_name, tables)?;
        let mut entry = Vec::new();
        for (path, name) in files.iter().zip(&expected) {
            let bytes = std::fs::read(path).map_err(|e| crate::error::Error::io(path, e))?;
            entry.push((name.to_string(), bytes));
        }
        let content = crate::cache::bundle(&entry)?;
        Ok((Got::Computed(Box::new(ws), files), content))
    };
    match cache.get_or_compute(&key, decode, fresh, on_corrupt)?.0 {
        Got::Computed(ws, files) => Ok(Written {
            files,
            workspace: Some(*ws),
        }),
        Got::Cached(entry) => {
            let mut files = Vec::new();
            for (name, bytes) in &entry {
                let path = dir.join(name);
                write_atomically(&path, |out| out.write_all(bytes))?;
                files.push(path);
            }
            Ok(Written {
                files,
                workspace: None,
            })
        }
    }
}
