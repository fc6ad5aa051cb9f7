//! Python keyword arguments into the library's [`Settings`], each checked by its own name.

use dynfts::app::config::{AlphaSetting, BeamPreset, EstimatorKind, Settings};
use dynfts::model::multi::Load;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The keywords every task takes (the sensor's settings), in the library's order.
pub const SENSOR_KEYWORDS: [&str; 16] = [
    "beam",
    "length",
    "ei",
    "mass_per_length",
    "damping",
    "damping_ratio",
    "gauge_position",
    "strain_per_curvature",
    "loads",
    "modes",
    "alpha",
    "noise_std",
    "params",
    "estimator",
    "lag",
    "force_rate_std",
];

fn wrong(key: &str, expected: &str, value: &Bound<'_, PyAny>) -> PyErr {
    let shown = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    let ty = value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    PyValueError::new_err(format!("{key} = {shown} ({ty}): expected {expected}"))
}

/// A number, or its text (as the command line takes it: `"0.5"`).
pub fn float(key: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok(x);
    }
    v.extract::<String>()
        .ok()
        .and_then(|t| t.trim().parse::<f64>().ok())
        .ok_or_else(|| wrong(key, "a number", v))
}

/// A number, a sequence of numbers, or their text (`"0.1,0.15"`).
fn floats(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let expected = "a number or a sequence of numbers";
    if let Ok(x) = v.extract::<f64>() {
        return Ok(vec![x]);
    }
    if let Ok(t) = v.extract::<String>() {
        return t
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|_| wrong(key, expected, v));
    }
    v.extract::<Vec<f64>>().map_err(|_| wrong(key, expected, v))
}

/// An integer, or its text (`"3"`); a bool is refused (True is not a count).
pub fn integer(key: &str, v: &Bound<'_, PyAny>) -> PyResult<i64> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(wrong(key, "an integer", v));
    }
    if let Ok(x) = v.extract::<i64>() {
        return Ok(x);
    }
    v.extract::<String>()
        .ok()
        .and_then(|t| t.trim().parse::<i64>().ok())
        .ok_or_else(|| wrong(key, "an integer", v))
}

fn word(key: &str, v: &Bound<'_, PyAny>, choices: &[&str]) -> PyResult<String> {
    let expected = format!("one of {}", choices.join(", "));
    let text = v
        .extract::<String>()
        .map_err(|_| wrong(key, &expected, v))?;
    if choices.contains(&text.as_str()) {
        Ok(text)
    } else {
        Err(wrong(key, &expected, v))
    }
}

fn loads(v: &Bound<'_, PyAny>) -> PyResult<Vec<Load>> {
    let names: Vec<String> = match v.extract::<String>() {
        Ok(text) => text.split(',').map(|s| s.trim().to_string()).collect(),
        Err(_) => v.extract::<Vec<String>>().map_err(|_| {
            wrong(
                "loads",
                "'force', 'moment', 'force,moment' or a list of them",
                v,
            )
        })?,
    };
    names
        .iter()
        .map(|n| match n.as_str() {
            "force" => Ok(Load::Force),
            "moment" => Ok(Load::Moment),
            _ => Err(wrong(
                "loads",
                "'force', 'moment', 'force,moment' or a list of them",
                v,
            )),
        })
        .collect()
}

/// The keyword `key` of `task` is not one it takes: name the nearest one.
pub fn unknown(task: &str, key: &str, known: &[&str]) -> PyErr {
    let hint = match dynfts::validate::nearest(key, known) {
        Some(n) => format!("; did you mean {n}?"),
        None => format!("; it takes {}", known.join(", ")),
    };
    PyValueError::new_err(format!("{task}() got an unexpected keyword {key}{hint}"))
}

/// A task's own keywords with their values.
pub type Extra<'py> = Vec<(String, Bound<'py, PyAny>)>;

/// The sensor settings among `kwargs` (None counts as not given); the task's own keywords
/// (`extra`) are returned by name, anything else is refused with the nearest name.
pub fn from_kwargs<'py>(
    task: &str,
    kwargs: Option<&Bound<'py, PyDict>>,
    extra: &[&str],
) -> PyResult<(Settings, Extra<'py>)> {
    let mut s = Settings::default();
    let mut rest = Vec::new();
    let Some(kwargs) = kwargs else {
        return Ok((s, rest));
    };
    for (k, v) in kwargs.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        match key.as_str() {
            "beam" => {
                s.beam = match word("beam", &v, &["steel", "unit"])?.as_str() {
                    "unit" => BeamPreset::Unit,
                    _ => BeamPreset::Steel,
                }
            }
            "length" => s.length = Some(float(&key, &v)?),
            "ei" => s.ei = Some(float(&key, &v)?),
            "mass_per_length" => s.mass_per_length = Some(float(&key, &v)?),
            "damping" => s.damping = Some(float(&key, &v)?),
            "damping_ratio" => s.damping_ratio = floats(&key, &v)?,
            "gauge_position" => s.gauge_position = floats(&key, &v)?,
            "strain_per_curvature" => s.strain_per_curvature = floats(&key, &v)?,
            "loads" => s.loads = loads(&v)?,
            "modes" => s.modes = integer(&key, &v)?,
            "alpha" => {
                s.alpha = Some(match v.extract::<String>() {
                    Ok(t) if t == "auto" => AlphaSetting::Auto,
                    _ => AlphaSetting::Fixed(
                        float("alpha", &v)
                            .map_err(|_| wrong("alpha", "a number >= 0.5 or 'auto'", &v))?,
                    ),
                })
            }
            "noise_std" => s.noise_std = Some(float(&key, &v)?),
            "params" => {
                s.params = Some(
                    v.extract::<std::path::PathBuf>()
                        .map_err(|_| wrong("params", "a path", &v))?,
                )
            }
            "estimator" => {
                s.estimator = Some(match word("estimator", &v, &["seed", "kalman"])?.as_str() {
                    "seed" => EstimatorKind::Seed,
                    _ => EstimatorKind::Kalman,
                })
            }
            "lag" => s.lag = Some(integer(&key, &v)?),
            "force_rate_std" => s.force_rate_std = Some(float(&key, &v)?),
            k if extra.contains(&k) => rest.push((key.clone(), v)),
            k => {
                let known: Vec<&str> = SENSOR_KEYWORDS.iter().chain(extra).copied().collect();
                return Err(unknown(task, k, &known));
            }
        }
    }
    Ok((s, rest))
}
