//! The box of a 2D view with its ticks and labels (cm).

use crate::workspace::Axis;

/// A tick spacing (cm) giving about six ticks over `span`: 1, 2 or 5 × 10^k.
fn tick_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * decade)
}

/// [`axes_lines`]: the box's five corners (closed), the ticks as
/// segments, the labels with their positions (cm, the view's (u, v)).
pub(crate) type AxesLines = ([[f32; 2]; 5], Vec<[[f32; 2]; 2]>, Vec<([f32; 2], String)>);

/// The frame of a 2D view over axes `a` (horizontal) and `b` (vertical)
/// named `names`: the box's corners, the ticks, and the labels (tick
/// values and the axes' names) at their positions, in the view's (u, v).
pub(crate) fn axes_lines(a: Axis, b: Axis, names: [&str; 2]) -> AxesLines {
    let (du, dv) = (tick_step(a.max - a.min), tick_step(b.max - b.min));
    let label_size = 0.02 * (a.max - a.min).max(b.max - b.min);
    let corners = [
        [a.min, b.min],
        [a.max, b.min],
        [a.max, b.max],
        [a.min, b.max],
        [a.min, b.min],
    ]
    .map(|[u, v]| [u as f32, v as f32]);
    let mut ticks: Vec<[[f32; 2]; 2]> = Vec::new();
    let mut labels: Vec<([f32; 2], String)> = Vec::new();
    let mut u = (a.min / du).ceil() * du;
    while u <= a.max + 1e-9 {
        let (x, y) = (u as f32, b.min as f32);
        ticks.push([[x, y], [x, y - label_size as f32]]);
        labels.push(([x, y - 2.5 * label_size as f32], format!("{u:.0}")));
        u += du;
    }
    let mut v = (b.min / dv).ceil() * dv;
    while v <= b.max + 1e-9 {
        let (x, y) = (a.min as f32, v as f32);
        ticks.push([[x, y], [x - label_size as f32, y]]);
        labels.push(([x - 4.0 * label_size as f32, y], format!("{v:.0}")));
        v += dv;
    }
    labels.push((
        [
            (a.max + 3.0 * label_size) as f32,
            (b.min - 2.5 * label_size) as f32,
        ],
        format!("{} (cm)", names[0]),
    ));
    labels.push((
        [
            (a.min - 4.0 * label_size) as f32,
            (b.max + 2.5 * label_size) as f32,
        ],
        format!("{} (cm)", names[1]),
    ));
    (corners, ticks, labels)
}
