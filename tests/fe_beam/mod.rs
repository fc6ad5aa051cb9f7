//! An independent test rig: a finite-element Euler-Bernoulli beam (Hermite cubic
//! elements, consistent mass) on a compliant clamp (translational and rotational springs
//! at the root) with a tip mass, damped mode by mode with measured-style ratios, driven
//! by continuous half-sine impacts, and recorded through offsets, a drift, gauge noise
//! and A/D converters. It shares nothing with dynfts's model but nalgebra: its modes,
//! frequencies and curvatures come from the finite-element eigenproblem, and each mode
//! is integrated exactly over substeps of the sampling period.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The physical rig.
#[derive(Clone, Debug)]
pub struct FeBeam {
    /// Length [m], bending stiffness [N m^2], mass per length [kg/m].
    pub length: f64,
    pub ei: f64,
    pub mass_per_length: f64,
    /// Root springs: translational [N/m] and rotational [N m/rad].
    pub clamp_translation: f64,
    pub clamp_rotation: f64,
    /// Tip mass [kg] and its rotary inertia about the tip [kg m^2].
    pub tip_mass: f64,
    pub tip_inertia: f64,
    /// Elements.
    pub elements: usize,
    /// Gauge position [m] (a node) and strain per curvature [m].
    pub h: f64,
    pub c: f64,
    /// Damping ratio per mode; modes beyond take the last.
    pub ratios: Vec<f64>,
}

/// The beam's modes: natural frequencies [rad/s], tip displacements and gauge strains per
/// unit modal coordinate (mass-normalised).
pub struct Modes {
    pub omega: Vec<f64>,
    pub tip: Vec<f64>,
    /// Tip slopes per unit modal coordinate (a tip moment's modal input).
    pub tip_slope: Vec<f64>,
    pub strain: Vec<f64>,
    pub zeta: Vec<f64>,
}

impl FeBeam {
    /// The seed's steel strip, L = 0.2 m, on a clamp that gives at 40 EI/L per radian,
    /// with a 5 g tip cap and 40 elements.
    pub fn steel_on_compliant_clamp() -> FeBeam {
        let ei = 200e9 * 0.020 * 0.002f64.powi(3) / 12.0;
        FeBeam {
            length: 0.2,
            ei,
            mass_per_length: 7850.0 * 0.020 * 0.002,
            clamp_translation: 1e4 * ei / 0.2f64.powi(3),
            clamp_rotation: 40.0 * ei / 0.2,
            tip_mass: 0.005,
            tip_inertia: 0.0,
            elements: 40,
            h: 0.1,
            c: 0.001,
            ratios: vec![0.006, 0.004, 0.008, 0.011, 0.015],
        }
    }

    /// Issue 25's strip: 200 elements of the seed's steel, a clamp compliant in rotation
    /// (60 EI/L) and translation (5000 EI/L^3), a 2 g tip cap 10 mm long (J = M l^2 / 3
    /// about the tip), 0.8/0.5/0.4 % damping, the gauge at 0.03 m.
    pub fn issue25_strip() -> FeBeam {
        let mut fe = FeBeam::steel_on_compliant_clamp();
        fe.elements = 200;
        fe.clamp_rotation = 60.0 * fe.ei / fe.length;
        fe.clamp_translation = 5000.0 * fe.ei / fe.length.powi(3);
        fe.tip_mass = 0.002;
        fe.tip_inertia = 0.002 * 0.01f64.powi(2) / 3.0;
        fe.ratios = vec![0.008, 0.005, 0.004];
        fe.h = 0.03;
        fe
    }

    /// Assembles K and M (2 DOF per node: deflection and slope; node 0 held by springs).
    fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.elements;
        let dof = 2 * (n + 1);
        let le = self.length / n as f64;
        let mut k = DMatrix::zeros(dof, dof);
        let mut m = DMatrix::zeros(dof, dof);
        let ke = DMatrix::from_row_slice(
            4,
            4,
            &[
                12.0,
                6.0 * le,
                -12.0,
                6.0 * le, //
                6.0 * le,
                4.0 * le * le,
                -6.0 * le,
                2.0 * le * le, //
                -12.0,
                -6.0 * le,
                12.0,
                -6.0 * le, //
                6.0 * le,
                2.0 * le * le,
                -6.0 * le,
                4.0 * le * le,
            ],
        ) * (self.ei / le.powi(3));
        let me = DMatrix::from_row_slice(
            4,
            4,
            &[
                156.0,
                22.0 * le,
                54.0,
                -13.0 * le, //
                22.0 * le,
                4.0 * le * le,
                13.0 * le,
                -3.0 * le * le, //
                54.0,
                13.0 * le,
                156.0,
                -22.0 * le, //
                -13.0 * le,
                -3.0 * le * le,
                -22.0 * le,
                4.0 * le * le,
            ],
        ) * (self.mass_per_length * le / 420.0);
        for e in 0..n {
            for a in 0..4 {
                for b in 0..4 {
                    k[(2 * e + a, 2 * e + b)] += ke[(a, b)];
                    m[(2 * e + a, 2 * e + b)] += me[(a, b)];
                }
            }
        }
        k[(0, 0)] += self.clamp_translation;
        k[(1, 1)] += self.clamp_rotation;
        m[(dof - 2, dof - 2)] += self.tip_mass;
        m[(dof - 1, dof - 1)] += self.tip_inertia;
        (k, m)
    }

    /// The modes, from `K phi = omega^2 M phi` by Cholesky reduction.
    pub fn modes(&self) -> Modes {
        let (k, m) = self.matrices();
        let l = m.clone().cholesky().expect("M is positive definite").l();
        let linv = l.clone().try_inverse().expect("invertible");
        let a = &linv * &k * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let le = self.length / self.elements as f64;
        let gauge_node = (self.h / le).round() as usize;
        assert!(
            (gauge_node as f64 * le - self.h).abs() < 1e-12,
            "the gauge sits on a node"
        );
        let dof = k.nrows();
        let mut out = Modes {
            omega: vec![],
            tip: vec![],
            tip_slope: vec![],
            strain: vec![],
            zeta: vec![],
        };
        for (rank, &i) in order.iter().enumerate() {
            let phi: DVector<f64> = linv.transpose() * eig.eigenvectors.column(i);
            // Curvature at the gauge node: the mean of the two elements' end values.
            let curv = |e: usize, xi: f64| {
                let (w1, t1, w2, t2) = (phi[2 * e], phi[2 * e + 1], phi[2 * e + 2], phi[2 * e + 3]);
                let x = xi;
                ((-6.0 + 12.0 * x) * w1
                    + le * (-4.0 + 6.0 * x) * t1
                    + (6.0 - 12.0 * x) * w2
                    + le * (-2.0 + 6.0 * x) * t2)
                    / (le * le)
            };
            let kappa = 0.5 * (curv(gauge_node - 1, 1.0) + curv(gauge_node, 0.0));
            out.omega.push(eig.eigenvalues[i].max(0.0).sqrt());
            out.tip.push(phi[dof - 2]);
            out.tip_slope.push(phi[dof - 1]);
            out.strain.push(self.c * kappa);
            out.zeta.push(self.ratios[rank.min(self.ratios.len() - 1)]);
        }
        out
    }

    /// Each gauge's `(h, c)` static strain under a static tip force [N] and moment [N m]:
    /// the sum over every element mode of its static response (K^-1 in modal form).
    pub fn static_strains(&self, gauges: &[(f64, f64)], force: f64, moment: f64) -> Vec<f64> {
        let modes = self.modes();
        gauges
            .iter()
            .map(|&(h, c)| {
                let at = FeBeam {
                    h,
                    c,
                    ..self.clone()
                }
                .modes();
                (0..modes.omega.len())
                    .map(|k| {
                        at.strain[k] * (modes.tip[k] * force + modes.tip_slope[k] * moment)
                            / (modes.omega[k] * modes.omega[k])
                    })
                    .sum()
            })
            .collect()
    }

    /// The exact static strain at the gauge per newton at the tip (the springs included).
    pub fn static_strain_per_newton(&self) -> f64 {
        // Curvature F (L - h) / EI does not depend on the root springs.
        self.c * (self.length - self.h) / self.ei
    }
}

/// Half-sine impacts: (start [s], width [s], peak [N]).
pub fn impacts_force(t: f64, impacts: &[(f64, f64, f64)]) -> f64 {
    impacts
        .iter()
        .map(|&(t0, w, p)| {
            if t >= t0 && t <= t0 + w {
                p * (std::f64::consts::PI * (t - t0) / w).sin()
            } else {
                0.0
            }
        })
        .sum()
}

/// A recorded test.
pub struct Record {
    pub time: Vec<f64>,
    /// The true force [N].
    pub force: Vec<f64>,
    /// The force channel: offset and A/D [N].
    pub force_measured: Vec<f64>,
    /// The strain channel: offset, drift, noise and A/D [strain].
    pub strain: Vec<f64>,
}

/// How a record is taken.
pub struct Recording {
    pub rate: f64,
    pub duration: f64,
    pub impacts: Vec<(f64, f64, f64)>,
    pub strain_bits: u32,
    pub force_bits: u32,
    pub strain_offset: f64,
    /// [strain/s]
    pub strain_drift: f64,
    pub force_offset: f64,
    pub seed: u64,
}

impl Recording {
    /// A record of `impacts` at `rate` [Hz] for `duration` [s], both channels on 16-bit
    /// A/Ds, with no offsets or drift.
    pub fn at_16_bits(
        rate: f64,
        duration: f64,
        impacts: Vec<(f64, f64, f64)>,
        seed: u64,
    ) -> Recording {
        Recording {
            rate,
            duration,
            impacts,
            strain_bits: 16,
            force_bits: 16,
            strain_offset: 0.0,
            strain_drift: 0.0,
            force_offset: 0.0,
            seed,
        }
    }
}

fn quantise(x: f64, bits: u32, range: f64) -> f64 {
    let lsb = 2.0 * range / 2f64.powi(bits as i32);
    (x / lsb).round().clamp(
        -(2f64.powi(bits as i32 - 1)),
        2f64.powi(bits as i32 - 1) - 1.0,
    ) * lsb
}

/// A small xorshift Gaussian source (Box-Muller), independent of dynfts's.
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// Exact step over `h` of `q'' + 2 zeta w q' + w^2 q = g u` with u constant: (Phi, Gamma).
fn mode_step(w: f64, zeta: f64, h: f64) -> ([[f64; 2]; 2], [f64; 2]) {
    let s = zeta * w;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let e = (-s * h).exp();
    let (c, sn) = ((wd * h).cos(), (wd * h).sin());
    // e^{At} = e^{-st} [cos I + sin/wd (A + s I)], A = [[0, 1], [-w^2, -2s]].
    let phi = [
        [e * (c + s * sn / wd), e * sn / wd],
        [-e * w * w * sn / wd, e * (c - s * sn / wd)],
    ];
    // Gamma = A^-1 (Phi - I) B, B = [0, 1]; A^-1 = [[-2s, -1], [w^2, 0]] / w^2.
    let (d0, d1) = (phi[0][1], phi[1][1] - 1.0);
    let gamma = [(-2.0 * s * d0 - d1) / (w * w), d0];
    (phi, gamma)
}

impl FeBeam {
    /// Records `rec` on this beam: every mode integrated exactly over 16 substeps per
    /// sample, the force taken at each substep's midpoint.
    pub fn record(&self, rec: &Recording) -> Record {
        self.record_load(rec, false)
    }

    /// [`FeBeam::record`] with the impacts as a tip moment [N m] instead of a force (on
    /// the tip's slope degree of freedom); the record's `force` fields hold the moment.
    pub fn record_moment(&self, rec: &Recording) -> Record {
        self.record_load(rec, true)
    }

    fn record_load(&self, rec: &Recording, moment: bool) -> Record {
        let mut modes = self.modes();
        if moment {
            modes.tip = modes.tip_slope.clone();
        }
        let dt = 1.0 / rec.rate;
        let sub = 16;
        let h = dt / sub as f64;
        let n = (rec.duration * rec.rate).round() as usize;
        let steps: Vec<_> = (0..modes.omega.len())
            .map(|k| mode_step(modes.omega[k], modes.zeta[k], h))
            .collect();
        let mut q = vec![[0.0f64; 2]; modes.omega.len()];
        let mut clean = Vec::with_capacity(n);
        let mut time = Vec::with_capacity(n);
        let mut force = Vec::with_capacity(n);
        for j in 0..n {
            let t = j as f64 * dt;
            time.push(t);
            force.push(impacts_force(t, &rec.impacts));
            clean.push(
                q.iter()
                    .zip(&modes.strain)
                    .map(|(x, s)| x[0] * s)
                    .sum::<f64>(),
            );
            for i in 0..sub {
                let u = impacts_force(t + (i as f64 + 0.5) * h, &rec.impacts);
                for (k, (phi, gamma)) in steps.iter().enumerate() {
                    let g = modes.tip[k] * u;
                    let x = q[k];
                    q[k] = [
                        phi[0][0] * x[0] + phi[0][1] * x[1] + gamma[0] * g,
                        phi[1][0] * x[0] + phi[1][1] * x[1] + gamma[1] * g,
                    ];
                }
            }
        }
        let peak = clean.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let strain_range =
            1.25 * (peak + rec.strain_offset.abs() + rec.strain_drift.abs() * rec.duration);
        let fpeak = rec.impacts.iter().fold(0.0f64, |m, i| m.max(i.2.abs()));
        let force_range = 1.25 * (fpeak + rec.force_offset.abs());
        let lsb = 2.0 * strain_range / 2f64.powi(rec.strain_bits as i32);
        let mut noise = Noise(0x9e37_79b9_7f4a_7c15 ^ rec.seed.wrapping_mul(0x2545_f491_4f6c_dd1d));
        let strain = clean
            .iter()
            .zip(&time)
            .map(|(s, t)| {
                let v = s + rec.strain_offset + rec.strain_drift * t + 0.5 * lsb * noise.gaussian();
                quantise(v, rec.strain_bits, strain_range)
            })
            .collect();
        let force_measured = force
            .iter()
            .map(|f| quantise(f + rec.force_offset, rec.force_bits, force_range))
            .collect();
        Record {
            time,
            force,
            force_measured,
            strain,
        }
    }
}

/// A record of several gauges under a tip force and a tip moment together.
pub struct LoadsRecord {
    pub time: Vec<f64>,
    /// The true force [N] and moment [N m].
    pub force: Vec<f64>,
    pub moment: Vec<f64>,
    /// Each gauge's strain: noise and A/D [strain].
    pub strain: Vec<Vec<f64>>,
}

impl FeBeam {
    /// This beam with `rec`'s impacts as the tip force [N] and `moment(t)` [N m] at the tip
    /// at once, seen by gauges `(h, c)` (each on a node), every mode integrated exactly
    /// over 16 substeps per sample; each gauge with half an LSB of noise and a
    /// `rec.strain_bits` A/D over 1.25 times its peak (offsets, drift and the force
    /// channel are not recorded).
    pub fn record_loads(
        &self,
        gauges: &[(f64, f64)],
        rec: &Recording,
        moment: &dyn Fn(f64) -> f64,
    ) -> LoadsRecord {
        let force = |t: f64| impacts_force(t, &rec.impacts);
        let (rate, duration, bits, seed) = (rec.rate, rec.duration, rec.strain_bits, rec.seed);
        let modes = self.modes();
        let strains: Vec<Vec<f64>> = gauges
            .iter()
            .map(|&(h, c)| {
                FeBeam {
                    h,
                    c,
                    ..self.clone()
                }
                .modes()
                .strain
            })
            .collect();
        let dt = 1.0 / rate;
        let sub = 16;
        let h = dt / sub as f64;
        let n = (duration * rate).round() as usize;
        let steps: Vec<_> = (0..modes.omega.len())
            .map(|k| mode_step(modes.omega[k], modes.zeta[k], h))
            .collect();
        let mut q = vec![[0.0f64; 2]; modes.omega.len()];
        let mut out = LoadsRecord {
            time: Vec::with_capacity(n),
            force: Vec::with_capacity(n),
            moment: Vec::with_capacity(n),
            strain: vec![Vec::with_capacity(n); gauges.len()],
        };
        for j in 0..n {
            let t = j as f64 * dt;
            out.time.push(t);
            out.force.push(force(t));
            out.moment.push(moment(t));
            for (g, s) in strains.iter().enumerate() {
                out.strain[g].push(q.iter().zip(s).map(|(x, s)| x[0] * s).sum::<f64>());
            }
            for i in 0..sub {
                let tm = t + (i as f64 + 0.5) * h;
                let (f, m) = (force(tm), moment(tm));
                for (k, (phi, gamma)) in steps.iter().enumerate() {
                    let g = modes.tip[k] * f + modes.tip_slope[k] * m;
                    let x = q[k];
                    q[k] = [
                        phi[0][0] * x[0] + phi[0][1] * x[1] + gamma[0] * g,
                        phi[1][0] * x[0] + phi[1][1] * x[1] + gamma[1] * g,
                    ];
                }
            }
        }
        let mut noise = Noise(0x9e37_79b9_7f4a_7c15 ^ seed.wrapping_mul(0x2545_f491_4f6c_dd1d));
        for s in &mut out.strain {
            let range = 1.25 * s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let lsb = 2.0 * range / 2f64.powi(bits as i32);
            for v in s.iter_mut() {
                *v = quantise(*v + 0.5 * lsb * noise.gaussian(), bits, range);
            }
        }
        out
    }
}

/// Impacts of 2-5 ms while a moment varies: (start [s], width [s], peak [N]).
pub const IMPACTS: [(f64, f64, f64); 6] = [
    (0.10, 0.003, 15.0),
    (0.42, 0.002, 20.0),
    (0.77, 0.005, 12.0),
    (1.08, 0.004, 18.0),
    (1.41, 0.0025, 8.0),
    (1.73, 0.0035, 14.0),
];

/// The moment [N m]: a swing of 0.3 N m over 1.6 s and raised-cosine pulses of 0.25 N m
/// and 60 ms.
pub fn moment(t: f64) -> f64 {
    let pulses: f64 = [0.3, 0.9, 1.5]
        .iter()
        .map(|c| {
            let d = (t - c) / 0.06;
            if d.abs() < 0.5 {
                0.125 * (1.0 + (2.0 * std::f64::consts::PI * d).cos())
            } else {
                0.0
            }
        })
        .sum();
    0.3 * (2.0 * std::f64::consts::PI * t / 1.6).sin() + pulses
}

/// (impulse ratio, peak ratio) of `estimate` over each impact: its sum times tau over 20
/// ms either side of the pulse, against the half-sine's exact impulse 2 w p / pi (a 2 ms
/// pulse is 4 samples, whose sum is 5 % under its integral).
pub fn impact_ratios(rate: f64, estimate: &[f64]) -> Vec<(f64, f64)> {
    let window = (0.02 * rate) as usize;
    IMPACTS
        .iter()
        .map(|&(t0, w, p)| {
            let (a, b) = (
                (t0 * rate) as usize - window,
                ((t0 + w) * rate) as usize + window,
            );
            let impulse = estimate[a..b].iter().sum::<f64>() / rate;
            let peak = estimate[a..b].iter().fold(0.0f64, |m, v| m.max(*v));
            (impulse / (2.0 * w * p / std::f64::consts::PI), peak / p)
        })
        .collect()
}
