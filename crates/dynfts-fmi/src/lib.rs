//! FMI 2.0 Co-Simulation, both sides. [`types`] (the C types and status codes) and
//! [`variable`] (the variable model) are shared by [`export`], the generic glue that
//! makes a [`export::Model`] an FMU, and by the master in the logger (`logger::import`),
//! which loads FMUs. Nothing here knows the physics.
#![warn(missing_docs)]

pub mod export;
pub mod fmi3;
pub mod types;
pub mod variable;
