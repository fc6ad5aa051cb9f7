//! The grey-box beam's ends: a clamp compliant in rotation and translation at x = 0 and a
//! tip body (mass and rotary inertia) at x = L, and the modes they give.
//!
//! A mode is `phi = a cos(bx) + b sin(bx) + c e^(-bx) + d e^(-b(L-x))`: the hyperbolic
//! pair rewritten with decaying exponentials, so every coefficient of the four boundary
//! conditions stays bounded for any mode number. With `EI y''(0) = k_r y'(0)`,
//! `EI y'''(0) = -k_t y(0)`, `EI y''(L) = omega^2 J y'(L)` and
//! `EI y'''(L) = -omega^2 M y(L)`, the frequency equation is the determinant of a 4 x 4
//! matrix whose rows are scaled to O(1); its roots in beta L are bracketed on a grid and
//! refined by bisection. Shapes are normalised in the mass inner product that the tip
//! body joins: `integral m phi^2 dx + M phi(L)^2 + J phi'(L)^2 = 1`.

use crate::error::{Error, Result};
use crate::validate::Bound;
use nalgebra::Matrix4;

/// The ends of a grey-box beam. The default (every field 0) is the ideal clamp and free
/// tip of PDE (1), whose modes are the closed-form ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Boundary {
    /// Rotational compliance of the clamp 1/k_r \[rad/(N m)\]; 0 for a rigid clamp.
    pub clamp_rotation_compliance: f64,
    /// Translational compliance of the clamp 1/k_t \[m/N\]; 0 for a rigid clamp.
    pub clamp_translation_compliance: f64,
    /// Mass of the tip body M \[kg\].
    pub tip_mass: f64,
    /// Rotary inertia of the tip body about the beam's end J \[kg m^2\].
    pub tip_inertia: f64,
}

/// Valid range of every boundary parameter: finite and non-negative.
pub const NON_NEGATIVE: Bound = Bound::NON_NEGATIVE;

impl Boundary {
    /// The ideal clamp and free tip.
    pub const IDEAL: Boundary = Boundary {
        clamp_rotation_compliance: 0.0,
        clamp_translation_compliance: 0.0,
        tip_mass: 0.0,
        tip_inertia: 0.0,
    };

    /// Whether this is the ideal clamp and free tip (the closed-form modes apply).
    pub fn is_ideal(&self) -> bool {
        *self == Boundary::IDEAL
    }

    /// A clamp of rotational stiffness `k_r` \[N m/rad\] and translational stiffness `k_t`
    /// \[N/m\] (`f64::INFINITY` for rigid), and a tip body of mass \[kg\] and rotary
    /// inertia \[kg m^2\].
    pub fn from_stiffness(k_r: f64, k_t: f64, tip_mass: f64, tip_inertia: f64) -> Boundary {
        Boundary {
            clamp_rotation_compliance: 1.0 / k_r,
            clamp_translation_compliance: 1.0 / k_t,
            tip_mass,
            tip_inertia,
        }
    }

    /// The four fields in declaration order: clamp rotational and translational
    /// compliance, tip mass, tip rotary inertia.
    pub fn to_array(&self) -> [f64; 4] {
        [
            self.clamp_rotation_compliance,
            self.clamp_translation_compliance,
            self.tip_mass,
            self.tip_inertia,
        ]
    }

    /// The boundary of [`Boundary::to_array`]'s four values.
    pub fn from_array(a: [f64; 4]) -> Boundary {
        Boundary {
            clamp_rotation_compliance: a[0],
            clamp_translation_compliance: a[1],
            tip_mass: a[2],
            tip_inertia: a[3],
        }
    }

    /// Checks every field is finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        self.validate_named([
            "clamp rotational compliance",
            "clamp translational compliance",
            "tip mass",
            "tip rotary inertia",
        ])
    }

    /// [`Boundary::validate`], each field named in messages as `names` give them (in
    /// field order), such as an FMU's variables.
    pub fn validate_named(&self, names: [&str; 4]) -> Result<()> {
        let units = ["rad/(N m)", "m/N", "kg", "kg m^2"];
        for ((name, unit), v) in names.iter().zip(units).zip(self.to_array()) {
            NON_NEGATIVE.check(name, v, unit)?;
        }
        Ok(())
    }

    /// The static tip deflection per newton at the tip \[m/N\]:
    /// `L^3 / (3 EI) + 1/k_t + L^2 / k_r` (the beam, the clamp's give and its turn).
    pub fn static_tip_compliance(&self, length: f64, ei: f64) -> f64 {
        length.powi(3) / (3.0 * ei)
            + self.clamp_translation_compliance
            + length * length * self.clamp_rotation_compliance
    }
}

/// One mode of a beam with a compliant clamp or a tip body, mass-normalised.
#[derive(Clone, Copy, Debug)]
pub(super) struct SprungShape {
    beta: f64,
    length: f64,
    /// (a, b, c, d) of the module's form, normalised.
    coef: [f64; 4],
}

impl SprungShape {
    /// `[phi, phi', phi'', phi''']` at x \[m\].
    pub(super) fn eval(&self, x: f64) -> [f64; 4] {
        let u = self.beta * x;
        let (s, c) = u.sin_cos();
        let e0 = (-u).exp();
        let e1 = (self.beta * (x - self.length)).exp();
        let [a, b, cc, d] = self.coef;
        let bs = self.beta;
        [
            a * c + b * s + cc * e0 + d * e1,
            bs * (-a * s + b * c - cc * e0 + d * e1),
            bs * bs * (-a * c - b * s + cc * e0 + d * e1),
            bs * bs * bs * (a * s - b * c - cc * e0 + d * e1),
        ]
    }
}

/// The dimensionless ends at wavenumber beta: clamp terms EI beta / k_r and EI beta^3 / k_t,
/// tip terms beta^3 J / m and beta M / m.
struct Ends {
    length: f64,
    ei: f64,
    mass_per_length: f64,
    boundary: Boundary,
}

impl Ends {
    /// The boundary-condition matrix at x = beta L, rows scaled to O(1).
    fn matrix(&self, x: f64) -> Matrix4<f64> {
        let beta = x / self.length;
        let b = &self.boundary;
        let s_r = self.ei * beta * b.clamp_rotation_compliance;
        let s_t = self.ei * beta.powi(3) * b.clamp_translation_compliance;
        let j = beta.powi(3) * b.tip_inertia / self.mass_per_length;
        let mu = beta * b.tip_mass / self.mass_per_length;
        let e = (-x).exp();
        let (sl, cl) = x.sin_cos();
        let (r1, r2, r3, r4) = (1.0 + s_r, 1.0 + s_t, 1.0 + j, 1.0 + mu);
        Matrix4::new(
            -s_r / r1,
            -1.0 / r1,
            (s_r + 1.0) / r1,
            (s_r - 1.0) * e / r1,
            1.0 / r2,
            -s_t / r2,
            (1.0 - s_t) / r2,
            (s_t + 1.0) * e / r2,
            (-cl + j * sl) / r3,
            (-sl - j * cl) / r3,
            e * (1.0 + j) / r3,
            (1.0 - j) / r3,
            (sl + mu * cl) / r4,
            (-cl + mu * sl) / r4,
            e * (mu - 1.0) / r4,
            (1.0 + mu) / r4,
        )
    }

    fn det(&self, x: f64) -> f64 {
        self.matrix(x).determinant()
    }
}

/// Grid step of the root scan in beta L: well below the spacing of neighbouring roots,
/// which tends to pi.
const SCAN_STEP: f64 = 0.01;
/// The scan starts here in beta L (a root below it would be a clamp softer than any rig's).
const SCAN_START: f64 = 1e-3;

/// The first `modes` (beta_k, shape) of a beam with these ends, in order.
pub(super) fn sprung_modes(
    length: f64,
    ei: f64,
    mass_per_length: f64,
    boundary: Boundary,
    modes: usize,
) -> Result<Vec<(f64, SprungShape)>> {
    boundary.validate()?;
    let positive = length > 0.0 && ei > 0.0 && mass_per_length > 0.0;
    if !(positive && (length * ei * mass_per_length).is_finite()) {
        return Err(Error::Refused(format!(
            "the grey-box beam needs finite positive L, EI and m (got {length}, {ei}, \
             {mass_per_length})"
        )));
    }
    let ends = Ends {
        length,
        ei,
        mass_per_length,
        boundary,
    };
    let mut out = Vec::with_capacity(modes);
    let mut x0 = SCAN_START;
    let mut f0 = ends.det(x0);
    // Far beyond mode `modes` of any end condition ((k - 1/2) pi plus a margin).
    let limit = (modes as f64 + 2.0) * std::f64::consts::PI;
    while out.len() < modes {
        let x1 = x0 + SCAN_STEP;
        if x1 > limit {
            return Err(Error::Refused(format!(
                "the grey-box beam's frequency equation gave {} of {modes} modes below \
                 beta L = {limit:.1}; check the clamp and tip-body parameters",
                out.len()
            )));
        }
        let f1 = ends.det(x1);
        if !f1.is_finite() {
            // Ends so extreme that the scaled conditions overflow.
            return Err(Error::Refused(format!(
                "the grey-box beam's frequency equation is not finite at beta L = {x1:.2} \
                 with {boundary:?}; check the clamp and tip-body parameters"
            )));
        }
        if f0 == 0.0 || f0.signum() != f1.signum() {
            let x = bisect(&ends, x0, f0, x1);
            out.push((x / length, shape(&ends, x, out.len() + 1)?));
        }
        (x0, f0) = (x1, f1);
    }
    Ok(out)
}

/// The root of the determinant in [lo, hi], to the last bit.
fn bisect(ends: &Ends, mut lo: f64, f_lo: f64, mut hi: f64) -> f64 {
    if f_lo == 0.0 {
        return lo;
    }
    let s_lo = f_lo.signum();
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f = ends.det(mid);
        if f == 0.0 {
            return mid;
        }
        if f.signum() == s_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Gauss-Legendre nodes on [-1, 1] and weights, 8 points.
const GAUSS8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

/// The mass-normalised shape at root x = beta L: the null vector of the boundary matrix,
/// signed as the ideal clamped-free mode k is at the tip: (-1)^(k+1).
fn shape(ends: &Ends, x: f64, k: usize) -> Result<SprungShape> {
    // Bounded iterations: a 4 x 4 SVD converges in a few dozen.
    let svd = ends
        .matrix(x)
        .try_svd(false, true, f64::EPSILON, 1000)
        .ok_or_else(|| {
            Error::Numerical(format!("the grey-box mode {k}'s shape did not converge"))
        })?;
    let v_t = svd.v_t.expect("computed");
    let (imin, _) =
        svd.singular_values
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |(i, m), (j, &s)| if s < m { (j, s) } else { (i, m) },
            );
    let row = v_t.row(imin);
    let mut s = SprungShape {
        beta: x / ends.length,
        length: ends.length,
        coef: [row[0], row[1], row[2], row[3]],
    };
    // m integral of phi^2 over panels about a quarter wavelength wide, plus the tip body.
    let panels = (x.ceil() as usize * 2).max(8);
    let w = ends.length / panels as f64;
    let mut integral = 0.0;
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * w;
        for &(node, weight) in &GAUSS8 {
            let phi = s.eval(mid + 0.5 * w * node)[0];
            integral += 0.5 * w * weight * phi * phi;
        }
    }
    let tip = s.eval(ends.length);
    let b = &ends.boundary;
    let norm = ends.mass_per_length * integral
        + b.tip_mass * tip[0] * tip[0]
        + b.tip_inertia * tip[1] * tip[1];
    let sign = if (tip[0] < 0.0) == (k % 2 == 1) {
        -1.0
    } else {
        1.0
    };
    let scale = norm.sqrt().recip() * sign;
    for c in &mut s.coef {
        *c *= scale;
    }
    if !s.coef.iter().all(|c| c.is_finite()) {
        return Err(Error::Numerical(format!(
            "the grey-box mode {k} has no finite mass-normalised shape"
        )));
    }
    Ok(s)
}
