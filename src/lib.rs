//! dynfts: dynamic force sensing on a cantilever beam.
//!
//! The physics core (`beam`, `model`, `design`, `estimate`, `rig`) implements
//! the paper "Dynamic Force/Torque Sensors: Theory and Experiments" with its errata.

pub mod beam;
pub mod design;
pub mod error;
pub mod estimate;
pub mod fmi;
pub mod fmu;
pub mod identification;
pub mod io;
pub mod logger;
pub mod model;
pub mod precision;
pub mod rig;
pub mod spectrum;
pub mod validate;

pub use error::{Error, Result};
