//! The library's tasks called directly with numpy arrays: no files, no command line.

use crate::settings::from_kwargs;
use dynfts::app::config::Spelling;
use dynfts::app::record::{Timing, checked};
use dynfts::estimate::theta::MAX_INVERTER_MODES;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `invert(strain, dt=None, time=None, **settings)`: the loads from a strain record.
/// `strain` is float64, 1-D for one gauge or 2-D with one row per gauge; give `dt` \[s\]
/// or `time` \[s\]. Returns (columns, notes): the columns `time`, one per load and one
/// `<load>_quasi_static` per load, as arrays; the report lines. Warnings are warned.
#[pyfunction]
#[pyo3(signature = (strain, dt=None, time=None, **kwargs))]
pub fn invert<'py>(
    py: Python<'py>,
    strain: PyReadonlyArrayDyn<'py, f64>,
    dt: Option<f64>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
    let (settings, extra) = from_kwargs(
        "invert",
        kwargs,
        &["allow_unstable", "sample_rate", "tare", "fill_gaps"],
    )?;
    let mut fill_gaps = 0usize;
    let mut options = dynfts::app::invert::Options::default();
    let mut sample_rate = None;
    for (key, v) in extra {
        match key.as_str() {
            "allow_unstable" => options.allow_unstable = v.is_truthy()?,
            "fill_gaps" => {
                fill_gaps = v.extract().map_err(|_| {
                    PyValueError::new_err("fill_gaps: expected a whole number of samples")
                })?
            }
            "tare" => {
                options.tare = Some(v.extract().map_err(|_| {
                    PyValueError::new_err("tare: expected a number, the unloaded seconds [s]")
                })?)
            }
            _ => {
                let rate: f64 = v
                    .extract()
                    .map_err(|_| PyValueError::new_err("sample_rate: expected a number [Hz]"))?;
                sample_rate = Some(
                    dynfts::validate::Bound::POSITIVE
                        .check("sample_rate", rate, "Hz")
                        .map_err(value_error)?,
                );
            }
        }
    }
    let config = settings
        .resolve(MAX_INVERTER_MODES, Spelling::Keywords)
        .map_err(value_error)?;
    let shape = strain.shape().to_vec();
    let flat = strain.as_slice().map_err(|_| {
        PyValueError::new_err("strain must be a contiguous float64 array (np.ascontiguousarray)")
    })?;
    let columns: Vec<&[f64]> = match shape.as_slice() {
        [_] => vec![flat],
        [rows, n] if *rows > 0 => flat.chunks(*n.max(&1)).take(*rows).collect(),
        _ => {
            return Err(PyValueError::new_err(format!(
                "strain has shape {shape:?}: give a 1-D array (one gauge) or a 2-D array with \
                 one row per gauge"
            )));
        }
    };
    let times = time
        .as_ref()
        .map(|t| t.as_slice())
        .transpose()
        .map_err(|_| {
            PyValueError::new_err("time must be a contiguous float64 array (np.ascontiguousarray)")
        })?;
    // Gaps filled first, on the times given (or j dt), so every later check sees numbers.
    let filled_columns: Vec<Vec<f64>>;
    let mut fills = Vec::new();
    let columns: Vec<&[f64]> = match fill_gaps {
        0 => columns,
        max_gap => {
            let n = columns.first().map_or(0, |c| c.len());
            let grid: Vec<f64> = match (times, dt) {
                (Some(t), _) => t.to_vec(),
                (None, dt) => (0..n).map(|j| j as f64 * dt.unwrap_or(1.0)).collect(),
            };
            let (c, f) = dynfts::app::record::fill_gaps(&grid, &columns, max_gap, "fill_gaps")
                .map_err(value_error)?;
            filled_columns = c;
            fills = f;
            filled_columns.iter().map(|c| c.as_slice()).collect()
        }
    };
    let timing = match (dt, times) {
        (Some(dt), None) => Timing::Period(dt),
        (None, Some(t)) => Timing::Times(t),
        (None, None) => {
            return Err(PyValueError::new_err(
                "give dt [s] (the sampling period) or time [s] (one per sample)",
            ));
        }
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("give dt [s] or time [s], not both"));
        }
    };
    // sample_rate [Hz] overrides the times (jittered or coarse ones), from the first.
    let timing = match (sample_rate, timing) {
        (None, timing) => timing,
        (Some(_), Timing::Period(_)) => {
            return Err(PyValueError::new_err(
                "give dt [s] or sample_rate [Hz], not both",
            ));
        }
        (Some(rate), Timing::Times(t)) => {
            checked(Timing::Times(t), &columns).map_err(value_error)?;
            Timing::Period(1.0 / rate)
        }
    };
    let (mut t, tau) = checked(timing, &columns).map_err(value_error)?;
    if let (Some(_), Some(first)) = (sample_rate, times.and_then(|t| t.first())) {
        t.iter_mut().for_each(|v| *v += first);
    }
    // Warned before the inversion, which a wrong time unit may make fail.
    if let Some(w) = dynfts::io::record::time_unit_warning(tau) {
        let text = w.replace("write `time [ms]` in the header", "give time in seconds");
        let text = std::ffi::CString::new(text).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 2)?;
    }
    let inverted = py
        .allow_threads(|| dynfts::app::invert::invert(&config, &t, tau, &columns, options))
        .map_err(value_error)?;
    for w in &inverted.warnings {
        let text = std::ffi::CString::new(w.as_str()).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 2)?;
    }
    let mut notes = vec![format!("inverted {}", inverted.summary)];
    notes.extend(
        fills
            .iter()
            .map(|f| format!("filled {} (linear)", f.describe())),
    );
    notes.extend(inverted.tare.as_ref().map(|t| t.describe()));
    notes.extend(inverted.detail.clone());
    let out = PyDict::new(py);
    out.set_item("time", t.into_pyarray(py))?;
    let loads = inverted.loads.clone();
    for (name, v) in loads.iter().zip(inverted.estimate) {
        out.set_item(*name, v.into_pyarray(py))?;
    }
    for (name, v) in loads.iter().zip(inverted.quasi_static) {
        out.set_item(format!("{name}_quasi_static"), v.into_pyarray(py))?;
    }
    Ok((out, notes))
}

/// `design(**settings)`: the gauge-placement study (`dynfts design`'s report). Returns the
/// report as JSON text (the command line's `--json`, key for key), which the Python half
/// loads into a dict.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
pub fn design(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<String> {
    use dynfts::app::design::Request;
    let (settings, extra) = from_kwargs(
        "design",
        kwargs,
        &["tolerance", "points", "h", "evaluate", "min_spacing"],
    )?;
    let mut request = Request::default();
    for (key, v) in extra {
        let number = |what: &str| -> PyResult<f64> {
            v.extract()
                .map_err(|_| PyValueError::new_err(format!("{key}: expected {what}")))
        };
        match key.as_str() {
            "tolerance" => request.tolerance = number("a number, a fraction of L")?,
            "min_spacing" => request.min_spacing = number("a number, a fraction of L")?,
            "evaluate" => request.evaluate = v.is_truthy()?,
            "points" => {
                request.points = v.extract().map_err(|_| {
                    PyValueError::new_err("points: expected a whole number of grid points")
                })?
            }
            _ => {
                request.h = match v.extract::<f64>() {
                    Ok(h) => vec![h],
                    Err(_) => v.extract().map_err(|_| {
                        PyValueError::new_err("h: expected a position [m] or a list of them")
                    })?,
                }
            }
        }
    }
    let sensor = dynfts::app::design::sensor(&settings, Spelling::Keywords).map_err(value_error)?;
    let report = py
        .allow_threads(|| dynfts::app::design::design(&sensor, &request))
        .map_err(value_error)?;
    serde_json::to_string(&report).map_err(value_error)
}
