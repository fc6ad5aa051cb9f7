//! `dynfts._dynfts`, the native half of the Python package: every task (`invert`,
//! `design`, `simulate`, `compare`, `identify`) on the library's application layer with
//! numpy arrays (`tasks`, `settings`), the FMU's streaming estimator as a class, and
//! `run_cli`, any subcommand in-process (the same argument parser, defaults and refusals
//! as `dynfts`; its reports collected in the calling thread's buffers) for what has no
//! task. The Python half (`python/dynfts/__init__.py`) loads the reports into dicts.
#![warn(missing_docs)]

mod settings;
mod tasks;

use clap::{CommandFactory, Parser};
use dynfts::cli;
use dynfts::estimate::kalman::MultiSettings;
use dynfts::estimate::stream::{Stream as CoreStream, StreamMethod};
use dynfts::model::Damping;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::model::sampled::Hold;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// What `run_cli` returns: standard output, standard error, and the in-memory records the
/// run wrote (path to bytes).
type CliOutput = (String, String, std::collections::BTreeMap<String, Vec<u8>>);

/// Runs `dynfts ARGV...` (ARGV without the program name); returns what it printed on
/// standard output and on standard error (its reports and warnings), and the records it
/// wrote to `dynfts-memory:` paths. `files` are records it may read under such paths
/// (path to the CSV's bytes). A refused argument or run raises ValueError with the
/// command line's message.
#[pyfunction]
#[pyo3(signature = (argv, files=None))]
fn run_cli(
    py: Python<'_>,
    argv: Vec<String>,
    files: Option<std::collections::BTreeMap<String, Vec<u8>>>,
) -> PyResult<CliOutput> {
    let mut full = vec!["dynfts".to_string()];
    full.extend(argv);
    let parsed = cli::Cli::try_parse_from(&full).map_err(|e| {
        PyValueError::new_err(
            e.render()
                .to_string()
                .trim_start_matches("error: ")
                .trim()
                .to_string(),
        )
    })?;
    let files = files
        .unwrap_or_default()
        .into_iter()
        .map(|(k, v)| (std::path::PathBuf::from(k), v))
        .collect();
    // The reports and records are collected in this thread's buffers
    // (dynfts::cli::console): no file descriptor is redirected and no file is written.
    let (result, out, err, written) =
        py.allow_threads(|| dynfts::cli::console::captured(files, || cli::run(parsed)));
    result.map_err(|e| PyValueError::new_err(e.to_string()))?;
    let written = written
        .into_iter()
        .map(|(k, v)| (k.display().to_string(), v))
        .collect();
    Ok((out, err, written))
}

/// One flag: (long name, help, default, takes a value, several values or repeatable).
type Flag = (String, String, Option<String>, bool, bool);

/// The flags of subcommand `name`.
#[pyfunction]
fn flags(name: &str) -> PyResult<Vec<Flag>> {
    let command = cli::Cli::command();
    let sub = command
        .get_subcommands()
        .find(|s| s.get_name() == name)
        .ok_or_else(|| PyValueError::new_err(format!("no subcommand {name:?}")))?;
    Ok(sub
        .get_arguments()
        .filter_map(|a| {
            let long = a.get_long()?.to_string();
            // The hidden flags (the design search in pieces) are the command line's own.
            if long == "help" || a.is_hide_set() {
                return None;
            }
            let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
            let default = a
                .get_default_values()
                .first()
                .map(|v| v.to_string_lossy().into_owned());
            let takes_value = a.get_action().takes_values();
            let several = matches!(a.get_action(), clap::ArgAction::Append)
                || a.get_num_args().is_some_and(|n| n.max_values() > 1);
            Some((long, help, default, takes_value, several))
        })
        .collect())
}

/// The streaming estimator the FMU runs, one sample of every gauge at a time, for any
/// gauges and loads.
///
/// `Stream(beam="steel", gauge_position=None, strain_per_curvature=None, loads=None,
/// modes=3, estimator="seed", alpha=0.5, noise_std=None, force_rate_std=1500.0,
/// moment_rate_std=10.0, lag=1)`: `beam` a preset ("steel" or "unit"); `gauge_position`
/// h \[m\], one or a list of 1 to 4 (default: the preset's); `strain_per_curvature` c \[m\],
/// one for all or one per gauge; `loads` "force" and/or "moment" (default the force);
/// `modes` N; `estimator` "seed" (eq. (12) at `alpha`, or at the automatic alpha with
/// `alpha="auto"`, chosen every 512 samples from the last 4096, with `noise_std` the gauges'
/// noise if given, one for all) or "kalman" (needs `noise_std`
/// \[strain\], one for all or one per gauge, the loads' rates `force_rate_std` [N/s] and
/// `moment_rate_std` [N m/s], `lag` \[samples\]). One gauge with the force runs the
/// paper's kernels, and `step` takes and returns numbers; otherwise it takes every gauge's
/// strain and returns every load.
#[pyclass(module = "dynfts", subclass)]
struct Stream {
    inner: CoreStream,
    alpha: f64,
    started: bool,
    /// One gauge with the force: numbers in and out.
    single: bool,
    out: Vec<f64>,
}

/// `alpha`: a number, or the word "auto".
#[derive(FromPyObject)]
enum AlphaArg {
    Number(f64),
    Word(String),
}

/// A number or a list of numbers.
fn numbers(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Some(vec![x]));
    }
    v.extract::<Vec<f64>>()
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{name}: expected a number or a list of them")))
}

/// One value per entry: one for all, or exactly `count`.
fn per(name: &str, v: Option<Vec<f64>>, count: usize, default: Option<f64>) -> PyResult<Vec<f64>> {
    match v {
        Some(v) if v.len() == 1 => Ok(vec![v[0]; count]),
        Some(v) if v.len() == count => Ok(v),
        Some(v) => Err(PyValueError::new_err(format!(
            "{name} has {} values; give one, or one per entry ({count})",
            v.len()
        ))),
        None => default
            .map(|d| vec![d; count])
            .ok_or_else(|| PyValueError::new_err(format!("estimator=\"kalman\" needs {name}"))),
    }
}

/// A saved state's "started" flag and its values (little-endian f64).
fn unpack(state: &[u8]) -> PyResult<(bool, impl Iterator<Item = f64> + '_)> {
    if !state.len().is_multiple_of(8) || state.is_empty() {
        return Err(PyValueError::new_err(
            "the state is not a whole number of values",
        ));
    }
    let mut values = state
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
    let started = values.next().expect("non-empty") != 0.0;
    Ok((started, values))
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl Stream {
    #[new]
    #[pyo3(signature = (beam="steel", gauge_position=None, strain_per_curvature=None, loads=None,
        modes=3, estimator="seed", alpha=AlphaArg::Number(0.5), noise_std=None, force_rate_std=1500.0,
        moment_rate_std=10.0, lag=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        beam: &str,
        gauge_position: Option<&Bound<'_, PyAny>>,
        strain_per_curvature: Option<&Bound<'_, PyAny>>,
        loads: Option<&Bound<'_, PyAny>>,
        modes: usize,
        estimator: &str,
        alpha: AlphaArg,
        noise_std: Option<&Bound<'_, PyAny>>,
        force_rate_std: f64,
        moment_rate_std: f64,
        lag: usize,
    ) -> PyResult<Stream> {
        let preset = preset(beam)?;
        let positions = numbers("gauge_position", gauge_position)?
            .unwrap_or_else(|| vec![preset.gauge_position]);
        let p = positions.len();
        let c = per(
            "strain_per_curvature",
            numbers("strain_per_curvature", strain_per_curvature)?,
            p,
            Some(preset.strain_per_curvature),
        )?;
        let names: Vec<String> = match loads.filter(|l| !l.is_none()) {
            None => vec!["force".into()],
            Some(l) => match l.extract::<String>() {
                Ok(text) => text.split(',').map(|s| s.trim().to_string()).collect(),
                Err(_) => l.extract().map_err(|_| {
                    PyValueError::new_err("loads: expected \"force\", \"moment\" or a list of them")
                })?,
            },
        };
        let loads = names
            .iter()
            .map(|l| match l.as_str() {
                "force" => Ok(Load::Force),
                "moment" => Ok(Load::Moment),
                other => Err(PyValueError::new_err(format!(
                    "loads: {other:?} is not \"force\" or \"moment\""
                ))),
            })
            .collect::<PyResult<Vec<_>>>()?;
        let noise = numbers("noise_std", noise_std)?;
        let (alpha, auto) = match alpha {
            AlphaArg::Number(a) => (a, false),
            AlphaArg::Word(w) if w == "auto" => (0.5, true),
            AlphaArg::Word(w) => {
                return Err(PyValueError::new_err(format!(
                    "alpha = {w:?}: expected a number (>= 0) or \"auto\""
                )));
            }
        };
        if !matches!(estimator, "seed" | "kalman") {
            return Err(PyValueError::new_err(format!(
                "estimator = {estimator:?}: \"seed\" (eq. (12)) or \"kalman\""
            )));
        }
        let gauges: Vec<Gauge> = positions
            .iter()
            .zip(&c)
            .map(|(h, c)| Gauge {
                position: *h,
                strain_per_curvature: *c,
            })
            .collect();
        let model = MultiModel::new(&preset.beam, &gauges, &loads, modes, &Damping::Structural)
            .map_err(value_error)?;
        let method = if estimator == "kalman" {
            StreamMethod::Kalman(MultiSettings {
                noise_std: per("noise_std", noise, p, None)?,
                rate_std: loads
                    .iter()
                    .map(|l| match l {
                        Load::Force => force_rate_std,
                        Load::Moment => moment_rate_std,
                    })
                    .collect(),
                lag,
                hold: Hold::First,
            })
        } else if auto {
            let noise_std = match noise.as_deref() {
                None => 0.0,
                Some([sigma]) => *sigma,
                Some(v) => {
                    return Err(PyValueError::new_err(format!(
                        "noise_std has {} values; alpha=\"auto\" takes one for all gauges",
                        v.len()
                    )));
                }
            };
            StreamMethod::SeedAuto { noise_std }
        } else {
            StreamMethod::Seed
        };
        let single = p == 1 && loads == [Load::Force];
        let inner = CoreStream::new(model, method, alpha).map_err(value_error)?;
        Ok(Stream {
            out: vec![0.0; loads.len()],
            inner,
            alpha,
            started: false,
            single,
        })
    }

    /// Takes one sample of every gauge \[1\] (a number for one gauge), `dt` \[s\] after the
    /// previous ones (ignored for the first); returns the loads [N, N m] (the force alone,
    /// a number, for one gauge with the force; for the Kalman filter, `lag` samples back).
    fn step(&mut self, py: Python<'_>, strain: &Bound<'_, PyAny>, dt: f64) -> PyResult<PyObject> {
        let strains: Vec<f64> = match strain.extract::<f64>() {
            Ok(y) => vec![y],
            Err(_) => strain.extract().map_err(|_| {
                PyValueError::new_err("strain: expected a number, or one per gauge")
            })?,
        };
        if strains.len() != self.inner.gauges() {
            return Err(PyValueError::new_err(format!(
                "{} strains for {} gauges",
                strains.len(),
                self.inner.gauges()
            )));
        }
        if !self.started {
            if let Some((i, y)) = strains.iter().enumerate().find(|(_, y)| !y.is_finite()) {
                let name = if self.single {
                    "strain".to_string()
                } else {
                    format!("strains[{i}]")
                };
                return Err(PyValueError::new_err(format!(
                    "{name} = {y} is not finite: the first sample starts the stream (its \
                     static state), so it must be a measured value; skip the bad sample"
                )));
            }
            self.started = true;
            self.inner.start(&strains, &mut self.out);
        } else {
            self.inner
                .step(&strains, dt, self.alpha, &mut self.out)
                .map_err(value_error)?;
        }
        Ok(if self.single {
            self.out[0].into_pyobject(py)?.into_any().unbind()
        } else {
            self.out.clone().into_pyobject(py)?.into_any().unbind()
        })
    }

    /// The alpha eq. (12) runs at for the next sample [1]: `alpha`, or with `alpha="auto"`
    /// the automatic choice (0.5 until it first runs, after 1024 samples); 0 for the
    /// Kalman filter.
    #[getter]
    fn alpha_active(&self) -> f64 {
        self.inner.alpha_active(self.alpha)
    }

    /// Samples between a strain sample and the loads that answer it: `lag` for the Kalman
    /// filter, 0 for eq. (12).
    #[getter]
    fn delay(&self) -> usize {
        self.inner.delay()
    }

    /// Each load's standard deviation [N, N m] from the Kalman filter's steady state
    /// (a number for one gauge with the force), None before the first step and for
    /// eq. (12), which gives none.
    #[getter]
    fn load_std(&self, py: Python<'_>) -> PyResult<PyObject> {
        let std: Option<Vec<f64>> = (0..self.inner.loads())
            .map(|l| self.inner.load_std(l))
            .collect();
        Ok(match std {
            None => py.None(),
            Some(v) if self.single => v[0].into_pyobject(py)?.into_any().unbind(),
            Some(v) => v.into_pyobject(py)?.into_any().unbind(),
        })
    }

    /// The state as bytes (little-endian f64 values), for `restore`.
    fn save(&self) -> Vec<u8> {
        let mut out = (self.started as u8 as f64).to_le_bytes().to_vec();
        self.inner
            .save(&mut |v: f64| out.extend_from_slice(&v.to_le_bytes()));
        out
    }

    /// Continues from `save()`'s bytes (of a stream with the same parameters).
    fn restore(&mut self, state: Vec<u8>) -> PyResult<()> {
        let (started, mut values) = unpack(&state)?;
        let inner = self
            .inner
            .restored(&mut || {
                values
                    .next()
                    .ok_or_else(|| "the state is truncated".to_string())
            })
            .map_err(value_error)?;
        if values.next().is_some() {
            return Err(PyValueError::new_err("the state has trailing values"));
        }
        self.inner = inner;
        self.started = started;
        Ok(())
    }
}

fn preset(beam: &str) -> PyResult<dynfts::beam::Preset> {
    match beam {
        "steel" => Ok(dynfts::beam::steel()),
        "unit" => Ok(dynfts::beam::unit()),
        other => Err(PyValueError::new_err(format!(
            "beam = {other:?}: \"steel\" or \"unit\""
        ))),
    }
}

#[pymodule]
fn _dynfts(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_cli, m)?)?;
    m.add_function(wrap_pyfunction!(tasks::invert, m)?)?;
    m.add_function(wrap_pyfunction!(tasks::design, m)?)?;
    m.add_function(wrap_pyfunction!(tasks::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(tasks::compare, m)?)?;
    m.add_function(wrap_pyfunction!(tasks::identify, m)?)?;
    m.add_function(wrap_pyfunction!(flags, m)?)?;
    m.add_class::<Stream>()?;
    Ok(())
}
