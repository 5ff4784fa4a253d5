//! Parsing the texts of options (grids, sweeps, points, targets) and
//! naming the library's fields after the flags that set them.

use anyhow::{Context, Result, bail};
use hyrecro::Scene;

/// Sets the node counts of the scene's free axes from `--grid`; the error
/// names the scene when the counts do not match its free axes.
pub fn apply_grid(scene: &mut Scene, text: &str) -> Result<()> {
    let counts = parse_grid(text)?;
    let free: Vec<usize> = (0..3)
        .filter(|&k| scene.slice.grid.axes[k].is_free())
        .collect();
    if counts.len() != free.len() {
        bail!(
            "invalid --grid `{text}`: scene `{}` has {} free axes, the option gives {}",
            scene.name,
            free.len(),
            counts.len()
        );
    }
    for (k, n) in free.into_iter().zip(counts) {
        scene.slice.grid.axes[k].n = n;
    }
    Ok(())
}

/// Parses `--grid NXxNY[xNZ]` into node counts.
pub fn parse_grid(text: &str) -> Result<Vec<usize>> {
    let parts: Vec<&str> = text.split(['x', 'X']).collect();
    if !(2..=3).contains(&parts.len()) {
        bail!("invalid --grid `{text}`: expected NXxNY or NXxNYxNZ, e.g. 200x200");
    }
    parts
        .iter()
        .map(|p| {
            let n: usize = p
                .trim()
                .parse()
                .with_context(|| format!("invalid --grid `{text}`: `{p}` is not a node count"))?;
            if n < 2 {
                bail!("invalid --grid `{text}`: every axis needs at least 2 nodes");
            }
            Ok(n)
        })
        .collect()
}

/// Parses "AXIS:FROM:TO:N".
pub fn parse_sweep(text: &str) -> Result<hyrecro::workspace::Sweep> {
    let bad =
        || anyhow::anyhow!("invalid --sweep `{text}`: expected AXIS:FROM:TO:N, e.g. z:-180:180:72");
    let parts: Vec<&str> = text.split(':').collect();
    let [axis, from, to, n] = parts.as_slice() else {
        return Err(bad());
    };
    let axis = hyrecro::workspace::Sweep::named_axis(axis.trim()).ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    Ok(hyrecro::workspace::Sweep::new(
        axis,
        num(from)?,
        num(to)?,
        n,
        "--sweep",
    )?)
}

/// Parses "x,y[,z][@γ]" (cm, degrees); a missing z is `default_z`.
pub fn parse_target(text: &str, field: &str, default_z: f64) -> Result<hyrecro::planning::Target> {
    let (point, gamma) = match text.split_once('@') {
        Some((p, g)) => {
            let g: f64 = g.trim().parse().with_context(|| {
                format!("invalid {field} `{text}`: γ after @ must be a number of degrees")
            })?;
            (p, Some(g))
        }
        None => (text, None),
    };
    Ok(hyrecro::planning::Target {
        position: parse_point(point, field, default_z)?,
        gamma_deg: gamma,
    })
}

/// Parses "x,y" or "x,y,z" (cm); a missing z is `default_z`.
pub fn parse_point(text: &str, field: &str, default_z: f64) -> Result<nalgebra::Vector3<f64>> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("invalid {field} `{text}`: expected X,Y or X,Y,Z in cm"))?;
    match v.as_slice() {
        [x, y] => Ok(nalgebra::Vector3::new(*x, *y, default_z)),
        [x, y, z] => Ok(nalgebra::Vector3::new(*x, *y, *z)),
        _ => bail!("invalid {field} `{text}`: expected X,Y or X,Y,Z in cm"),
    }
}

/// A library error about an option's field (`seed_spacing`), renamed after
/// the flag that sets it (`--seed-spacing`).
pub fn as_flag(e: hyrecro::Error) -> hyrecro::Error {
    match e {
        hyrecro::Error::Invalid { field, reason } => hyrecro::Error::Invalid {
            field: format!("--{}", field.replace('_', "-")),
            reason,
        },
        other => other,
    }
}

/// A library error about a field (`gamma_cost_per_deg`) renamed after the
/// flag that sets it (`--gamma-cost`), for the fields of `names`.
pub fn rename_fields(e: hyrecro::Error, names: &[(&str, &str)]) -> hyrecro::Error {
    match e {
        hyrecro::Error::Invalid { field, reason } => hyrecro::Error::Invalid {
            field: names
                .iter()
                .find(|(f, _)| *f == field)
                .map_or(field, |(_, flag)| flag.to_string()),
            reason,
        },
        other => other,
    }
}

/// The scene of `--example N`.
pub fn example(n: u8) -> hyrecro::Result<Scene> {
    Scene::example(n).map_err(|e| rename_fields(e, &[("example", "--example")]))
}
