//! The designs of a sweep: the varied keys ([`Vary`]), the full factorial
//! or a seeded random set of their values ([`Design`]), and the robot of
//! each design ([`robot_for`]).

use rand::Rng;

use crate::error::{Error, Result};
use crate::random::{Stream, rng};
use crate::robot::Robot;

/// One varied key of the robot file (e.g. `geometry.t`) and its values.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Vary {
    /// Dotted key of the robot file: `section.field`.
    pub key: String,
    /// The values the key takes, in the file's units (cm, degrees).
    pub values: Vec<f64>,
}

/// Whether `key` has the form `section.field` (both parts non-empty).
pub(crate) fn is_key(key: &str) -> bool {
    key.split('.').count() == 2 && !key.split('.').any(str::is_empty)
}

impl Vary {
    /// Parses `KEY=FROM:TO:COUNT` (COUNT values evenly spaced, ends
    /// included) or `KEY=A,B,C`; the error (field `vary`) quotes the text
    /// and gives the reason.
    pub fn parse(text: &str) -> Result<Vary> {
        let bad = |reason: String| Error::invalid("vary", format!("`{text}`: {reason}"));
        let (key, spec) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=FROM:TO:COUNT or KEY=A,B,C".into()))?;
        let key = key.trim().to_string();
        if !is_key(&key) {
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
/// set, then validated as any robot file. Errors name the key (or the
/// robot file's field) at fault.
pub fn robot_for(base: &str, varies: &[Vary], design: &Design) -> Result<Robot> {
    let mut doc: toml::Table = toml::from_str(base)
        .map_err(|e| Error::invalid("robot", format!("the base robot file: {e}")))?;
    for (v, x) in varies.iter().zip(&design.values) {
        let Some((section, field)) = v.key.split_once('.').filter(|_| is_key(&v.key)) else {
            return Err(Error::invalid(
                v.key.as_str(),
                "not a `section.field` key of the robot file",
            ));
        };
        let table = doc
            .get_mut(section)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| {
                Error::invalid(
                    v.key.as_str(),
                    format!("the robot file has no section `{section}`"),
                )
            })?;
        match table.get(field) {
            Some(toml::Value::Float(_) | toml::Value::Integer(_)) | None => {
                table.insert(field.to_string(), toml::Value::Float(*x));
            }
            Some(_) => {
                return Err(Error::invalid(
                    v.key.as_str(),
                    "not a numeric key of the robot file",
                ));
            }
        }
    }
    let text = toml::to_string(&doc)
        .map_err(|e| Error::invalid("robot", format!("the design's robot file: {e}")))?;
    Robot::from_toml_str(&text, &format!("design {}", design.index))
}
