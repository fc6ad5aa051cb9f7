//! Soak: 10^8 steps of the N = 3 inverter (steel beam, 2 kHz) through the per-step path
//! the FMU uses. A zero input must give exactly zero; a periodic input must give a periodic
//! output with no drift beyond round-off between the start and the end of the run.
//!
//! Run: `cargo run --release --example soak [STEPS]` (or `bash scripts/soak`)

use dynfts::beam;
use dynfts::estimate::theta::Inverter;
use dynfts::model::ModalModel;

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000_000);
    let p = beam::steel();
    let m = ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    let tau = p.sample_period;
    let t = std::time::Instant::now();

    let mut zero = Inverter::new(&m, tau, 0.5).unwrap();
    zero.start(0.0);
    let mut worst_zero = 0.0f64;
    for _ in 0..steps {
        worst_zero = worst_zero.max(zero.step(0.0).force.abs());
    }
    println!("zero input, {steps} steps: max |force| = {worst_zero:e} N (exactly 0 expected)");

    // Period of 200 samples (10 Hz at 2 kHz), indexed by j mod 200 so the input repeats exactly.
    let period = 200u64;
    let wave: Vec<f64> = (0..period)
        .map(|j| 1e-4 * (2.0 * std::f64::consts::PI * j as f64 / period as f64).sin())
        .collect();
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    inv.start(wave[0]);
    let settle = 200_000u64;
    let mut early = vec![0.0; period as usize];
    let mut last = vec![0.0; period as usize];
    let mut worst_period = 0.0f64;
    let mut peak = 0.0f64;
    for j in 1..steps {
        let k = (j % period) as usize;
        let u = inv.step(wave[k]).force;
        if j >= settle && j < settle + period {
            early[k] = u;
        }
        if j >= settle + period {
            worst_period = worst_period.max((u - last[k]).abs());
        }
        if j >= settle {
            peak = peak.max(u.abs());
            last[k] = u;
        }
        assert!(u.is_finite(), "non-finite estimate at step {j}");
    }
    let drift = early
        .iter()
        .zip(&last)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    println!(
        "periodic input, {steps} steps: peak {peak:.6e} N, max |u(j) - u(j - P)| = {:.2e} of the peak, \
         drift from the first to the last period {:.2e} of the peak",
        worst_period / peak,
        drift / peak
    );
    println!("wall time {:.1} s", t.elapsed().as_secs_f64());
    assert_eq!(worst_zero, 0.0);
    assert!(
        worst_period / peak < 1e-9 && drift / peak < 1e-9,
        "drift beyond round-off"
    );
}
