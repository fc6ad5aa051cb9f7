//! dynfts's physics core: the paper "Dynamic Force/Torque Sensors: Theory and Experiments"
//! with its errata. The cantilever (`beam`), its truncated modal model (`model`), the gauge
//! placement (`design`), the inverters of eq. (12) and the Kalman filter (`estimate`),
//! commissioning from a hammer record (`identification`) and the rigs (`rig`).
//!
//! It knows nothing of FMI, MCAP or files: the FMUs, the logger and the front ends build on
//! it, never the other way.
#![warn(missing_docs)]

pub mod beam;
pub mod design;
pub mod error;
pub mod estimate;
pub mod identification;
pub mod model;
pub mod precision;
pub mod rig;
pub mod spectrum;
pub mod validate;

pub use error::{Error, Result};
