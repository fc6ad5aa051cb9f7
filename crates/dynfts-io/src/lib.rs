//! Files in and out: CSV records, the `--params` file, SVG plots, and the check that an
//! output is not an input.
#![warn(missing_docs)]

pub mod calibration;
pub mod excerpt;
pub mod gaps;
pub mod output;
pub mod params;
pub mod paths;
pub mod plot;
pub mod record;
pub mod units;
