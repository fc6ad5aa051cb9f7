//! `dynfts invert`: offline inversion of a recorded strain signal.

use super::ModelArgs;
use crate::error::{Error, Result};
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::io::record::read_named_columns_at;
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
    let (time, strain, tau) = read_strain_columns(&a.input, s.gauges.len(), a.sample_rate)?;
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

/// The record's time, one strain column per gauge and the sampling period [s]: `strain`
/// for one gauge, else `strain_1..strain_p` or `strain[1]..strain[p]`.
fn read_strain_columns(
    input: &std::path::Path,
    gauges: usize,
    sample_rate: Option<f64>,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let name = input.display().to_string();
    let read = |cols: &[String]| -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
        let file = super::console::open(input)?;
        let names: Vec<&str> = cols.iter().map(|c| c.as_str()).collect();
        read_named_columns_at(&name, file, &names, sample_rate)
    };
    let mut spellings: Vec<Vec<String>> = Vec::new();
    if gauges == 1 {
        spellings.push(vec!["strain".into()]);
    }
    spellings.push((1..=gauges).map(|i| format!("strain_{i}")).collect());
    spellings.push((1..=gauges).map(|i| format!("strain[{i}]")).collect());
    let mut first = None;
    for cols in &spellings {
        match read(cols) {
            Ok(r) => return Ok(r),
            Err(Error::Data { line: 1, .. }) if first.is_some() => {}
            Err(e @ Error::Data { line: 1, .. }) => first = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(first.expect("at least one spelling was tried"))
}
