//! Parsing the texts of options (grids, sweeps, points, targets) and
//! naming the library's fields after the flags that set them.

use anyhow::{Context, Result, bail};
use hyrecro::{Key, Scene};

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

/// What follows `@` in a pose: γ of a stack, or a rotation ᴬR_B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// γ (degrees) of the scene's orientation stack.
    Gamma(f64),
    /// A rotation of foot B in {A}.
    Rotation(nalgebra::Rotation3<f64>),
}

/// A pose of foot B as the command line gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseArg {
    /// Position in {A} (cm).
    pub position: nalgebra::Vector3<f64>,
    /// `None`: the slice's orientation (at the start, the layer nearest
    /// γ = 0; at the goal, any layer).
    pub orientation: Option<Orientation>,
}

/// The form of a pose, for error messages.
const POSE_FORM: &str = "X,Y[,Z][@γ | @rx=A,ry=B,rz=C (degrees, R = the product in the written order) | @m=R11,R12,…,R33 (rows)]";

/// Parses "x,y[,z][@…]" (cm, degrees; [`POSE_FORM`]); a missing z is
/// `default_z`.
pub fn parse_pose(text: &str, field: &str, default_z: f64) -> Result<PoseArg> {
    let (point, spec) = match text.split_once('@') {
        Some((p, s)) => (p, Some(s.trim())),
        None => (text, None),
    };
    let position = parse_point(point, field, default_z)?;
    let orientation = match spec {
        None => None,
        Some(s) => Some(parse_orientation(s, field, text)?),
    };
    Ok(PoseArg {
        position,
        orientation,
    })
}

/// Parses what follows `@`.
fn parse_orientation(spec: &str, field: &str, text: &str) -> Result<Orientation> {
    let bad = |why: &str| anyhow::anyhow!("invalid {field} `{text}`: {why}; expected {POSE_FORM}");
    if let Ok(g) = spec.parse::<f64>() {
        return Ok(Orientation::Gamma(g));
    }
    let number = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(&format!("`{v}` is not a finite number")))
    };
    if let Some(rows) = spec.strip_prefix("m=") {
        let v: Vec<f64> = rows.split(',').map(number).collect::<Result<_>>()?;
        let [a, b, c, d, e, f, g, h, i] = v.as_slice() else {
            return Err(bad(&format!("m= takes 9 numbers, got {}", v.len())));
        };
        let m = nalgebra::Matrix3::new(*a, *b, *c, *d, *e, *f, *g, *h, *i);
        let r = hyrecro::kinematics::rotation_from_matrix(&m, field)?;
        return Ok(Orientation::Rotation(r));
    }
    let mut r = nalgebra::Rotation3::identity();
    for term in spec.split(',') {
        let (axis, angle) = term
            .split_once('=')
            .ok_or_else(|| bad(&format!("`{term}` is not AXIS=DEGREES")))?;
        let axis = match axis.trim() {
            "rx" => nalgebra::Vector3::x_axis(),
            "ry" => nalgebra::Vector3::y_axis(),
            "rz" => nalgebra::Vector3::z_axis(),
            other => return Err(bad(&format!("`{other}` is not rx, ry or rz"))),
        };
        let a = number(angle)?.to_radians();
        r *= nalgebra::Rotation3::from_axis_angle(&axis, a);
    }
    Ok(Orientation::Rotation(r))
}

/// Parses "x,y[,z][@γ]" (cm, degrees) as a target of `slice`; a missing z
/// is `default_z`; a rotation must be one the slice (or a layer of its
/// stack) holds.
pub fn parse_target(
    text: &str,
    field: &str,
    default_z: f64,
    slice: &hyrecro::workspace::Slice,
) -> Result<hyrecro::planning::Target> {
    let pose = parse_pose(text, field, default_z)?;
    match pose.orientation {
        None => Ok(hyrecro::planning::Target {
            position: pose.position,
            gamma_deg: None,
        }),
        Some(Orientation::Gamma(g)) => Ok(hyrecro::planning::Target {
            position: pose.position,
            gamma_deg: Some(g),
        }),
        Some(Orientation::Rotation(r)) => hyrecro::planning::target_on(slice, &pose.position, &r)
            .with_context(|| {
                format!("invalid {field} `{text}`: the slice does not hold this pose")
            }),
    }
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
        hyrecro::Error::Invalid { key, reason } => hyrecro::Error::Invalid {
            key: match key.as_name() {
                Some(name) => Key::flag(&name.replace('_', "-")),
                None => key,
            },
            reason,
        },
        other => other,
    }
}

/// A library error about a field (`gamma_cost_per_deg`) renamed after the
/// flag that sets it (`--gamma-cost`), for the fields of `names`.
pub fn rename_fields(e: hyrecro::Error, names: &[(&str, &str)]) -> hyrecro::Error {
    match e {
        hyrecro::Error::Invalid { key, reason } => hyrecro::Error::Invalid {
            key: names
                .iter()
                .find(|(f, _)| key.as_name() == Some(f))
                .map_or(key, |(_, flag)| Key::from(*flag)),
            reason,
        },
        other => other,
    }
}

/// The scene of `--example N`.
pub fn example(n: u8) -> hyrecro::Result<Scene> {
    Scene::example(n).map_err(|e| rename_fields(e, &[("example", "--example")]))
}
