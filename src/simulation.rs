//! The forward plant and the paper's test scenarios: exact discretisation of the modal
//! model, the test forces F1, F2 and the hammer, gauge noise, the A/D converter, and the
//! error metrics.

use crate::error::{Bound, Error, Result};
use crate::model::ModalModel;

/// How the sampled force is held between samples by the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Hold {
    /// Piecewise constant (zero-order hold).
    Zero,
    /// Piecewise linear between samples (first-order/triangle hold): exact for
    /// piecewise-linear forces whose kinks fall on samples.
    First,
}

/// exp(M) of a small dense matrix by scaling and squaring with a Taylor series.
fn expm4(m: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let norm = m
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let f = 2f64.powi(-s);
    let a: Vec<Vec<f64>> = m
        .iter()
        .map(|r| r.iter().map(|v| v * f).collect())
        .collect();
    let mul = |x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]| {
        let mut z = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                z[i][j] = (0..4).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    let mut a4 = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            a4[i][j] = a[i][j];
        }
    }
    let mut result = [[0.0; 4]; 4];
    let mut term = [[0.0; 4]; 4];
    for i in 0..4 {
        result[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    // ||a|| <= 1/2: 20 terms reach 0.5^21 / 21! ~ 1e-26.
    for k in 1..=20 {
        term = mul(&term, &a4);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= k as f64;
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        result = mul(&result, &result);
    }
    result
}

/// One mode's exact one-step map on (q, qdot):
/// `x(j+1) = phi x(j) + gamma0 u(j) + gamma1 (u(j+1) - u(j))`, strain `output * q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantMode {
    /// Transition matrix [1, s; 1/s, 1].
    pub phi: [[f64; 2]; 2],
    /// Response to a held force.
    pub gamma0: [f64; 2],
    /// Response to the force's change over the step (first-order hold).
    pub gamma1: [f64; 2],
    /// Strain per unit q.
    pub output: f64,
    static_q: f64,
}

/// The modal plant, discretised exactly: per mode
/// `x(j+1) = Phi x(j) + Gamma0 u(j) + Gamma1 (u(j+1) - u(j)) / tau` from the matrix
/// exponential of the mode augmented with the force and its slope.
#[derive(Clone, Debug)]
pub struct Plant {
    modes: Vec<PlantMode>,
    state: Vec<[f64; 2]>,
    tau: f64,
    hold: Hold,
    u_prev: f64,
}

impl Plant {
    /// The plant of `model` sampled at `tau` [s].
    pub fn new(model: &ModalModel, tau: f64, hold: Hold) -> Result<Plant> {
        Bound::POSITIVE.check("tau", tau, "s")?;
        let modes = (0..model.modes())
            .map(|k| {
                let (w, z, b) = (model.omega[k], model.zeta[k], model.input_gain[k]);
                let m = [
                    [0.0, tau, 0.0, 0.0],
                    [-w * w * tau, -2.0 * z * w * tau, b * tau, 0.0],
                    [0.0, 0.0, 0.0, tau],
                    [0.0, 0.0, 0.0, 0.0],
                ];
                let e = expm4(m);
                PlantMode {
                    phi: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
                    gamma0: [e[0][2], e[1][2]],
                    // The slope state integrates over tau, so e[.][3] already carries
                    // one factor tau: divide it out to take (u(j+1) - u(j)).
                    gamma1: [e[0][3] / tau, e[1][3] / tau],
                    output: model.output_gain[k],
                    static_q: b / (w * w),
                }
            })
            .collect::<Vec<_>>();
        if modes.iter().any(|m| {
            m.phi
                .iter()
                .flatten()
                .chain(&m.gamma0)
                .any(|v| !v.is_finite())
        }) {
            return Err(Error::Numerical(format!(
                "plant discretisation at tau = {tau} s is not finite"
            )));
        }
        let n = modes.len();
        Ok(Plant {
            modes,
            state: vec![[0.0; 2]; n],
            tau,
            hold,
            u_prev: 0.0,
        })
    }

    /// Sampling period [s].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The exact one-step maps of the modes.
    pub fn modes(&self) -> &[PlantMode] {
        &self.modes
    }

    fn output(&self) -> f64 {
        self.modes
            .iter()
            .zip(&self.state)
            .map(|(m, x)| m.output * x[0])
            .sum()
    }

    /// Starts at the static equilibrium under force u0 [N]; returns the strain y(0).
    pub fn start(&mut self, u0: f64) -> f64 {
        for (m, x) in self.modes.iter().zip(self.state.iter_mut()) {
            *x = [m.static_q * u0, 0.0];
        }
        self.u_prev = u0;
        self.output()
    }

    /// Advances one sample to the force u(j+1) [N]; returns the strain y(j+1).
    pub fn step(&mut self, u_next: f64) -> f64 {
        let du = match self.hold {
            Hold::Zero => 0.0,
            Hold::First => u_next - self.u_prev,
        };
        let u = self.u_prev;
        for (m, x) in self.modes.iter().zip(self.state.iter_mut()) {
            let q = m.phi[0][0] * x[0] + m.phi[0][1] * x[1] + m.gamma0[0] * u + m.gamma1[0] * du;
            let v = m.phi[1][0] * x[0] + m.phi[1][1] * x[1] + m.gamma0[1] * u + m.gamma1[1] * du;
            *x = [q, v];
        }
        self.u_prev = u_next;
        self.output()
    }

    /// The frequency response G_d(z) [strain per newton] of the sampled plant at z
    /// (e.g. `exp(i omega tau)`), for the plant's hold.
    pub fn frequency_response(&self, z: nalgebra::Complex<f64>) -> nalgebra::Complex<f64> {
        let mut g = nalgebra::Complex::new(0.0, 0.0);
        for m in &self.modes {
            // Input vector b(z) = Gamma0 + Gamma1 (z - 1) for first-order hold.
            let slope = match self.hold {
                Hold::Zero => nalgebra::Complex::new(0.0, 0.0),
                Hold::First => z - 1.0,
            };
            let b0 = slope * m.gamma1[0] + m.gamma0[0];
            let b1 = slope * m.gamma1[1] + m.gamma0[1];
            // First row of (zI - Phi)^-1 times b, by the 2x2 adjugate.
            let (a, b, c, d) = (z - m.phi[0][0], -m.phi[0][1], -m.phi[1][0], z - m.phi[1][1]);
            let det = a * d - b * c;
            g += (d * b0 - b * b1) / det * m.output;
        }
        g
    }

    /// The strain record for a force record, starting at the static equilibrium.
    pub fn simulate(&mut self, force: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(force.len());
        if let Some((first, rest)) = force.split_first() {
            out.push(self.start(*first));
            out.extend(rest.iter().map(|u| self.step(*u)));
        }
        out
    }
}

/// The strain a plant integrated by the theta scheme of eq. (12) itself produces
/// (`theta = 1/2 + alpha`), from the static equilibrium. Eq. (12) inverts it exactly.
pub fn theta_scheme_strain(model: &ModalModel, tau: f64, alpha: f64, force: &[f64]) -> Vec<f64> {
    use nalgebra::{DMatrix, DVector};
    let theta = 0.5 + alpha;
    let n2 = 2 * model.modes();
    let a = model.a();
    let b = model.b();
    let c = model.c_row();
    let lhs = DMatrix::identity(n2, n2) - &a * (tau * theta);
    let rhs = DMatrix::identity(n2, n2) + &a * (tau * (1.0 - theta));
    let lu = lhs.lu();
    let n = model.modes();
    let mut x = DVector::zeros(n2);
    let mut out = Vec::with_capacity(force.len());
    for (j, u) in force.iter().enumerate() {
        if j == 0 {
            for k in 0..n {
                x[k] = model.input_gain[k] * u / (model.omega[k] * model.omega[k]);
            }
        } else {
            let drive = theta * (u - force[j - 1]) + force[j - 1];
            let r = &rhs * &x + &b * (tau * drive);
            x = lu
                .solve(&r)
                .expect("I - tau theta A is invertible for a damped beam");
        }
        out.push(c.dot(&x));
    }
    out
}

/// The test scenarios of Sections 5 and 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// F1: continuous and piecewise linear, with kinks in its derivative (Fig. 4a).
    F1,
    /// F2: a rectangular pulse, with jumps (Fig. 4b).
    F2,
    /// A hammer impact: a half-sine pulse (Section 6).
    Hammer,
}

impl Scenario {
    /// Every scenario.
    pub const ALL: [Scenario; 3] = [Scenario::F1, Scenario::F2, Scenario::Hammer];

    /// The scenario called `name` (`f1`, `f2`, `hammer`).
    pub fn from_name(name: &str) -> Option<Scenario> {
        Scenario::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Scenario name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::F1 => "f1",
            Scenario::F2 => "f2",
            Scenario::Hammer => "hammer",
        }
    }

    /// The force [N] at time t [s]. Times scale with the beam's first natural period
    /// T1 [s], so each scenario excites any beam alike; `amplitude` [N] is the peak.
    ///
    /// - F1: 0 until 0.25 T1, ramp to 1 at T1, hold to 2 T1, ramp to -0.5 at 2.5 T1,
    ///   back to 0 at 3.5 T1.
    /// - F2: 1 on [0.5 T1, 2.5 T1), else 0.
    /// - Hammer: the seed's experiment, a train of [`HAMMER_IMPACTS`] half-sine impacts
    ///   (see [`hammer_impact`]).
    pub fn force(self, t: f64, t1: f64, amplitude: f64) -> f64 {
        let x = t / t1;
        let shape = match self {
            Scenario::F1 => piecewise_linear(
                x,
                &[(0.25, 0.0), (1.0, 1.0), (2.0, 1.0), (2.5, -0.5), (3.5, 0.0)],
            ),
            Scenario::F2 => {
                if (0.5..2.5).contains(&x) {
                    1.0
                } else {
                    0.0
                }
            }
            Scenario::Hammer => {
                let i = ((x - HAMMER_LEAD) / HAMMER_SPACING).floor();
                if i < 0.0 || i >= HAMMER_IMPACTS as f64 {
                    0.0
                } else {
                    let imp = hammer_impact(i as usize);
                    let local = x - imp.start;
                    if local > 0.0 && local < imp.width {
                        imp.amplitude * (std::f64::consts::PI * local / imp.width).sin()
                    } else {
                        0.0
                    }
                }
            }
        };
        amplitude * shape
    }

    /// Default duration in units of T1.
    pub fn default_periods(self) -> f64 {
        match self {
            Scenario::Hammer => HAMMER_LEAD + HAMMER_SPACING * HAMMER_IMPACTS as f64,
            _ => 4.0,
        }
    }
}

/// Number of impacts in the hammer train.
pub const HAMMER_IMPACTS: usize = 9;
/// Time before the first impact [T1].
pub const HAMMER_LEAD: f64 = 0.5;
/// Time between impact starts [T1] (10 T1 = 0.245 s on the steel beam).
pub const HAMMER_SPACING: f64 = 10.0;
/// Pulse widths [s] on the steel beam: three in each of the bands 0.5-1, 1-2 and 2-5 ms.
const HAMMER_WIDTHS_ON_STEEL: [f64; HAMMER_IMPACTS] = [
    0.0006, 0.0025, 0.0012, 0.0008, 0.0040, 0.0016, 0.0010, 0.0030, 0.0019,
];

/// One impact of the hammer train, in units of T1 and of the scenario's amplitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// Start [T1].
    pub start: f64,
    /// Half-sine width [T1].
    pub width: f64,
    /// Peak [fraction of the amplitude], in [0.4, 1].
    pub amplitude: f64,
}

/// Impact i (0-based) of the hammer train: it starts at `HAMMER_LEAD + i HAMMER_SPACING`
/// T1, with the i-th width of 0.6-4 ms (as measured on the steel beam) and a
/// pseudo-random peak in [0.4, 1] of the amplitude, fixed by i so the train is the same
/// in every run.
pub fn hammer_impact(i: usize) -> Impact {
    let steel_t1 = 2.0 * std::f64::consts::PI / crate::beam::steel().beam.natural_frequency(1);
    let mut g = Gaussian::new(0x4841_4D4D_4552 ^ (i as u64).wrapping_mul(0x9E37_79B9));
    Impact {
        start: HAMMER_LEAD + HAMMER_SPACING * i as f64,
        width: HAMMER_WIDTHS_ON_STEEL[i % HAMMER_IMPACTS] / steel_t1,
        amplitude: 0.4 + 0.6 * g.uniform(),
    }
}

/// Linear interpolation through `(x, y)` knots, constant outside.
fn piecewise_linear(x: f64, knots: &[(f64, f64)]) -> f64 {
    if x <= knots[0].0 {
        return knots[0].1;
    }
    for w in knots.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    knots[knots.len() - 1].1
}

/// A small deterministic Gaussian generator (SplitMix64 and Box-Muller), so that a
/// scenario with noise is reproducible from its seed.
#[derive(Clone, Debug)]
pub struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Gaussian {
        Gaussian {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn standard(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// A bipolar A/D converter: `bits` bits over `[-range, range)`, mid-tread rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adc {
    /// Resolution [bits], 1..=32.
    pub bits: u32,
    /// Full-scale magnitude [same unit as the signal].
    pub range: f64,
}

impl Adc {
    /// One least significant bit.
    pub fn lsb(&self) -> f64 {
        2.0 * self.range / 2f64.powi(self.bits as i32)
    }

    /// Quantises v; returns the code's value and whether it clipped.
    pub fn quantise(&self, v: f64) -> (f64, bool) {
        let lsb = self.lsb();
        let half = 2f64.powi(self.bits as i32 - 1);
        let code = (v / lsb).round();
        let clipped = code < -half || code > half - 1.0;
        (code.clamp(-half, half - 1.0) * lsb, clipped)
    }
}

/// Error metrics of an estimate against the truth.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// `||estimate - truth||_2 / ||truth||_2` [1].
    pub rel_rms: f64,
    /// `max |estimate - truth| / max |truth|` [1].
    pub peak_error: f64,
}

/// Metrics of `estimate` against `truth`, with the estimate delayed by `delay` samples
/// (estimate[j + delay] is compared with truth[j]).
pub fn metrics(truth: &[f64], estimate: &[f64], delay: usize) -> Metrics {
    let n = truth.len().min(estimate.len().saturating_sub(delay));
    let (mut e2, mut t2, mut emax, mut tmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for j in 0..n {
        let e = estimate[j + delay] - truth[j];
        e2 += e * e;
        t2 += truth[j] * truth[j];
        emax = emax.max(e.abs());
        tmax = tmax.max(truth[j].abs());
    }
    Metrics {
        rel_rms: (e2 / t2).sqrt(),
        peak_error: emax / tmax,
    }
}

/// One impact found in a force record, and how an estimate reproduces it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImpactError {
    /// Time of the impact's first sample above the threshold [s].
    pub time: f64,
    /// Samples above the threshold, times tau [s] (about the pulse width).
    pub duration: f64,
    /// Peak of the reference force [N].
    pub peak: f64,
    /// Integral of the reference force over the window [N s].
    pub impulse: f64,
    /// Estimated peak over reference peak [1].
    pub peak_ratio: f64,
    /// Estimated impulse over reference impulse [1].
    pub impulse_ratio: f64,
}

/// The impacts of `reference` (runs above 5 % of its largest magnitude, closer than
/// `gap` samples merged) and the peak and impulse ratios of `estimate` over each, in a
/// window of 2 samples either side of the run (the estimate may lead or lag by a sample).
pub fn impact_errors(reference: &[f64], estimate: &[f64], tau: f64) -> Vec<ImpactError> {
    let n = reference.len().min(estimate.len());
    let top = reference[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let threshold = 0.05 * top;
    let mut out = Vec::new();
    let mut j = 0;
    while j < n {
        if reference[j].abs() <= threshold {
            j += 1;
            continue;
        }
        let start = j;
        while j < n && reference[j].abs() > threshold {
            j += 1;
        }
        let end = j; // exclusive
        let lo = start.saturating_sub(2);
        let hi = (end + 2).min(n);
        let sum = |x: &[f64]| x[lo..hi].iter().sum::<f64>() * tau;
        let peak_of = |x: &[f64]| {
            x[lo..hi]
                .iter()
                .fold(0.0f64, |m, v| if v.abs() > m.abs() { *v } else { m })
        };
        let (peak, est_peak) = (peak_of(reference), peak_of(estimate));
        let (impulse, est_impulse) = (sum(reference), sum(estimate));
        out.push(ImpactError {
            time: start as f64 * tau,
            duration: (end - start) as f64 * tau,
            peak,
            impulse,
            peak_ratio: est_peak / peak,
            impulse_ratio: est_impulse / impulse,
        });
    }
    out
}

/// A simulated test rig: the beam with `plant_modes` modes as "truth", gauge noise and
/// A/D converters on the strain and the force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// Modes of the plant that generates the strain.
    pub plant_modes: usize,
    /// Sampling period [s].
    pub dt: f64,
    /// Duration [s]; None for the scenario's default (in units of T1).
    pub duration: Option<f64>,
    /// Peak force [N].
    pub amplitude: f64,
    /// Gauge noise standard deviation [strain]; None for the scenario's default (half an
    /// LSB of the strain A/D for the hammer, else 0).
    pub noise: Option<f64>,
    /// Strain A/D resolution [bits], None for none.
    pub adc_bits: Option<u32>,
    /// Strain A/D full scale [strain]; None for 1.25 x the noise-free peak.
    pub adc_range: Option<f64>,
    /// Force A/D resolution [bits] over +/- 1.25 x the amplitude, None for none.
    pub force_adc_bits: Option<u32>,
    /// Seed of the gauge noise.
    pub seed: u64,
}

/// What a rig records, with the truth beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct RigRecord {
    /// Sample times [s].
    pub time: Vec<f64>,
    /// The true force [N].
    pub force: Vec<f64>,
    /// The force as the rig's A/D records it [N] (the true force without a force A/D).
    pub force_measured: Vec<f64>,
    /// The gauge's strain as recorded [strain].
    pub strain: Vec<f64>,
    /// The strain A/D, if any.
    pub adc: Option<Adc>,
    /// The force A/D, if any.
    pub force_adc: Option<Adc>,
    /// Strain samples clipped by the A/D.
    pub clipped: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period [s].
    pub dt: f64,
    /// Gauge noise standard deviation used [strain].
    pub noise: f64,
    /// Peak force [N].
    pub amplitude: f64,
}

impl Rig {
    /// The scenario's rig: for `hammer` the seed's experiment (12-mode truth, 20 N,
    /// 12-bit A/D on force and strain, gauge noise of half an LSB); for F1 and F2 the
    /// seed's simulations (4-mode plant, 1 N, no noise, no A/D). `dt` is 0.5 ms.
    pub fn defaults(scenario: Scenario) -> Rig {
        let hammer = scenario == Scenario::Hammer;
        Rig {
            plant_modes: if hammer { 12 } else { 4 },
            dt: 0.0005,
            duration: None,
            amplitude: if hammer { 20.0 } else { 1.0 },
            noise: None,
            adc_bits: hammer.then_some(12),
            adc_range: None,
            force_adc_bits: hammer.then_some(12),
            seed: 1,
        }
    }

    /// Records `scenario` on `beam` with the gauge at h [m] and gauge factor c [m].
    pub fn record(
        &self,
        scenario: Scenario,
        beam: &crate::beam::Beam,
        h: f64,
        c: f64,
    ) -> Result<RigRecord> {
        let t1 = 2.0 * std::f64::consts::PI / beam.natural_frequency(1);
        let dt = Bound::POSITIVE.check("dt", self.dt, "s")?;
        let duration = self.duration.unwrap_or(scenario.default_periods() * t1);
        let samples = (duration / dt).round() as usize + 1;
        if !(2..=50_000_000).contains(&samples) {
            return Err(Error::InvalidParameter {
                name: "samples".into(),
                value: format!("{samples} samples"),
                valid: "2 to 50000000 samples".into(),
            });
        }
        let plant_model = ModalModel::new(beam, h, c, self.plant_modes)?;
        let time: Vec<f64> = (0..samples).map(|j| j as f64 * dt).collect();
        let force: Vec<f64> = time
            .iter()
            .map(|t| scenario.force(*t, t1, self.amplitude))
            .collect();
        let clean = Plant::new(&plant_model, dt, Hold::First)?.simulate(&force);
        let adc = self.adc_bits.map(|bits| {
            let peak = clean.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            let range = self
                .adc_range
                .unwrap_or(if peak > 0.0 { 1.25 * peak } else { 1.0 });
            Adc { bits, range }
        });
        let noise = match (self.noise, adc) {
            (Some(n), _) => n,
            (None, Some(adc)) if scenario == Scenario::Hammer => 0.5 * adc.lsb(),
            (None, _) => 0.0,
        };
        let mut rng = Gaussian::new(self.seed);
        let mut strain: Vec<f64> = clean.iter().map(|y| y + noise * rng.standard()).collect();
        let mut clipped = 0usize;
        if let Some(adc) = adc {
            for y in strain.iter_mut() {
                let (q, c) = adc.quantise(*y);
                *y = q;
                clipped += c as usize;
            }
        }
        let force_adc = self.force_adc_bits.map(|bits| Adc {
            bits,
            range: if self.amplitude != 0.0 {
                1.25 * self.amplitude.abs()
            } else {
                1.0
            },
        });
        let force_measured = match force_adc {
            Some(adc) => force.iter().map(|f| adc.quantise(*f).0).collect(),
            None => force.clone(),
        };
        Ok(RigRecord {
            time,
            force,
            force_measured,
            strain,
            adc,
            force_adc,
            clipped,
            plant_modes: self.plant_modes,
            dt,
            noise,
            amplitude: self.amplitude,
        })
    }
}
