//! The sweep table: its columns, CSV and (behind the `parquet` feature)
//! Parquet, one row per (design, scene, branch) as `docs/sweeps.md`
//! describes; [`write_tables`] writes both into a directory atomically.

use std::io::Write;
use std::path::{Path, PathBuf};
#[cfg(feature = "parquet")]
use std::sync::Arc;

#[cfg(feature = "parquet")]
use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
#[cfg(feature = "parquet")]
use arrow_array::{ArrayRef, RecordBatch};
#[cfg(feature = "parquet")]
use arrow_schema::{Field, Schema};

use crate::error::Result;
use crate::files::write_atomically;

use super::design::Vary;
use super::row::{Metrics, SweepRow};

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

/// The sweep table as one Arrow record batch; an error (not a panic) when
/// a row's values do not match the keys.
#[cfg(feature = "parquet")]
pub(crate) fn record_batch(varies: &[Vary], rows: &[SweepRow]) -> std::io::Result<RecordBatch> {
    let mut builders = Builders::new(rows.len(), varies.len());
    for r in rows {
        builders.push(r);
    }
    let arrays = builders.finish();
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
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(std::io::Error::other)
}

/// The sweep table's column builders, in the order of [`columns`].
#[cfg(feature = "parquet")]
struct Builders {
    design: UInt64Builder,
    keys: Vec<Float64Builder>,
    scene: StringBuilder,
    sigma: [arrow_array::builder::Int8Builder; 2],
    error: StringBuilder,
    /// reachable, components, boundary, barrier.
    counts: [UInt64Builder; 4],
    /// area, largest area, boundary length, barrier length, union area.
    measures: [Float64Builder; 5],
    blocked: BooleanBuilder,
    at: [Float64Builder; 3],
    ok: BooleanBuilder,
}

#[cfg(feature = "parquet")]
impl Builders {
    fn new(n: usize, keys: usize) -> Self {
        let f = || Float64Builder::with_capacity(n);
        let u = || UInt64Builder::with_capacity(n);
        let i = arrow_array::builder::Int8Builder::new;
        Builders {
            design: u(),
            keys: (0..keys).map(|_| f()).collect(),
            scene: StringBuilder::new(),
            sigma: [i(), i()],
            error: StringBuilder::new(),
            counts: [u(), u(), u(), u()],
            measures: [f(), f(), f(), f(), f()],
            blocked: BooleanBuilder::new(),
            at: [f(), f(), f()],
            ok: BooleanBuilder::new(),
        }
    }

    fn push(&mut self, r: &SweepRow) {
        self.design.append_value(r.design.index as u64);
        for (b, v) in self.keys.iter_mut().zip(&r.design.values) {
            b.append_value(*v);
        }
        self.scene.append_value(&r.scene);
        for (k, b) in self.sigma.iter_mut().enumerate() {
            b.append_option(r.sigma.map(|s| s[k]));
        }
        self.error.append_option(r.error.as_deref());
        let m = r.metrics.as_ref();
        let c = m.map(|m| [m.reachable, m.components, m.boundary, m.barrier]);
        for (k, b) in self.counts.iter_mut().enumerate() {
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
        for (k, b) in self.measures.iter_mut().enumerate() {
            b.append_option(x.map(|x| x[k]));
        }
        self.blocked.append_option(m.and_then(|m| m.blocked));
        for (k, b) in self.at.iter_mut().enumerate() {
            b.append_option(m.and_then(|m| m.blocked_at).map(|p| p[k]));
        }
        self.ok.append_value(r.error.is_none());
    }

    /// The columns in the order of [`columns`].
    fn finish(mut self) -> Vec<ArrayRef> {
        let u = |b: &mut UInt64Builder| Arc::new(b.finish()) as ArrayRef;
        let f = |b: &mut Float64Builder| Arc::new(b.finish()) as ArrayRef;
        let [reachable, components, boundary, barrier] = &mut self.counts;
        let [area, largest, boundary_length, barrier_length, union] = &mut self.measures;
        let mut arrays: Vec<ArrayRef> = vec![u(&mut self.design)];
        arrays.extend(self.keys.iter_mut().map(f));
        arrays.push(Arc::new(self.scene.finish()));
        for s in &mut self.sigma {
            arrays.push(Arc::new(s.finish()));
        }
        arrays.push(Arc::new(self.error.finish()));
        arrays.extend([
            u(reachable),
            f(area),
            u(components),
            f(largest),
            u(boundary),
            f(boundary_length),
            u(barrier),
            f(barrier_length),
            f(union),
        ]);
        arrays.push(Arc::new(self.blocked.finish()));
        arrays.extend(self.at.iter_mut().map(f));
        arrays.push(Arc::new(self.ok.finish()));
        arrays
    }
}

/// Writes the sweep table as Parquet (Snappy).
#[cfg(feature = "parquet")]
pub fn write_parquet(
    out: &mut (dyn Write + Send),
    varies: &[Vary],
    rows: &[SweepRow],
) -> std::io::Result<()> {
    let batch = record_batch(varies, rows)?;
    let props = crate::files::parquet_properties().build();
    let columns = batch
        .columns()
        .iter()
        .map(|a| crate::files::Column::Arrow(vec![a.clone()]));
    crate::files::write_parquet(out, batch.schema(), props, [columns.collect()])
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

/// Writes `DIR/sweep.parquet` (with the `parquet` feature) and
/// `DIR/sweep.csv`, each atomically; returns their paths. The rows must
/// have a value per key (as [`super::run()`] and [`super::merge()`] give them).
pub fn write_tables(dir: &Path, varies: &[Vary], rows: &[SweepRow]) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    #[cfg(feature = "parquet")]
    {
        let parquet = dir.join("sweep.parquet");
        write_atomically(&parquet, |out| write_parquet(out, varies, rows))?;
        written.push(parquet);
    }
    let csv = dir.join("sweep.csv");
    write_atomically(&csv, |out| write_csv(out, varies, rows))?;
    written.push(csv);
    Ok(written)
}
