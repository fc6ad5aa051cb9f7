//! The application layer: what the front ends (the command line, the Python package) ask
//! of the sensor, as typed requests and reports. It prints nothing and reads no flags;
//! each front end turns its own input into these types and the reports into its output.

pub mod compare;
pub mod config;
pub mod design;
pub mod identify;
pub mod invert;
pub mod record;
pub mod simulate;
