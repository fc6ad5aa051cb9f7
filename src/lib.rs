//! dynfts: dynamic force sensing on a cantilever beam.
//!
//! The physics core (`beam`, `model`, `design`, `inverter`, `simulation`) implements
//! the paper "Dynamic Force/Torque Sensors: Theory and Experiments" with its errata.

pub mod beam;
pub mod dd;
pub mod design;
pub mod error;
pub mod estimators;
pub mod fmi;
pub mod identification;
pub mod inverter;
pub mod kalman;
pub mod mf;
pub mod model;
pub mod plot;
pub mod record;
pub mod regularisation;
pub mod sensor_fmu;
pub mod simulation;
pub mod spectrum;

pub use error::{Error, Result};
