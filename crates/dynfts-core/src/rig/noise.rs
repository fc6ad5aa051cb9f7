//! Gauge noise and the A/D converter of the simulated rig.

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
    /// Resolution \[bits\], 1..=32.
    pub bits: u32,
    /// Full-scale magnitude [same unit as the signal].
    pub range: f64,
}

impl Adc {
    /// `bits` bits over +/- 1.25 x `peak` (over +/- 1 where the peak is 0): the rigs'
    /// A/D for a signal of that peak.
    pub fn over_peak(bits: u32, peak: f64) -> Adc {
        Adc {
            bits,
            range: if peak != 0.0 { 1.25 * peak.abs() } else { 1.0 },
        }
    }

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
