//! The streaming estimator for any gauges and loads: one sample of every gauge in, the
//! loads out, with the sampling period learnt from the sample times. It is what the FMU
//! and Python's `Stream` run. One gauge with the force runs the paper's kernels (the
//! private `scalar` back end: eq. (12) at a given or the automatic alpha, or the
//! augmented Kalman filter); several gauges or the moment run their multivariable forms
//! (`general`). The back end is chosen once, where the stream is built; a step allocates
//! nothing unless its estimator is rebuilt, and a refused step changes nothing. The whole
//! state saves to and restores from a sequence of f64 values.

mod general;
mod scalar;

use crate::error::{Error, Result};
use crate::estimate::kalman::MultiSettings;
use crate::estimate::theta::alpha;
use crate::model::ModalModel;
use crate::model::multi::MultiModel;
use general::Gauges;
use scalar::{Method, OneGauge};

/// Why a sample could not be taken; the estimator is left as before it.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The Kalman filter cannot be built at this sampling period \[s\].
    Kalman {
        /// The sampling period \[s\].
        tau: f64,
        /// Why.
        error: Error,
    },
    /// The automatic alpha cannot be built at this sampling period.
    AutoAlpha(Error),
    /// Eq. (12)'s kernel cannot be configured at this (tau, alpha).
    Configure(Error),
    /// The estimate of this strain \[strain\] would not be finite.
    NonFinite {
        /// The strain sample.
        strain: f64,
    },
    /// Several gauges: the estimator cannot be built at this sampling period (or alpha).
    Build {
        /// The sampling period \[s\].
        tau: f64,
        /// Why.
        error: Error,
    },
    /// Several gauges: the estimate of these strains would not be finite.
    NonFiniteLoads,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::Kalman { tau, error } => {
                write!(
                    f,
                    "the Kalman filter cannot run at sampling period {tau} s: {error}"
                )
            }
            StepError::AutoAlpha(error) => write!(f, "the automatic alpha: {error}"),
            StepError::Configure(error) => write!(f, "{error}"),
            StepError::NonFinite { strain } => write!(
                f,
                "the estimate of strain = {strain} would not be finite; the stream is left as \
                 before this sample"
            ),
            StepError::Build { tau, error } => {
                write!(
                    f,
                    "the estimator cannot run at sampling period {tau} s: {error}"
                )
            }
            StepError::NonFiniteLoads => write!(
                f,
                "the estimate of these strains would not be finite; the stream is left as \
                 before this sample"
            ),
        }
    }
}

/// The stream (module docs).
#[derive(Clone, Debug)]
pub struct Stream {
    back_end: BackEnd,
}

// One gauge's stream unboxed: its step reads it without a pointer chase.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum BackEnd {
    One(OneGauge),
    Several(Box<Gauges>),
}

/// The estimator a stream runs, for any gauges and loads.
#[derive(Clone, Debug, PartialEq)]
pub enum StreamMethod {
    /// Eq. (12) at the alpha given with each sample.
    Seed,
    /// Eq. (12) at the automatic alpha (`theta::alpha::OnlineAlpha`: for several loads the
    /// least sum of each load's predicted error relative to its power), starting from the
    /// grid point nearest the alpha given with the sample that builds it.
    SeedAuto {
        /// Gauge noise \[strain\]; 0 to estimate it from the data.
        noise_std: f64,
    },
    /// The Kalman filter: each gauge's noise, each load's rate, the lag and the hold. The
    /// truncated modes' static strain is always the filter's feedthrough.
    Kalman(MultiSettings),
}

impl Stream {
    /// A stream on `model`, any gauges and loads, eq. (12) at `alpha` (or the automatic
    /// alpha's start). One gauge with the force runs the paper's kernels
    /// on the model's single channel, bit for bit; the rest run the multivariable forms.
    /// Refused when the gauges cannot tell the loads apart, and when the Kalman settings do
    /// not give one noise per gauge and one rate per load.
    pub fn new(model: MultiModel, method: StreamMethod, alpha: f64) -> Result<Stream> {
        let (p, m) = (model.outputs(), model.inputs());
        if let Some(channel) = model.single_channel() {
            let one = match method {
                StreamMethod::Seed => Method::Seed,
                StreamMethod::SeedAuto { noise_std } => Method::SeedAuto { noise_std },
                StreamMethod::Kalman(k) => {
                    k.check_sizes(p, m)?;
                    Method::Kalman(k.one_gauge())
                }
            };
            return Stream::one(channel, one, alpha);
        }
        Stream::multivariable(model, method)
    }

    /// [`Stream::new`] on the multivariable forms whatever the gauges and loads: at
    /// p = m = 1 the reference that the one-gauge kernels are checked against (they agree
    /// to round-off, not to the bit).
    pub fn multivariable(model: MultiModel, method: StreamMethod) -> Result<Stream> {
        if let StreamMethod::Kalman(k) = &method {
            k.check_sizes(model.outputs(), model.inputs())?;
        }
        Stream::several(model, method)
    }

    /// One gauge with the force: `model` at `alpha` (eq. (12)'s, or the automatic
    /// alpha's start).
    fn one(model: ModalModel, method: Method, alpha: f64) -> Result<Stream> {
        Ok(Stream {
            back_end: BackEnd::One(OneGauge::new(model, method, alpha)?),
        })
    }

    /// The multivariable back end (refused when the gauges cannot tell the loads apart).
    fn several(model: MultiModel, method: StreamMethod) -> Result<Stream> {
        Ok(Stream {
            back_end: BackEnd::Several(Box::new(Gauges::new(model, method)?)),
        })
    }

    /// Gauges p: the strains each sample holds.
    pub fn gauges(&self) -> usize {
        match &self.back_end {
            BackEnd::One(_) => 1,
            BackEnd::Several(s) => s.model().outputs(),
        }
    }

    /// Loads m: the estimates each sample gives (force, then moment).
    pub fn loads(&self) -> usize {
        match &self.back_end {
            BackEnd::One(_) => 1,
            BackEnd::Several(s) => s.model().inputs(),
        }
    }

    /// Modes N.
    pub fn modes(&self) -> usize {
        match &self.back_end {
            BackEnd::One(s) => s.model().modes(),
            BackEnd::Several(s) => s.model().modes(),
        }
    }

    /// Samples between a strain and the loads that answer it.
    pub fn delay(&self) -> usize {
        match &self.back_end {
            BackEnd::One(s) => s.method().delay_samples(),
            BackEnd::Several(s) => s.delay(),
        }
    }

    /// Takes the first samples (again), `y0` \[1\] one per gauge: the static equilibrium;
    /// writes the loads [N, N m] into `loads`. Here and below, `loads` holds at least m
    /// values, and the first m are written.
    pub fn start(&mut self, y0: &[f64], loads: &mut [f64]) {
        match &mut self.back_end {
            BackEnd::One(s) => loads[0] = s.start(y0[0]).force,
            BackEnd::Several(s) => {
                let m = s.model().inputs();
                s.start(y0, &mut loads[..m])
            }
        }
    }

    /// The quasi-static loads [N, N m] of strains `y` into `loads`.
    #[inline]
    pub fn quasi_static(&self, y: &[f64], loads: &mut [f64]) {
        match &self.back_end {
            BackEnd::One(s) => loads[0] = s.quasi_static(y[0]),
            BackEnd::Several(s) => {
                let m = s.model().inputs();
                s.quasi_static(y, &mut loads[..m])
            }
        }
    }

    /// Takes strains `y` \[1\] sampled tau \[s\] after the previous ones, at eq. (12)'s
    /// `alpha`; writes the loads into `loads`. On error nothing changed.
    #[inline]
    pub fn step(
        &mut self,
        y: &[f64],
        tau: f64,
        alpha: f64,
        loads: &mut [f64],
    ) -> std::result::Result<(), StepError> {
        match &mut self.back_end {
            BackEnd::One(s) => {
                loads[0] = s.step(y[0], tau, alpha)?.force;
                Ok(())
            }
            BackEnd::Several(s) => {
                let m = s.model().inputs();
                s.step(y, tau, alpha, &mut loads[..m])
            }
        }
    }

    /// [`Stream::step`] (or [`Stream::start`] when `first`), then the quasi-static loads of
    /// the same strains into `quasi_static`: a master's step in one call.
    #[inline]
    pub fn step_with_quasi_static(
        &mut self,
        first: bool,
        y: &[f64],
        tau: f64,
        alpha: f64,
        loads: &mut [f64],
        quasi_static: &mut [f64],
    ) -> std::result::Result<(), StepError> {
        match &mut self.back_end {
            BackEnd::One(s) => {
                loads[0] = if first {
                    s.start(y[0]).force
                } else {
                    s.step(y[0], tau, alpha)?.force
                };
                quasi_static[0] = s.quasi_static(y[0]);
            }
            BackEnd::Several(s) => {
                let m = s.model().inputs();
                if first {
                    s.start(y, &mut loads[..m]);
                } else {
                    s.step(y, tau, alpha, &mut loads[..m])?;
                }
                s.quasi_static(y, &mut quasi_static[..m]);
            }
        }
        Ok(())
    }

    /// Load l's standard deviation [N or N m] where the estimator gives one (the Kalman
    /// filter, once built at the first step), else None.
    pub fn load_std(&self, l: usize) -> Option<f64> {
        match &self.back_end {
            BackEnd::One(s) => s.force_std().filter(|_| l == 0),
            BackEnd::Several(s) => s.load_std().and_then(|v| v.get(l).copied()),
        }
    }

    /// Modal coordinate q_k (`velocity`: its rate) of the running estimator, k 0-based;
    /// 0 beyond N.
    pub fn modal_coordinate(&self, k: usize, velocity: bool) -> f64 {
        match &self.back_end {
            BackEnd::One(s) => s.modal_coordinate(k, velocity),
            BackEnd::Several(s) => s.modal_coordinate(k, velocity),
        }
    }

    /// The alpha eq. (12) runs at with `alpha` given for the next sample (the automatic
    /// choice where it runs), 0 for the Kalman filter.
    pub fn alpha_active(&self, alpha: f64) -> f64 {
        match &self.back_end {
            BackEnd::One(s) => s.alpha_active(alpha),
            BackEnd::Several(s) => s.alpha_active(alpha),
        }
    }

    /// Writes the state as f64 values (the back end's own layout, so that one gauge's
    /// saved states are those of every earlier release).
    pub fn save(&self, put: &mut impl FnMut(f64)) {
        match &self.back_end {
            BackEnd::One(s) => s.save(put),
            BackEnd::Several(s) => s.save(put),
        }
    }

    /// A stream with this one's model and estimator, in the state [`Stream::save`] wrote
    /// (taken from `get`); errors say what does not fit.
    pub fn restored(
        &self,
        get: &mut impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<Stream, String> {
        let back_end = match &self.back_end {
            BackEnd::One(s) => BackEnd::One(OneGauge::restore(s.model().clone(), s.method(), get)?),
            BackEnd::Several(s) => BackEnd::Several(Box::new(Gauges::restore(
                s.model().clone(),
                s.method().clone(),
                get,
            )?)),
        };
        Ok(Stream { back_end })
    }
}

/// The point of the automatic alpha's grid nearest `alpha` (in ratio).
pub(super) fn nearest_on_grid(alpha: f64) -> usize {
    (0..alpha::ONLINE_GRID)
        .min_by(|a, b| {
            (alpha::online_alpha(*a) / alpha)
                .ln()
                .abs()
                .total_cmp(&(alpha::online_alpha(*b) / alpha).ln().abs())
        })
        .unwrap_or(0)
}
