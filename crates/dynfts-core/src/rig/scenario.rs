//! The test forces of Sections 5 and 6: F1, F2 and the hammer train.

use super::noise::Gaussian;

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

    /// What the scenario is, in a phrase for help texts.
    pub fn description(self) -> &'static str {
        match self {
            Scenario::F1 => "the paper's F1: continuous, piecewise linear, with kinks",
            Scenario::F2 => "the paper's F2: a rectangular pulse, with jumps",
            Scenario::Hammer => "a train of half-sine impacts, the paper's experiment",
        }
    }

    /// The force \[N\] at time t \[s\]. Times scale with the beam's first natural period
    /// T1 \[s\], so each scenario excites any beam alike; `amplitude` \[N\] is the peak.
    ///
    /// - F1: 0 until 0.25 T1, ramp to 1 at T1, hold to 2 T1, ramp to -0.5 at 2.5 T1,
    ///   back to 0 at 3.5 T1.
    /// - F2: 1 on [0.5 T1, 2.5 T1), else 0.
    /// - Hammer: the seed's experiment, a train of [`HAMMER_IMPACTS`] half-sine impacts
    ///   (see [`hammer_impact`]).
    ///
    /// ```
    /// use dynfts_core::rig::Scenario;
    /// let t1 = 0.02; // [s]
    /// assert_eq!(Scenario::F2.force(0.4 * t1, t1, 3.0), 0.0);
    /// assert_eq!(Scenario::F2.force(0.5 * t1, t1, 3.0), 3.0); // the jump
    /// assert_eq!(Scenario::F1.force(1.5 * t1, t1, 3.0), 3.0); // F1's plateau
    /// assert_eq!(Scenario::from_name("hammer"), Some(Scenario::Hammer));
    /// ```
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
/// Time before the first impact \[T1\].
pub const HAMMER_LEAD: f64 = 0.5;
/// Time between impact starts \[T1\] (10 T1 = 0.245 s on the steel beam).
pub const HAMMER_SPACING: f64 = 10.0;
/// Pulse widths \[s\] on the steel beam: three in each of the bands 0.5-1, 1-2 and 2-5 ms.
const HAMMER_WIDTHS_ON_STEEL: [f64; HAMMER_IMPACTS] = [
    0.0006, 0.0025, 0.0012, 0.0008, 0.0040, 0.0016, 0.0010, 0.0030, 0.0019,
];

/// One impact of the hammer train, in units of T1 and of the scenario's amplitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// Start \[T1\].
    pub start: f64,
    /// Half-sine width \[T1\].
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
