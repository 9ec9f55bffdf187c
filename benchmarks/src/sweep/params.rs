//! Sweepable parameters: a registry of names with kinds and valid ranges, and parsing of
//! `NAME=v1,v2,...` against it.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::grid::Axis;
use crate::error::{Error, Result};

/// A parameter value on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// Integer parameter (counts, seeds).
    Int(i64),
    /// Real parameter (noise levels, thresholds).
    Float(f64),
}

impl Value {
    /// The value as `f64` (integers converted).
    pub fn as_f64(self) -> f64 {
        match self {
            Value::Int(i) => i as f64,
            Value::Float(f) => f,
        }
    }

    /// The value as an integer, if it is one.
    pub fn as_i64(self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(i),
            Value::Float(_) => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x}"),
        }
    }
}

/// Whether a parameter takes integers or reals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Integers only.
    Int,
    /// Any finite real.
    Float,
}

/// A sweepable parameter: its validator is the kind plus the inclusive range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Name used in `--param NAME=...`.
    pub name: &'static str,
    /// One-line description with units.
    pub description: &'static str,
    /// Integer or real.
    pub kind: Kind,
    /// Smallest valid value (inclusive).
    pub min: f64,
    /// Largest valid value (inclusive).
    pub max: f64,
}

impl ParamSpec {
    /// Parses one value text into a validated [`Value`].
    pub fn parse_value(&self, text: &str) -> std::result::Result<Value, String> {
        let v = match self.kind {
            Kind::Int => Value::Int(
                text.parse::<i64>()
                    .map_err(|_| format!("value {text:?} is not an integer"))?,
            ),
            Kind::Float => {
                let x = text
                    .parse::<f64>()
                    .map_err(|_| format!("value {text:?} is not a number"))?;
                if !x.is_finite() {
                    return Err(format!("value {text:?} is not finite"));
                }
                Value::Float(x)
            }
        };
        self.validate(v)?;
        Ok(v)
    }

    /// Checks kind and range.
    pub fn validate(&self, v: Value) -> std::result::Result<(), String> {
        if self.kind == Kind::Int && v.as_i64().is_none() {
            return Err(format!("value {v} is not an integer"));
        }
        let x = v.as_f64();
        if !(x >= self.min && x <= self.max) {
            return Err(format!("value {v} outside [{}, {}]", self.min, self.max));
        }
        Ok(())
    }
}

/// The parameters a sweep may vary.
#[derive(Debug, Clone, PartialEq)]
pub struct Registry {
    specs: Vec<ParamSpec>,
}

impl Registry {
    /// A registry of the given parameters.
    pub fn new(specs: Vec<ParamSpec>) -> Self {
        Registry { specs }
    }

    /// The suite's standard sweepable parameters (DESIGN §7, issue 8); experiments map
    /// each name onto their config structs.
    pub fn standard() -> Self {
        let p = |name, kind, min, max, description| ParamSpec {
            name,
            description,
            kind,
            min,
            max,
        };
        Registry::new(vec![
            p(
                "ensemble_size",
                Kind::Int,
                2.0,
                10_000.0,
                "BIP ensemble members (count)",
            ),
            p(
                "basis_count",
                Kind::Int,
                2.0,
                100.0,
                "Gaussian basis functions per DoF without a kind basis: pose and sensors; joints keep theirs (count)",
            ),
            p(
                "basis_width",
                Kind::Float,
                1e-4,
                1.0,
                "Gaussian basis variance over phase, same DoFs as basis_count (phase²)",
            ),
            p(
                "mi_threshold",
                Kind::Float,
                0.0,
                10.0,
                "MIFS: stop adding sensors below this mutual-information gain (paper 0.07)",
            ),
            p(
                "ols_tolerance",
                Kind::Float,
                1e-12,
                1.0,
                "Group+OLS: stop adding basis functions below this error-reduction ratio",
            ),
            p(
                "process_noise",
                Kind::Float,
                0.0,
                1.0,
                "phase process-noise intensity q of the piecewise white-noise model",
            ),
            p(
                "r_floor",
                Kind::Float,
                1e-12,
                1e9,
                "BIP measurement-noise floor added to each observed DoF's training residual (px², raw counts²)",
            ),
            p(
                "look_ahead",
                Kind::Float,
                0.0,
                0.5,
                "phase look-ahead added to the phase estimate (phase units)",
            ),
            p(
                "sensor_noise",
                Kind::Float,
                0.0,
                255.0,
                "force-sensor noise standard deviation (raw units)",
            ),
            p(
                "pose_noise",
                Kind::Float,
                0.0,
                100.0,
                "keypoint noise standard deviation (pixels)",
            ),
            p(
                "population",
                Kind::Int,
                1.0,
                100_000.0,
                "number of sampled partners (count)",
            ),
            p(
                "seed",
                Kind::Int,
                0.0,
                i64::MAX as f64,
                "master seed (replicates)",
            ),
            p(
                "data_seed",
                Kind::Int,
                0.0,
                i64::MAX as f64,
                "online job: seed of the dataset each point generates and trains on (dataset replicates)",
            ),
        ])
    }

    /// All parameters, in registry order.
    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    /// The parameter called `name`.
    pub fn get(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    /// Parses `NAME=v1,v2,...` into an axis; errors name the argument and say what is
    /// wrong (unknown name with the known ones listed, bad or duplicate value, range).
    pub fn parse_axis(&self, arg: &str) -> Result<Axis> {
        let label = format!("--param {arg}");
        let Some((name, values)) = arg.split_once('=') else {
            return Err(Error::arg(label, "expected NAME=v1,v2,..."));
        };
        let name = name.trim();
        let Some(spec) = self.get(name) else {
            let known: Vec<&str> = self.specs.iter().map(|s| s.name).collect();
            return Err(Error::arg(
                label,
                format!("unknown parameter {name:?} (known: {})", known.join(", ")),
            ));
        };
        let mut parsed: Vec<Value> = Vec::new();
        for text in values.split(',').map(str::trim) {
            if text.is_empty() {
                return Err(Error::arg(label, "empty value in list"));
            }
            let v = spec
                .parse_value(text)
                .map_err(|e| Error::arg(label.clone(), format!("{name}: {e}")))?;
            if parsed.contains(&v) {
                return Err(Error::arg(label, format!("{name}: duplicate value {v}")));
            }
            parsed.push(v);
        }
        Ok(Axis {
            name: spec.name.to_string(),
            values: parsed,
        })
    }
}
