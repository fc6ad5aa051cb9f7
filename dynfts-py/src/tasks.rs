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
/// or `time` \[s\]. Returns (columns, notes): the columns `time`, one per load, one
/// `<load>_quasi_static` per load and, with the Kalman filter, one `<load>_std` per load
/// (its steady-state posterior standard deviation), as arrays; the report lines.
/// Warnings are warned.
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
    let prepared = prepare(py, &strain, dt, time.as_ref(), sample_rate, fill_gaps)?;
    let columns: Vec<&[f64]> = prepared.columns.iter().map(|c| c.as_ref()).collect();
    let (t, tau, fills) = (prepared.time, prepared.tau, prepared.fills);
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
    // The Kalman filter's standard deviations, as columns like the CLI's.
    for (name, s) in loads.iter().zip(inverted.std) {
        out.set_item(format!("{name}_std"), s.into_pyarray(py))?;
    }
    Ok((out, notes))
}

/// A record's columns as the library takes them: borrowed from the array (copied only
/// where gaps were filled), with their times and period.
struct Prepared<'a> {
    columns: Vec<std::borrow::Cow<'a, [f64]>>,
    time: Vec<f64>,
    tau: f64,
    fills: Vec<dynfts::io::gaps::Filled>,
}

/// Checks `strain` (1-D, or 2-D with one row per gauge) and its timing (`dt` or `time`,
/// `sample_rate` overriding the times), filling gaps of up to `fill_gaps` samples first.
fn prepare<'a, 'py>(
    py: Python<'py>,
    strain: &'a PyReadonlyArrayDyn<'py, f64>,
    dt: Option<f64>,
    time: Option<&'a PyReadonlyArray1<'py, f64>>,
    sample_rate: Option<f64>,
    fill_gaps: usize,
) -> PyResult<Prepared<'a>> {
    let shape = strain.shape().to_vec();
    let flat = strain.as_slice().map_err(|_| {
        PyValueError::new_err("strain must be a contiguous float64 array (np.ascontiguousarray)")
    })?;
    let raw: Vec<&[f64]> = match shape.as_slice() {
        [_] => vec![flat],
        [rows, n] if *rows > 0 => flat.chunks(*n.max(&1)).take(*rows).collect(),
        _ => {
            return Err(PyValueError::new_err(format!(
                "strain has shape {shape:?}: give a 1-D array (one gauge) or a 2-D array with \
                 one row per gauge"
            )));
        }
    };
    let times = time.map(|t| t.as_slice()).transpose().map_err(|_| {
        PyValueError::new_err("time must be a contiguous float64 array (np.ascontiguousarray)")
    })?;
    // Gaps filled first, on the times given (or j dt), so every later check sees numbers.
    let (filled, fills) = match fill_gaps {
        0 => (None, Vec::new()),
        max_gap => {
            let n = raw.first().map_or(0, |c| c.len());
            let grid: Vec<f64> = match (times, dt) {
                (Some(t), _) => t.to_vec(),
                (None, dt) => (0..n).map(|j| j as f64 * dt.unwrap_or(1.0)).collect(),
            };
            let (c, f) = dynfts::app::record::fill_gaps(&grid, &raw, max_gap, "fill_gaps")
                .map_err(value_error)?;
            (Some(c), f)
        }
    };
    let columns: Vec<&[f64]> = match &filled {
        Some(c) => c.iter().map(|c| c.as_slice()).collect(),
        None => raw.clone(),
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
    Ok(Prepared {
        columns: match filled {
            Some(c) => c.into_iter().map(std::borrow::Cow::Owned).collect(),
            None => raw.into_iter().map(std::borrow::Cow::Borrowed).collect(),
        },
        time: t,
        tau,
        fills,
    })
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

/// The rig's own keywords (beside the sensor's), as `dynfts simulate` and `compare` take
/// them.
const RIG_KEYWORDS: [&str; 11] = [
    "scenario",
    "plant_modes",
    "dt",
    "duration",
    "amplitude",
    "noise",
    "adc_bits",
    "adc_range",
    "force_adc_bits",
    "seed",
    "moment_amplitude",
];

/// The keywords of a rig task: the rig's and `own`.
fn rig_task_keywords(own: &[&'static str]) -> Vec<&'static str> {
    RIG_KEYWORDS.iter().chain(own).copied().collect()
}

/// The scenario and rig settings among a task's keywords; the others are returned.
fn rig_settings<'py>(
    task: &str,
    extra: crate::settings::Extra<'py>,
) -> PyResult<(
    dynfts::rig::Scenario,
    dynfts::app::simulate::RigSettings,
    crate::settings::Extra<'py>,
)> {
    use crate::settings::{float, integer};
    use dynfts::rig::Scenario;
    let mut rig = dynfts::app::simulate::RigSettings {
        seed: 1,
        ..Default::default()
    };
    let (mut scenario, mut rest) = (None, Vec::new());
    for (key, v) in extra {
        let count = |v: &Bound<'py, PyAny>| -> PyResult<usize> {
            usize::try_from(integer(&key, v)?)
                .map_err(|_| PyValueError::new_err(format!("{key}: expected a count >= 0")))
        };
        match key.as_str() {
            "scenario" => {
                let name: String = v.extract().map_err(|_| {
                    PyValueError::new_err("scenario: expected a name, such as 'hammer'")
                })?;
                scenario = Some(Scenario::from_name(&name).ok_or_else(|| {
                    let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
                    PyValueError::new_err(format!(
                        "scenario = {name:?}: expected one of {}",
                        names.join(", ")
                    ))
                })?);
            }
            "plant_modes" => rig.plant_modes = Some(count(&v)?),
            "dt" => rig.dt = Some(float(&key, &v)?),
            "duration" => rig.duration = Some(float(&key, &v)?),
            "amplitude" => rig.amplitude = Some(float(&key, &v)?),
            "noise" => rig.noise = Some(float(&key, &v)?),
            "adc_bits" => rig.adc_bits = Some(integer(&key, &v)?),
            "adc_range" => rig.adc_range = Some(float(&key, &v)?),
            "force_adc_bits" => rig.force_adc_bits = Some(integer(&key, &v)?),
            "seed" => rig.seed = count(&v)? as u64,
            "moment_amplitude" => rig.moment_amplitude = Some(float(&key, &v)?),
            _ => rest.push((key, v)),
        }
    }
    let scenario = scenario.ok_or_else(|| {
        PyValueError::new_err(format!(
            "{task}() needs scenario, the test force (such as 'hammer')"
        ))
    })?;
    Ok((scenario, rig, rest))
}

/// `simulate(scenario, **settings)`: the rig, the sensor and its inverse in process.
/// Returns (report, columns): `dynfts simulate`'s report as JSON text (its `--json`, key for
/// key), and the record's columns as arrays under the names of its `--csv`.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
pub fn simulate<'py>(
    py: Python<'py>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    use dynfts::app::simulate::{Report, Request};
    let (settings, extra) =
        from_kwargs("simulate", kwargs, &rig_task_keywords(&["allow_unstable"]))?;
    let (scenario, rig, rest) = rig_settings("simulate", extra)?;
    let mut allow_unstable = false;
    for (_, v) in rest {
        allow_unstable = v.is_truthy()?;
    }
    let sensor = settings
        .resolve(
            dynfts::estimate::theta::MAX_INVERTER_MODES,
            Spelling::Keywords,
        )
        .map_err(value_error)?;
    let request = Request {
        scenario,
        rig,
        allow_unstable,
    };
    let report = py
        .allow_threads(|| dynfts::app::simulate::simulate(&sensor, &request))
        .map_err(value_error)?;
    let text = serde_json::to_string(&report).map_err(value_error)?;
    let columns = PyDict::new(py);
    match report {
        Report::One(r) => {
            let rec = r.record;
            columns.set_item("time", rec.time.into_pyarray(py))?;
            columns.set_item("force", rec.force_measured.into_pyarray(py))?;
            columns.set_item("strain", rec.strain.into_pyarray(py))?;
            columns.set_item("force_dynamic", rec.dynamic.into_pyarray(py))?;
            columns.set_item("force_quasi_static", rec.quasi_static.into_pyarray(py))?;
        }
        Report::Several(r) => {
            for (name, v) in r.columns() {
                columns.set_item(name, v.to_vec().into_pyarray(py))?;
            }
        }
    }
    Ok((text, columns))
}

/// `compare(scenario, **settings)`: every estimator on the same simulated record, with the
/// sweeps unless `no_sweep`. Returns `dynfts compare`'s report as JSON text (its `--json`,
/// key for key).
#[pyfunction]
#[pyo3(signature = (**kwargs))]
pub fn compare<'py>(py: Python<'py>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<String> {
    let (settings, extra) = from_kwargs("compare", kwargs, &rig_task_keywords(&["no_sweep"]))?;
    let (scenario, rig, rest) = rig_settings("compare", extra)?;
    let mut sweep = true;
    for (_, v) in rest {
        sweep = !v.is_truthy()?;
    }
    let sensor = settings
        .resolve(
            dynfts::estimate::theta::MAX_INVERTER_MODES,
            Spelling::Keywords,
        )
        .map_err(value_error)?;
    let request = dynfts::app::compare::Request {
        scenario,
        rig,
        sweep,
    };
    let report = py
        .allow_threads(|| dynfts::app::compare::compare(&sensor, &request))
        .map_err(value_error)?;
    serde_json::to_string(&report).map_err(value_error)
}

/// `identify(force, strain, dt=None, time=None, **settings)`: commissioning from a hammer
/// record. `force` \[N\] is 1-D; `strain` 1-D for one gauge or 2-D with one row per gauge;
/// give `dt` \[s\] or `time` \[s\]; `write_params` writes the parameter file for `params=`.
/// Returns `dynfts identify`'s report as JSON text (its `--json`, key for key; its `input`
/// is "arrays").
#[pyfunction]
#[pyo3(signature = (force, strain, dt=None, time=None, **kwargs))]
pub fn identify<'py>(
    py: Python<'py>,
    force: PyReadonlyArray1<'py, f64>,
    strain: PyReadonlyArrayDyn<'py, f64>,
    dt: Option<f64>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    use crate::settings::{float, integer};
    use dynfts::app::identify::{ModelKind, Record, Request};
    use dynfts::identification::DampingModel;
    const KEYWORDS: [&str; 20] = [
        "write_params",
        "moment_calibration",
        "modes",
        "model",
        "damping_model",
        "boundary",
        "clamp_rotation_stiffness",
        "clamp_translation_stiffness",
        "tip_mass",
        "tip_inertia",
        "start_frequency",
        "length",
        "mass_per_length",
        "gauge_position",
        "start_ei",
        "start_damping",
        "start_strain_per_curvature",
        "max_normalised_rms",
        "sample_rate",
        "fill_gaps",
    ];
    let mut request = Request::default();
    let (mut sample_rate, mut fill_gaps, mut write_params) = (None, 0usize, None);
    let (mut boundary, mut ends) = (None, [None; 4]);
    for (k, v) in kwargs
        .map(|k| k.iter().collect::<Vec<_>>())
        .unwrap_or_default()
    {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let word = |choices: &[&str]| -> PyResult<String> {
            v.extract::<String>()
                .ok()
                .filter(|w| choices.contains(&w.as_str()))
                .ok_or_else(|| {
                    PyValueError::new_err(format!("{key}: expected one of {}", choices.join(", ")))
                })
        };
        let numbers = || -> PyResult<Vec<f64>> {
            match v.extract::<f64>() {
                Ok(x) => Ok(vec![x]),
                Err(_) => v.extract().map_err(|_| {
                    PyValueError::new_err(format!("{key}: expected a number or a list of them"))
                }),
            }
        };
        match key.as_str() {
            "write_params" => {
                write_params = Some(
                    v.extract::<std::path::PathBuf>()
                        .map_err(|_| PyValueError::new_err("write_params: expected a path"))?,
                )
            }
            "modes" => request.modes = integer(&key, &v)?,
            "moment_calibration" => {
                let bad = || {
                    PyValueError::new_err(
                        "moment_calibration: expected (moment, strain): the known static \
                         moments [N m], 1-D, and each gauge's strain under them, 1-D for one \
                         gauge or one row per gauge",
                    )
                };
                let (moment, strain): (Vec<f64>, Bound<'py, PyAny>) =
                    v.extract().map_err(|_| bad())?;
                let strain: Vec<Vec<f64>> = match strain.extract::<Vec<f64>>() {
                    Ok(one) => vec![one],
                    Err(_) => strain.extract().map_err(|_| bad())?,
                };
                request.moment_calibration = Some(dynfts::app::identify::MomentCalibration {
                    source: "arrays".into(),
                    moment,
                    strain,
                });
            }
            "model" => {
                request.model = match word(&["beam", "modal"])?.as_str() {
                    "modal" => ModelKind::Modal,
                    _ => ModelKind::Beam,
                }
            }
            "damping_model" => {
                request.damping_model = match word(&["structural", "ratios", "auto"])?.as_str() {
                    "structural" => DampingModel::Structural,
                    "ratios" => DampingModel::Ratios,
                    _ => DampingModel::Auto,
                }
            }
            "boundary" => {
                use dynfts::app::identify::BoundaryChoice;
                boundary = Some(match word(&["auto", "fit", "ideal"])?.as_str() {
                    "fit" => BoundaryChoice::Fit,
                    "ideal" => BoundaryChoice::Ideal,
                    _ => BoundaryChoice::Auto,
                })
            }
            "clamp_rotation_stiffness" => ends[0] = Some(float(&key, &v)?),
            "clamp_translation_stiffness" => ends[1] = Some(float(&key, &v)?),
            "tip_mass" => ends[2] = Some(float(&key, &v)?),
            "tip_inertia" => ends[3] = Some(float(&key, &v)?),
            "start_frequency" => request.start_frequency = numbers()?,
            "gauge_position" => request.gauge_position = numbers()?,
            "length" => request.length = Some(float(&key, &v)?),
            "mass_per_length" => request.mass_per_length = Some(float(&key, &v)?),
            "start_ei" => request.start_ei = Some(float(&key, &v)?),
            "start_damping" => request.start_damping = Some(float(&key, &v)?),
            "start_strain_per_curvature" => {
                request.start_strain_per_curvature = Some(float(&key, &v)?)
            }
            "max_normalised_rms" => request.max_normalised_rms = float(&key, &v)?,
            "sample_rate" => {
                let rate = float(&key, &v)?;
                sample_rate = Some(
                    dynfts::validate::Bound::POSITIVE
                        .check("sample_rate", rate, "Hz")
                        .map_err(value_error)?,
                );
            }
            "fill_gaps" => {
                fill_gaps = usize::try_from(integer(&key, &v)?).map_err(|_| {
                    PyValueError::new_err("fill_gaps: expected a whole number of samples")
                })?
            }
            other => return Err(crate::settings::unknown("identify", other, &KEYWORDS)),
        }
    }
    request.boundary = dynfts::app::identify::boundary_model(boundary, ends, Spelling::Keywords)
        .map_err(value_error)?;
    let force = force.as_slice().map_err(|_| {
        PyValueError::new_err("force must be a contiguous float64 array (np.ascontiguousarray)")
    })?;
    let prepared = prepare(py, &strain, dt, time.as_ref(), sample_rate, fill_gaps)?;
    let n = prepared.columns.first().map_or(0, |c| c.len());
    if force.len() != n {
        return Err(PyValueError::new_err(format!(
            "force has {} samples and strain {n}; give one force sample per strain sample",
            force.len()
        )));
    }
    if let Some(j) = force.iter().position(|f| !f.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "force[{j}] = {} is not finite; give it a value (or cut the record there)",
            force[j]
        )));
    }
    let record = Record {
        source: "arrays".into(),
        time: prepared.time,
        force: force.to_vec(),
        strain: prepared
            .columns
            .into_iter()
            .map(|c| c.into_owned())
            .collect(),
        tau: prepared.tau,
    };
    let identified = py
        .allow_threads(|| dynfts::app::identify::identify(&request, record, Spelling::Keywords))
        .map_err(value_error)?;
    if let Some(path) = write_params {
        dynfts::io::params::write(&path, &identified.params_file()).map_err(value_error)?;
    }
    serde_json::to_string(&identified.report()).map_err(value_error)
}
