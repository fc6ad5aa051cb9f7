//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// Gauss-Legendre nodes and weights on [-1, 1], by Newton's method on P_n.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (1..=n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Composite Gauss-Legendre integral of f over [a, b].
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let gl = gauss_legendre(10);
    let w = (b - a) / panels as f64;
    let mut s = 0.0;
    for p in 0..panels {
        let c = a + (p as f64 + 0.5) * w;
        for (x, wt) in &gl {
            s += wt * f(c + 0.5 * w * x);
        }
    }
    0.5 * w * s
}

/// Relative difference |a - b| / max(|a|, |b|, tiny).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// FMI callbacks with no logger and no memory functions (both allowed to be NULL).
pub fn null_callbacks() -> dynfts::fmi::types::CallbackFunctions {
    dynfts::fmi::types::CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// The seed's hammer rig on the steel beam with its defaults (12 true modes, 2 kHz,
/// 12-bit force and strain, half-LSB gauge noise).
pub fn steel_hammer_rig() -> dynfts::rig::RigRecord {
    let s = dynfts::beam::steel();
    dynfts::rig::Rig::defaults(dynfts::rig::Scenario::Hammer)
        .record(
            dynfts::rig::Scenario::Hammer,
            &s.beam,
            s.gauge_position,
            s.strain_per_curvature,
        )
        .expect("the default rig records")
}

/// What the seed measured directly on the steel beam (L, m, h), with N modes to fit.
pub fn steel_known(modes: usize) -> dynfts::identification::Known {
    let s = dynfts::beam::steel();
    dynfts::identification::Known {
        length: s.beam.length,
        mass_per_length: s.beam.mass_per_length,
        gauge_position: s.gauge_position,
        modes,
    }
}

/// A scenario on the unit beam (4-mode plant, gauge at 0.5) with 12-bit strain, sampled
/// at dt [s]: the automatic alpha's and the Kalman filter's test case.
pub fn unit_12_bit(scenario: dynfts::rig::Scenario, dt: f64) -> dynfts::rig::RigRecord {
    let u = dynfts::beam::unit();
    dynfts::rig::Rig {
        dt,
        adc_bits: Some(12),
        ..dynfts::rig::Rig::defaults(scenario)
    }
    .record(scenario, &u.beam, 0.5, 1.0)
    .expect("the unit rig records")
}

/// `||est - truth|| / ||truth||` [1].
pub fn rel_rms(est: &[f64], truth: &[f64]) -> f64 {
    let e: f64 = est.iter().zip(truth).map(|(a, b)| (a - b) * (a - b)).sum();
    let r: f64 = truth.iter().map(|b| b * b).sum();
    (e / r).sqrt()
}

/// Runs the `dynfts` binary; panics with its stderr unless it succeeds; returns stdout.
pub fn dynfts_ok(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A CSV of numbers, column by column, by header name.
pub fn read_csv_columns(path: &std::path::Path) -> std::collections::BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); names.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v.parse::<f64>().unwrap());
        }
    }
    names.into_iter().zip(cols).collect()
}

/// Standard normal draws (xorshift64* and Box-Muller), independent of dynfts's generator.
pub struct Normal(pub u64);

impl Normal {
    /// A uniform draw in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal draw.
    pub fn draw(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Writes a CSV: `header`, then one row per sample of `columns` (shortest round-trip
/// decimals).
pub fn write_columns(path: &std::path::Path, header: &str, columns: &[&[f64]]) {
    let mut text = format!("{header}\n");
    for j in 0..columns[0].len() {
        let row: Vec<String> = columns.iter().map(|c| format!("{:?}", c[j])).collect();
        text.push_str(&row.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}
