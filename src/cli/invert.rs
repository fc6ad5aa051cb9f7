//! `dynfts invert`: offline inversion of a recorded strain signal.

use super::ModelArgs;
use crate::error::Result;
use crate::estimate::theta::MAX_INVERTER_MODES;
use clap::Args;

#[derive(Args, Debug)]
pub struct InvertArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Input CSV with the header `time,strain` and uniform time steps.
    #[arg(long)]
    pub input: std::path::PathBuf,
    /// Output CSV `time,force,force_quasi_static` (and `force_std` with the Kalman
    /// filter); row j is the estimate for sample j.
    #[arg(long)]
    pub output: std::path::PathBuf,
    /// Invert even when eq. (12) is unstable: the gauges not minimum phase for N (or,
    /// with several, its recursion's spectral radius above 1). The estimate may diverge.
    #[arg(long)]
    pub allow_unstable: bool,
    #[command(flatten)]
    pub record: super::RecordArgs,
    /// The record's first SECONDS are unloaded: each gauge's mean strain over them is
    /// subtracted (an offset would otherwise be read as a load).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub tare: Option<f64>,
}

pub fn run(a: &InvertArgs) -> Result<()> {
    super::check_outputs(
        Some(&a.model),
        &[("--output", Some(&a.output))],
        &[("--input", &a.input)],
    )?;
    let s = a.model.resolve(MAX_INVERTER_MODES)?;
    let name = a.input.display().to_string();
    let (time, strain, tau) = super::read_strain_columns(&a.input, &[], s.gauges.len(), &a.record)?;
    let columns: Vec<&[f64]> = strain.iter().map(|c| c.as_slice()).collect();
    let options = crate::app::invert::Options {
        allow_unstable: a.allow_unstable,
        tare: a.tare,
    };
    let inverted = crate::app::invert::invert(&s, &time, tau, &columns, options)?;
    if let Some(tare) = &inverted.tare {
        errln!("{}", tare.describe());
    }
    for w in &inverted.warnings {
        errln!("warning: {name}: {w}");
    }
    let mut header: Vec<String> = vec!["time".into()];
    header.extend(inverted.loads.iter().map(|l| l.to_string()));
    header.extend(inverted.loads.iter().map(|l| format!("{l}_quasi_static")));
    // The Kalman filter's standard deviations, one column per load.
    header.extend(
        inverted
            .std
            .iter()
            .zip(&inverted.loads)
            .map(|(_, l)| format!("{l}_std")),
    );
    let mut out: Vec<&[f64]> = vec![&time];
    out.extend(inverted.estimate.iter().map(|v| v.as_slice()));
    out.extend(inverted.quasi_static.iter().map(|v| v.as_slice()));
    out.extend(inverted.std.iter().map(|v| v.as_slice()));
    let header: Vec<&str> = header.iter().map(|h| h.as_str()).collect();
    super::console::write_table(&a.output, &header, &out)?;
    errln!("inverted {} into {}", inverted.summary, a.output.display());
    if let Some(line) = &inverted.detail {
        errln!("{line}");
    }
    Ok(())
}
