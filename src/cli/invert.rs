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
    /// Output CSV `time,force,force_quasi_static`; row j is the estimate for sample j.
    #[arg(long)]
    pub output: std::path::PathBuf,
    /// Invert even when h is not minimum phase for N (the estimate may diverge).
    #[arg(long)]
    pub allow_unstable: bool,
    /// The sampling rate [Hz], overriding the timestamps (jittered, coarse or in another
    /// unit): sample j is at the first time plus j / rate.
    #[arg(long)]
    pub sample_rate: Option<f64>,
}

pub fn run(a: &InvertArgs) -> Result<()> {
    super::check_outputs(
        Some(&a.model),
        &[("--output", Some(&a.output))],
        &[("--input", &a.input)],
    )?;
    let s = a.model.resolve(MAX_INVERTER_MODES)?;
    let name = a.input.display().to_string();
    let (time, strain, tau) =
        super::read_strain_columns(&a.input, &[], s.gauges.len(), a.sample_rate)?;
    if let Some(w) = crate::io::record::time_unit_warning(tau) {
        errln!("warning: {name}: {w}");
    }
    let columns: Vec<&[f64]> = strain.iter().map(|c| c.as_slice()).collect();
    let inverted = crate::app::invert::invert(&s, &time, tau, &columns, a.allow_unstable)?;
    let mut header: Vec<String> = vec!["time".into()];
    header.extend(inverted.loads.iter().map(|l| l.to_string()));
    header.extend(inverted.loads.iter().map(|l| format!("{l}_quasi_static")));
    let mut out: Vec<&[f64]> = vec![&time];
    out.extend(inverted.estimate.iter().map(|v| v.as_slice()));
    out.extend(inverted.quasi_static.iter().map(|v| v.as_slice()));
    let header: Vec<&str> = header.iter().map(|h| h.as_str()).collect();
    super::console::write_table(&a.output, &header, &out)?;
    errln!("inverted {} into {}", inverted.summary, a.output.display());
    if let Some(line) = &inverted.detail {
        errln!("{line}");
    }
    Ok(())
}
