//! The two FMU models, each the physics core plugged into the generic FMI glue of
//! `dynfts-fmi`: the DynamicForceSensor (`force_sensor`) and the CantileverBeam plant
//! (`cantilever_beam`). The binaries in `fmu_build/` export their entry points.
#![warn(missing_docs)]

pub mod cantilever_beam;
pub mod force_sensor;
