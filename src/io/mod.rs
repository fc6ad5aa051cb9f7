//! Files in and out: CSV records, the `--params` file, and SVG plots.

pub mod params;
pub mod plot;
pub mod record;
