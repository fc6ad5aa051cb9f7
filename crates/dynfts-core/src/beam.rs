//! The clamped-free Euler-Bernoulli beam of PDE (1): eigenvalues, mass-normalised mode
//! shapes and their derivatives, natural frequencies and modal damping.
//!
//! PDE (1) is `EI y'''' + 2 xi y''''_t + m y_tt = F(t) delta(x - L)`, so mode k has
//! `omega_k^2 = (EI/m) beta_k^4` and damping ratio `zeta_k = xi omega_k / EI`
//! (errata point 2: the damping term carries beta^4 too).

mod boundary;

pub use boundary::Boundary;

use crate::error::Result;
use crate::validate::Bound;

/// A uniform clamped-free beam (clamp at x = 0, free end at x = L).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Beam {
    /// Length L \[m\].
    pub length: f64,
    /// Bending stiffness EI [N m^2].
    pub ei: f64,
    /// Mass per unit length m [kg/m].
    pub mass_per_length: f64,
    /// Structural (Kelvin-Voigt) damping xi of PDE (1) [N m^2 s].
    pub damping: f64,
    /// The grey-box ends: a compliant clamp and a tip body. Ideal (and left out of
    /// params files and reports) by default.
    #[serde(default, skip_serializing_if = "Boundary::is_ideal")]
    pub boundary: Boundary,
}

/// Valid range of L, EI and m: finite and positive.
pub const POSITIVE: Bound = Bound::POSITIVE;
/// Valid range of xi: finite and non-negative.
pub const DAMPING: Bound = Bound::NON_NEGATIVE;

/// A named beam with the gauge factor and gauge position that go with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Preset name as the CLI spells it.
    pub name: &'static str,
    /// The beam.
    pub beam: Beam,
    /// Gauge distance from the neutral axis c \[m\] (strain = c * curvature).
    pub strain_per_curvature: f64,
    /// Default gauge position h \[m\].
    pub gauge_position: f64,
    /// Default sampling period \[s\].
    pub sample_period: f64,
}

/// The seed's experiment beam: 0.2 m of 20 mm x 2 mm steel strip (E = 200 GPa,
/// rho = 7850 kg/m^3), gauge on the surface (c = 1 mm) at h = 0.1 m, 0.5 % damping on
/// mode 1, sampled at 2 kHz.
pub fn steel() -> Preset {
    let (width, thickness): (f64, f64) = (0.020, 0.002);
    let e_modulus = 200e9;
    let rho = 7850.0;
    let ei = e_modulus * width * thickness.powi(3) / 12.0;
    let mass_per_length = rho * width * thickness;
    let length = 0.2;
    let undamped = Beam {
        length,
        ei,
        mass_per_length,
        damping: 0.0,
        boundary: Default::default(),
    };
    // zeta_1 = xi omega_1 / EI = 0.005.
    let damping = 0.005 * ei / undamped.natural_frequency(1);
    Preset {
        name: "steel",
        beam: Beam {
            damping,
            ..undamped
        },
        strain_per_curvature: thickness / 2.0,
        gauge_position: 0.1,
        sample_period: 0.0005,
    }
}

/// The seed's normalised beam: L = EI = m = 1, xi = 0.001, c = 1, gauge at h = 0.5.
pub fn unit() -> Preset {
    Preset {
        name: "unit",
        beam: Beam {
            length: 1.0,
            ei: 1.0,
            mass_per_length: 1.0,
            damping: 0.001,
            boundary: Default::default(),
        },
        strain_per_curvature: 1.0,
        gauge_position: 0.5,
        sample_period: 0.001,
    }
}

/// The preset of that name (`steel` or `unit`).
pub fn preset(name: &str) -> Option<Preset> {
    match name {
        "steel" => Some(steel()),
        "unit" => Some(unit()),
        _ => None,
    }
}

impl Default for Beam {
    fn default() -> Beam {
        steel().beam
    }
}

/// The k-th root (k >= 1) of the clamped-free frequency equation `cos(bL) cosh(bL) = -1`
/// (errata point 1), as the dimensionless product beta_k L.
///
/// Newton's method on `cos x + 1/cosh x = 0`, which stays well scaled for large x,
/// started at the asymptote `(2k - 1) pi / 2`.
///
/// ```
/// use dynfts_core::beam::beta_l;
/// for k in 1..=20 {
///     let x = beta_l(k);
///     // The frequency equation itself, scaled so that it stays finite for large x.
///     assert!((x.cos() + 1.0 / x.cosh()).abs() < 1e-12, "k = {k}");
/// }
/// assert!((beta_l(1) - 1.875104068711961).abs() < 1e-12);
/// // Towards the asymptote (2k - 1) pi / 2.
/// assert!((beta_l(20) - 39.0 * std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn beta_l(k: usize) -> f64 {
    assert!(k >= 1, "mode numbers start at 1");
    let mut x = if k == 1 {
        1.875
    } else {
        (2 * k - 1) as f64 * std::f64::consts::FRAC_PI_2
    };
    for _ in 0..50 {
        let sech = 1.0 / x.cosh();
        let f = x.cos() + sech;
        let df = -x.sin() - sech * x.tanh();
        let dx = f / df;
        x -= dx;
        if dx.abs() <= 1e-16 * x {
            break;
        }
    }
    x
}

/// One mass-normalised mode shape: `integral_0^L m phi^2 dx = 1`, with the tip body's
/// `M phi(L)^2 + J phi'(L)^2` added on a grey-box beam.
///
/// The textbook form `cosh - cos - sigma (sinh - sin)` cancels catastrophically once
/// e^(beta x) is large; here the hyperbolic parts are rewritten with decaying
/// exponentials only, so every k evaluates to full precision.
#[derive(Clone, Copy, Debug)]
pub struct Mode {
    /// Mode number k (1-based).
    pub k: usize,
    /// Wavenumber beta_k [1/m].
    pub beta: f64,
    shape: Shape,
}

#[derive(Clone, Copy, Debug)]
enum Shape {
    /// The ideal clamp and free tip, in closed form.
    Clamped {
        big_b: f64,
        sigma: f64,
        n_over_den: f64,
        scale: f64,
    },
    /// A compliant clamp or a tip body.
    Sprung(boundary::SprungShape),
}

impl Mode {
    /// Mode k of the ideal clamped-free `beam` (its [`Beam::boundary`] is not read: use
    /// [`Beam::modes`] for any beam).
    pub fn new(beam: &Beam, k: usize) -> Mode {
        let big_b = beta_l(k);
        let beta = big_b / beam.length;
        let em = (-big_b).exp();
        let den = 1.0 - em * em + 2.0 * big_b.sin() * em;
        let n = big_b.sin() - big_b.cos() - em;
        // 1 - sigma = n / (sinh B + sin B) = 2 n e^-B / den.
        let sigma = 1.0 - 2.0 * n * em / den;
        // For the textbook form, integral_0^L Y^2 dx = L.
        let scale = 1.0 / (beam.mass_per_length * beam.length).sqrt();
        Mode {
            k,
            beta,
            shape: Shape::Clamped {
                big_b,
                sigma,
                n_over_den: n / den,
                scale,
            },
        }
    }

    /// `[phi, phi', phi'', phi''']` at x \[m\], in [kg^-1/2 m^-1/2] times [1/m]^order.
    pub fn eval(&self, x: f64) -> [f64; 4] {
        let (big_b, sigma, n_over_den, scale) = match &self.shape {
            Shape::Clamped {
                big_b,
                sigma,
                n_over_den,
                scale,
            } => (*big_b, *sigma, *n_over_den, *scale),
            Shape::Sprung(s) => return s.eval(x),
        };
        let u = self.beta * x;
        let emu = (-u).exp();
        let a = (u - big_b).exp();
        let b = (-u - big_b).exp();
        let h0 = emu + n_over_den * (a - b); // cosh u - sigma sinh u
        let h1 = -emu + n_over_den * (a + b); // sinh u - sigma cosh u
        let (s, c) = u.sin_cos();
        let sg = sigma;
        let bs = self.beta;
        [
            scale * (h0 - c + sg * s),
            scale * bs * (h1 + s + sg * c),
            scale * bs * bs * (h0 + c - sg * s),
            scale * bs * bs * bs * (h1 - s - sg * c),
        ]
    }
}

impl Beam {
    /// Checks L, EI, m > 0 and xi >= 0, naming each field with `names` (length, EI,
    /// mass per length, damping) so callers can speak their own vocabulary.
    pub fn validate_named(&self, names: [&str; 4]) -> Result<()> {
        POSITIVE.check(names[0], self.length, "m")?;
        POSITIVE.check(names[1], self.ei, "N m^2")?;
        POSITIVE.check(names[2], self.mass_per_length, "kg/m")?;
        DAMPING.check(names[3], self.damping, "N m^2 s")?;
        self.boundary.validate()
    }

    /// The first `n` mass-normalised modes, each with its natural frequency omega_k
    /// \[rad/s\]: in closed form on the ideal beam, from the grey-box frequency equation
    /// otherwise.
    pub fn modes(&self, n: usize) -> Result<Vec<(f64, Mode)>> {
        if self.boundary.is_ideal() {
            return Ok((1..=n)
                .map(|k| (self.natural_frequency(k), Mode::new(self, k)))
                .collect());
        }
        let shapes =
            boundary::sprung_modes(self.length, self.ei, self.mass_per_length, self.boundary, n)?;
        let speed = (self.ei / self.mass_per_length).sqrt();
        Ok(shapes
            .into_iter()
            .enumerate()
            .map(|(i, (beta, s))| {
                let mode = Mode {
                    k: i + 1,
                    beta,
                    shape: Shape::Sprung(s),
                };
                (beta * beta * speed, mode)
            })
            .collect())
    }

    /// [`Beam::validate_named`] with the paper's names.
    pub fn validate(&self) -> Result<()> {
        self.validate_named(["L", "EI", "m", "xi"])
    }

    /// Natural frequency omega_k [rad/s] of mode k (1-based).
    ///
    /// ```
    /// // The paper's steel strip: 0.2 m, EI = 2.667 N m^2, m = 0.314 kg/m.
    /// let beam = dynfts_core::beam::steel().beam;
    /// let f1 = beam.natural_frequency(1) / (2.0 * std::f64::consts::PI);
    /// let closed_form = 1.875104068711961f64.powi(2) / (2.0 * std::f64::consts::PI)
    ///     * (beam.ei / beam.mass_per_length).sqrt() / beam.length.powi(2);
    /// assert!((f1 - closed_form).abs() < 1e-9 * closed_form);
    /// assert!((f1 - 40.8).abs() < 0.05); // Hz
    /// ```
    pub fn natural_frequency(&self, k: usize) -> f64 {
        if !self.boundary.is_ideal() {
            // Only an invalid boundary fails, and validate() names it first.
            return self.modes(k).map_or(f64::NAN, |m| m[k - 1].0);
        }
        let b = beta_l(k) / self.length;
        b * b * (self.ei / self.mass_per_length).sqrt()
    }

    /// Damping ratio zeta_k \[1\] of mode k: `xi omega_k / EI`.
    pub fn damping_ratio(&self, k: usize) -> f64 {
        self.damping * self.natural_frequency(k) / self.ei
    }

    /// Mass-normalised mode k (1-based) of the ideal clamped-free beam ([`Mode::new`]).
    pub fn mode(&self, k: usize) -> Mode {
        Mode::new(self, k)
    }

    /// Static curvature at x [1/m] under a tip force F \[N\]: `F (L - x) / EI`.
    ///
    /// ```
    /// let beam = dynfts_core::beam::unit().beam; // L = EI = 1
    /// assert_eq!(beam.static_curvature(0.0, 2.0), 2.0); // the clamp carries F L
    /// assert_eq!(beam.static_curvature(1.0, 2.0), 0.0); // no moment at the free end
    /// ```
    pub fn static_curvature(&self, x: f64, force: f64) -> f64 {
        force * (self.length - x) / self.ei
    }
}
