//! A sweep's recording (`hyrecro sweep`, `sweep.rrd`): every metric as a
//! plot over each varied key, and for two or more keys a heat map of each
//! scene's union area over the first two.
//!
//! Entities: `sweep/<metric>/<scene>/<branch>` (Scalars) on one timeline per
//! varied key, named after the key, whose value counts thousandths of the
//! key's unit (cm, degrees) — Rerun timelines are integers — and on the
//! timeline `design` (the design's index); `sweep/heatmap/<scene>` (an RGB
//! image, first key along x, second along y, from dark (the smallest union
//! area) to bright (the largest), black = invalid designs) with `sweep/heatmap/<scene>/legend`.

use rerun::{Image, RecordingStream, Scalars, TextDocument};

use super::error::Result;
use crate::sweep::{Metrics, SweepRow, Vary};

/// The plotted metrics' entity names, in the order of [`plotted`].
const PLOTTED: [&str; 7] = [
    "area_cm2",
    "components",
    "largest_area_cm2",
    "boundary_length_cm",
    "barrier_length_cm",
    "union_area_cm2",
    "trajectory_blocked",
];

/// The plotted metrics with their names ([`PLOTTED`]).
fn plotted(m: &Metrics) -> [(&'static str, f64); 7] {
    let values = [
        m.area_cm2,
        m.components as f64,
        m.largest_area_cm2,
        m.boundary_length_cm,
        m.barrier_length_cm,
        m.union_area_cm2,
        m.blocked.map_or(f64::NAN, |b| f64::from(u8::from(b))),
    ];
    std::array::from_fn(|k| (PLOTTED[k], values[k]))
}

/// An entity path segment from a free text (scene names).
fn segment(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// Logs the sweep's plots and heat maps.
pub fn log_sweep(rec: &RecordingStream, varies: &[Vary], rows: &[SweepRow]) -> Result<()> {
    for row in rows {
        let (Some(m), Some(sigma)) = (&row.metrics, row.sigma) else {
            continue;
        };
        rec.set_time_sequence("design", row.design.index as i64);
        for (v, x) in varies.iter().zip(&row.design.values) {
            // Keys are non-empty (`Vary::parse`), so the name is valid.
            if let Ok(name) = rerun::TimelineName::try_new(v.key.as_str()) {
                rec.set_time_sequence(name, (x * 1000.0).round() as i64);
            }
        }
        let branch = format!("sigma1_{}_sigma2_{}", sigma[0], sigma[1]).replace('-', "neg");
        for (name, value) in plotted(m) {
            if value.is_finite() {
                rec.log(
                    format!("sweep/{name}/{}/{branch}", segment(&row.scene)),
                    &Scalars::single(value),
                )?;
            }
        }
    }
    rec.reset_time();
    let scenes = scene_names(rows);
    if varies.len() >= 2 {
        log_heatmaps(rec, varies, rows, &scenes)?;
    }
    send_layout(rec, varies, &scenes)
}

/// The scenes of the rows, in order of appearance.
fn scene_names(rows: &[SweepRow]) -> Vec<String> {
    let mut scenes: Vec<String> = Vec::new();
    for r in rows {
        if !scenes.contains(&r.scene) {
            scenes.push(r.scene.clone());
        }
    }
    scenes
}

/// The layout: one plot per metric (every scene and branch) over the first
/// key's timeline, the cursor at its end so that every design shows; below,
/// each scene's heat map with its legend.
fn send_layout(rec: &RecordingStream, varies: &[Vary], scenes: &[String]) -> Result<()> {
    use super::blueprint::{Node, TimeSettings, View, ViewKind, send};
    let plots: Vec<Node> = PLOTTED
        .iter()
        .map(|n| {
            Node::View(View::new(
                ViewKind::TimeSeries,
                *n,
                "/",
                &[format!("+ /sweep/{n}/**")],
            ))
        })
        .collect();
    let widths = vec![1.0; plots.len()];
    let mut rows = vec![Node::Row(plots, widths)];
    if varies.len() >= 2 {
        let maps: Vec<Node> = scenes
            .iter()
            .flat_map(|s| {
                let path = format!("/sweep/heatmap/{}", segment(s));
                [
                    Node::View(View::new(
                        ViewKind::Spatial2D,
                        format!(
                            "{s}: union area over ({}, {})",
                            varies[0].key, varies[1].key
                        ),
                        &path,
                        &[format!("+ {path}")],
                    )),
                    Node::View(View::new(
                        ViewKind::TextDocument,
                        "legend",
                        &format!("{path}/legend"),
                        &[format!("+ {path}/legend")],
                    )),
                ]
            })
            .collect();
        let widths = (0..maps.len())
            .map(|k| if k % 2 == 0 { 2.0 } else { 1.0 })
            .collect();
        rows.push(Node::Row(maps, widths));
    }
    let heights = vec![1.0; rows.len()];
    send(
        rec,
        &Node::Column(rows, heights),
        &TimeSettings {
            timeline: varies.first().map(|v| v.key.clone()),
            follow: true,
        },
    )
}

/// The mean union area (cm²) per (first key, second key) cell of `scene`
/// over the other keys, row-major in the second key; `None` for a cell
/// with no valid design.
fn mean_union_areas(rows: &[SweepRow], scene: &str, xs: &[f64], ys: &[f64]) -> Vec<Option<f64>> {
    let mut sum = vec![0.0; xs.len() * ys.len()];
    let mut count = vec![0usize; xs.len() * ys.len()];
    for r in rows.iter().filter(|r| r.scene == *scene) {
        let (Some(i), Some(j)) = (
            xs.iter().position(|x| *x == r.design.values[0]),
            ys.iter().position(|y| *y == r.design.values[1]),
        ) else {
            continue;
        };
        if let Some(m) = &r.metrics {
            sum[j * xs.len() + i] += m.union_area_cm2;
            count[j * xs.len() + i] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| (c > 0).then(|| s / c as f64))
        .collect()
}

/// One heat map per scene over the first two keys (mean over the others).
fn log_heatmaps(
    rec: &RecordingStream,
    varies: &[Vary],
    rows: &[SweepRow],
    scenes: &[String],
) -> Result<()> {
    // The keys' values as the designs have them (a merge knows only these).
    let axis = |k: usize| {
        let mut v: Vec<f64> = rows.iter().map(|r| r.design.values[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (axis(0), axis(1));
    for scene in scenes {
        let means = mean_union_areas(rows, scene, &xs, &ys);
        let hi = means
            .iter()
            .flatten()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let lo = means
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let mut rgb = Vec::with_capacity(means.len() * 3);
        // Rows of the image top-down: the second key's largest value first.
        for j in (0..ys.len()).rev() {
            for i in 0..xs.len() {
                let t = means[j * xs.len() + i]
                    .map(|v| if hi > lo { (v - lo) / (hi - lo) } else { 1.0 });
                rgb.extend_from_slice(&match t {
                    None => [0, 0, 0],
                    Some(t) => [
                        (40.0 + 215.0 * t) as u8,
                        (30.0 + 200.0 * t * t) as u8,
                        (90.0 * (1.0 - t) + 20.0) as u8,
                    ],
                });
            }
        }
        let path = format!("sweep/heatmap/{}", segment(scene));
        rec.log_static(
            path.as_str(),
            &Image::from_rgb24(rgb, [xs.len() as u32, ys.len() as u32]),
        )?;
        rec.log_static(
            format!("{path}/legend"),
            &TextDocument::new(format!(
                "{scene}: union area (cm², mean over the other keys) by design. x: {} from {} to {} ({} values); y: {} from {} (bottom) to {} (top); from dark ({lo:.0} cm²) to bright ({hi:.0} cm²), black = no valid design.",
                varies[0].key,
                xs[0],
                xs[xs.len() - 1],
                xs.len(),
                varies[1].key,
                ys[0],
                ys[ys.len() - 1]
            )),
        )?;
    }
    Ok(())
}
