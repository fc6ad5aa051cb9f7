//! `dynfts invert`: offline inversion of a recorded strain signal.

use super::ModelArgs;
use super::simulate::inverse_model;
use crate::error::{Error, Result};
use crate::estimate::theta::{MAX_INVERTER_MODES, quasi_static_force};
use crate::io::record::{read_strain_csv_at, write_atomically, write_csv};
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
    if s.gauges.len() > 1 || s.loads != [crate::model::multi::Load::Force] {
        return super::multi::invert(&a.input, &a.output, a.sample_rate, &s);
    }
    let model = inverse_model(&s, a.allow_unstable)?;
    let name = a.input.display().to_string();
    let file = std::fs::File::open(&a.input).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    let rec = read_strain_csv_at(&name, std::io::BufReader::new(file), a.sample_rate)?;
    if let Some(w) = crate::io::record::time_unit_warning(rec.tau) {
        eprintln!("warning: {name}: {w}");
    }
    let estimated = s.run_estimator(&model, rec.tau, &rec.strain)?;
    let force = &estimated.force;
    if let Some(j) = force.iter().position(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "the estimate became non-finite at sample {j} (t = {} s): the inverse diverged",
            rec.time[j]
        )));
    }
    let quasi: Vec<f64> = rec
        .strain
        .iter()
        .map(|y| quasi_static_force(&model, *y))
        .collect();
    write_atomically(&a.output, |w| {
        write_csv(
            w,
            &["time", "force", "force_quasi_static"],
            &[&rec.time, force, &quasi],
        )
    })?;
    eprintln!(
        "inverted {} samples at tau = {} s with N = {}, {} into {}",
        rec.strain.len(),
        rec.tau,
        s.modes,
        estimated.estimator.label(),
        a.output.display()
    );
    if let Some(line) = super::describe_estimated(&estimated) {
        eprintln!("{line}");
    }
    Ok(())
}
