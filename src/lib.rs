//! dynfts: dynamic force sensing on a cantilever beam.
//!
//! This crate is the front door: it re-exports the workspace's crates under one name.
//! - the physics core, `dynfts-core` (`beam`, `model`, `design`, `estimate`,
//!   `identification`, `rig`), the paper "Dynamic Force/Torque Sensors: Theory and
//!   Experiments" with its errata;
//! - the FMI 2.0 glue, `dynfts-fmi` (`fmi`), and the two FMU models on it, `dynfts-fmu`
//!   (`fmu`: the DynamicForceSensor, `beam_fmu`: the CantileverBeam plant);
//! - the files, `dynfts-io` (`io`), and the MCAP logger, `dynfts-logger` (`logger`), which
//!   loads FMUs (and systems of them) through their C ABI only.
//!
//! A whole record at once, with eq. (12) (the batch path):
//!
//! ```
//! use dynfts::estimate::theta::Inverter;
//! use dynfts::model::ModalModel;
//! use dynfts::model::sampled::{Hold, Plant};
//!
//! let p = dynfts::beam::steel();
//! let model = ModalModel::new(&p.beam, p.gauge_position, p.strain_per_curvature, 3)?;
//! let tau = 0.0005; // [s]
//! // A 1 N step at the tip, through the same 3-mode plant, then back to force.
//! let force = vec![1.0; 2000];
//! let strain = Plant::new(&model, tau, Hold::First)?.simulate(&force);
//! let estimate = Inverter::new(&model, tau, 0.5)?.invert(&strain);
//! assert!((estimate[1999] - 1.0).abs() < 1e-6);
//! # Ok::<(), dynfts::Error>(())
//! ```
//!
//! One sample at a time, as the FMU runs it, with a save and restore in between:
//!
//! ```
//! use dynfts::estimate::stream::{Stream, StreamMethod};
//! use dynfts::model::ModalModel;
//! use dynfts::model::multi::MultiModel;
//! use dynfts::model::sampled::{Hold, Plant};
//!
//! let p = dynfts::beam::steel();
//! let model = ModalModel::new(&p.beam, p.gauge_position, p.strain_per_curvature, 3)?;
//! let tau = 0.0005; // [s], learnt by the stream from the sample times
//! let strain = Plant::new(&model, tau, Hold::First)?.simulate(&vec![2.0; 2000]);
//! // Any gauges and loads; one gauge with the force runs the paper's kernels.
//! let mut stream = Stream::new(MultiModel::from_channel(&model), StreamMethod::Seed, 0.5)?;
//! let mut force = [0.0];
//! stream.start(&strain[..1], &mut force);
//! let mut saved = Vec::new();
//! for y in &strain[1..] {
//!     stream.step(&[*y], tau, 0.5, &mut force).expect("a finite estimate");
//!     assert!((force[0] - 2.0).abs() < 1e-9); // the 2 N step, sample by sample
//! }
//! stream.save(&mut |v| saved.push(v));
//! let mut values = saved.into_iter();
//! let again = stream
//!     .restored(&mut || values.next().ok_or_else(|| "truncated".to_string()))
//!     .expect("restores");
//! assert_eq!(again.alpha_active(0.5), 0.5);
//! # Ok::<(), dynfts::Error>(())
//! ```
#![warn(missing_docs)]

pub mod app;

/// The `dynfts` command line: its flags (clap) and subcommands; `main.rs` runs it, and the
/// Python package calls it for the subcommands it does not call the library for.
// clap prints these doc comments as help text, so a unit stays `[m]`, not Markdown's `\[m\]`.
#[allow(rustdoc::broken_intra_doc_links)]
pub mod cli;

pub use dynfts_core::{
    Error, Result, beam, design, error, estimate, identification, model, precision, rig, spectrum,
    validate,
};
pub use dynfts_fmi as fmi;
pub use dynfts_fmi::{__fmi2_getter, __fmi2_setter, fmi2_functions};
pub use dynfts_fmu::cantilever_beam as beam_fmu;
pub use dynfts_fmu::force_sensor as fmu;
pub use dynfts_io as io;
pub use dynfts_logger as logger;
