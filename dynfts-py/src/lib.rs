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
use dynfts::estimate::kalman::KalmanSettings;
use dynfts::estimate::kalman_multi::MultiSettings;
use dynfts::estimate::online::Method;
use dynfts::estimate::online_multi::MultiMethod;
use dynfts::estimate::stream::Stream as CoreStream;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::model::sampled::Hold;
use dynfts::model::{Damping, ModalModel};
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

/// The streaming estimator the FMU runs, one strain sample at a time.
///
/// `Stream(beam="steel", gauge_position=None, strain_per_curvature=None, modes=3,
/// estimator="seed", alpha=0.5, noise_std=None, force_rate_std=1500.0, lag=1)`:
/// `beam` a preset ("steel" or "unit"), `gauge_position` h \[m\] (default: the preset's),
/// `strain_per_curvature` c \[m\], `modes` N, `estimator` "seed" (eq. (12) at `alpha`) or
/// "kalman" (needs `noise_std` \[strain\] and `force_rate_std` [N/s], lag in samples).
#[pyclass(module = "dynfts")]
struct Stream {
    inner: CoreStream,
    alpha: f64,
    started: bool,
}

fn method_of(estimator: &str, noise: Option<f64>, rate: f64, lag: usize) -> PyResult<Method> {
    match estimator {
        "seed" => Ok(Method::Seed),
        "kalman" => Ok(Method::Kalman(KalmanSettings {
            noise_std: noise.ok_or_else(|| {
                PyValueError::new_err("estimator=\"kalman\" needs noise_std [strain] > 0")
            })?,
            force_rate_std: rate,
            lag,
            hold: Hold::First,
            static_correction: true,
        })),
        other => Err(PyValueError::new_err(format!(
            "estimator = {other:?}: \"seed\" (eq. (12)) or \"kalman\""
        ))),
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
    #[pyo3(signature = (beam="steel", gauge_position=None, strain_per_curvature=None, modes=3,
        estimator="seed", alpha=0.5, noise_std=None, force_rate_std=1500.0, lag=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        beam: &str,
        gauge_position: Option<f64>,
        strain_per_curvature: Option<f64>,
        modes: usize,
        estimator: &str,
        alpha: f64,
        noise_std: Option<f64>,
        force_rate_std: f64,
        lag: usize,
    ) -> PyResult<Stream> {
        let preset = preset(beam)?;
        let h = gauge_position.unwrap_or(preset.gauge_position);
        let c = strain_per_curvature.unwrap_or(preset.strain_per_curvature);
        let model = ModalModel::new(&preset.beam, h, c, modes).map_err(value_error)?;
        let method = method_of(estimator, noise_std, force_rate_std, lag)?;
        let inner = CoreStream::one(model, method, alpha).map_err(value_error)?;
        Ok(Stream {
            inner,
            alpha,
            started: false,
        })
    }

    /// Takes one strain sample \[1\], sampled `dt` \[s\] after the previous one (ignored for
    /// the first); returns the force estimate \[N\] (for the Kalman filter, `lag` samples
    /// back).
    fn step(&mut self, strain: f64, dt: f64) -> PyResult<f64> {
        if !self.started {
            if !strain.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "strain = {strain} is not finite: the first sample starts the stream (its \
                     static state), so it must be a measured value; skip the bad sample"
                )));
            }
            self.started = true;
            let mut force = [0.0];
            self.inner.start(&[strain], &mut force);
            return Ok(force[0]);
        }
        let mut force = [0.0];
        self.inner
            .step(&[strain], dt, self.alpha, &mut force)
            .map_err(value_error)?;
        Ok(force[0])
    }

    /// The state as bytes (little-endian f64 values), for `restore`.
    fn save(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&(self.started as u8 as f64).to_le_bytes());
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
        self.inner = inner;
        self.started = started;
        Ok(())
    }
}

/// The FMU's streaming estimator for several gauges and loads, one sample of every gauge at
/// a time.
///
/// `MultiStream(gauge_position, beam="steel", strain_per_curvature=None, loads=("force",),
/// modes=3, estimator="seed", alpha=0.5, noise_std=None, rate_std=None, lag=1)`:
/// `gauge_position` h_i \[m\] (2 to 4 gauges), `strain_per_curvature` c_i \[m\] (one for all or
/// one per gauge; default the preset's), `loads` "force" and/or "moment", `estimator` "seed"
/// (eq. (12) at `alpha`) or "kalman" (`noise_std` \[strain\] per gauge or one for all,
/// `rate_std` [N/s, N m/s] per load, `lag` \[samples\]).
#[pyclass(module = "dynfts")]
struct MultiStream {
    inner: CoreStream,
    alpha: f64,
    started: bool,
    out: Vec<f64>,
}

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

#[pymethods]
impl MultiStream {
    #[new]
    #[pyo3(signature = (gauge_position, beam="steel", strain_per_curvature=None, loads=vec!["force".to_string()],
        modes=3, estimator="seed", alpha=0.5, noise_std=None, rate_std=None, lag=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gauge_position: Vec<f64>,
        beam: &str,
        strain_per_curvature: Option<Vec<f64>>,
        loads: Vec<String>,
        modes: usize,
        estimator: &str,
        alpha: f64,
        noise_std: Option<Vec<f64>>,
        rate_std: Option<Vec<f64>>,
        lag: usize,
    ) -> PyResult<MultiStream> {
        let preset = preset(beam)?;
        let p = gauge_position.len();
        let c = per(
            "strain_per_curvature",
            strain_per_curvature,
            p,
            Some(preset.strain_per_curvature),
        )?;
        let gauges: Vec<Gauge> = gauge_position
            .iter()
            .zip(&c)
            .map(|(h, c)| Gauge {
                position: *h,
                strain_per_curvature: *c,
            })
            .collect();
        let loads = loads
            .iter()
            .map(|l| match l.as_str() {
                "force" => Ok(Load::Force),
                "moment" => Ok(Load::Moment),
                other => Err(PyValueError::new_err(format!(
                    "loads: {other:?} is not \"force\" or \"moment\""
                ))),
            })
            .collect::<PyResult<Vec<_>>>()?;
        let model = MultiModel::new(&preset.beam, &gauges, &loads, modes, &Damping::Structural)
            .map_err(value_error)?;
        let method = match estimator {
            "seed" => MultiMethod::Seed,
            "kalman" => MultiMethod::Kalman(MultiSettings {
                noise_std: per("noise_std", noise_std, p, None)?,
                rate_std: per("rate_std", rate_std, loads.len(), None)?,
                lag,
                hold: Hold::First,
            }),
            other => {
                return Err(PyValueError::new_err(format!(
                    "estimator = {other:?}: \"seed\" (eq. (12)) or \"kalman\""
                )));
            }
        };
        let inner = CoreStream::several(model, method).map_err(value_error)?;
        Ok(MultiStream {
            out: vec![0.0; loads.len()],
            inner,
            alpha,
            started: false,
        })
    }

    /// Takes one sample of every gauge \[1\], `dt` \[s\] after the previous ones; returns the
    /// loads [N, N m] (for the Kalman filter, `lag` samples back).
    fn step(&mut self, strains: Vec<f64>, dt: f64) -> PyResult<Vec<f64>> {
        if strains.len() != self.inner.gauges() {
            return Err(PyValueError::new_err(format!(
                "{} strains for {} gauges",
                strains.len(),
                self.inner.gauges()
            )));
        }
        if !self.started {
            if let Some((i, y)) = strains.iter().enumerate().find(|(_, y)| !y.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "strains[{i}] = {y} is not finite: the first samples start the stream (its \
                     static state), so they must be measured values; skip the bad sample"
                )));
            }
            self.started = true;
            self.inner.start(&strains, &mut self.out);
        } else {
            self.inner
                .step(&strains, dt, self.alpha, &mut self.out)
                .map_err(value_error)?;
        }
        Ok(self.out.clone())
    }

    /// The state as bytes, for `restore`.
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
    m.add_class::<MultiStream>()?;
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
