//! DynamicForceSensor's variable table: value references, names, types, causalities and
//! variabilities, exactly as `modelDescription/DynamicForceSensor/modelDescription.xml` declares them (a
//! test checks every entry).

use dynfts_fmi::variable::{Causality, Kind, Variability, Variable, fixed, local, var};

/// The beam's parameters, in [`dynfts_core::beam::Beam`]'s field order (both FMUs' names).
pub const BEAM_NAMES: [&str; 4] = [
    "beam.length",
    "beam.EI",
    "beam.massPerLength",
    "beam.damping",
];

/// The beam's grey-box ends, in [`dynfts_core::beam::Boundary`]'s field order (0: a rigid
/// clamp, a free tip).
pub const BOUNDARY_NAMES: [&str; 4] = [
    "beam.clampRotationCompliance",
    "beam.clampTranslationCompliance",
    "beam.tipMass",
    "beam.tipInertia",
];

/// Value references.
pub mod vr {
    /// `beam.length` \[m\].
    pub const BEAM_LENGTH: u32 = 1;
    /// `beam.EI` \[N.m2\].
    pub const BEAM_EI: u32 = 2;
    /// `beam.massPerLength` \[kg/m\].
    pub const BEAM_MASS_PER_LENGTH: u32 = 3;
    /// `beam.damping` \[N.m2.s\].
    pub const BEAM_DAMPING: u32 = 4;
    /// `gauge.position` \[m\].
    pub const GAUGE_POSITION: u32 = 5;
    /// `gauge.strainPerCurvature` \[m\].
    pub const GAUGE_STRAIN_PER_CURVATURE: u32 = 6;
    /// `modes`.
    pub const MODES: u32 = 7;
    /// `alpha` \[1\].
    pub const ALPHA: u32 = 8;
    /// `strain` \[1\].
    pub const STRAIN: u32 = 9;
    /// `force` \[N\].
    pub const FORCE: u32 = 10;
    /// `forceQuasiStatic` \[N\].
    pub const FORCE_QUASI_STATIC: u32 = 11;
    /// `design.sigmaMin`.
    pub const SIGMA_MIN: u32 = 12;
    /// `design.minimumPhase`.
    pub const MINIMUM_PHASE: u32 = 13;
    /// `design.firstNaturalFrequency` \[Hz\].
    pub const FIRST_NATURAL_FREQUENCY: u32 = 14;
    /// `alphaAuto`.
    pub const ALPHA_AUTO: u32 = 15;
    /// `gauge.noiseStd` \[1\].
    pub const GAUGE_NOISE_STD: u32 = 16;
    /// `estimator`.
    pub const ESTIMATOR: u32 = 17;
    /// `kalman.forceRateStd` \[N/s\].
    pub const KALMAN_FORCE_RATE_STD: u32 = 18;
    /// `kalman.lag`.
    pub const KALMAN_LAG: u32 = 19;
    /// `estimator.delaySamples`.
    pub const DELAY_SAMPLES: u32 = 20;
    /// `damping.model`.
    pub const DAMPING_MODEL: u32 = 21;
    /// `model.kind`.
    pub const MODEL_KIND: u32 = 22;
    /// `modal.staticResidual` \[1/N\].
    pub const MODAL_STATIC_RESIDUAL: u32 = 23;
    /// `gauges`.
    pub const GAUGES: u32 = 24;
    /// `loads`.
    pub const LOADS: u32 = 25;
    /// `moment` \[N.m\].
    pub const MOMENT: u32 = 26;
    /// `momentQuasiStatic` \[N.m\].
    pub const MOMENT_QUASI_STATIC: u32 = 27;
    /// `kalman.momentRateStd` \[N.m/s\].
    pub const KALMAN_MOMENT_RATE_STD: u32 = 28;
    /// `forceStd` \[N\].
    pub const FORCE_STD: u32 = 29;
    /// `momentStd` \[N.m\].
    pub const MOMENT_STD: u32 = 30;
    /// `beam.clampRotationCompliance` \[rad/(N.m)\], then `.clampTranslationCompliance`
    /// \[m/N\], `.tipMass` \[kg\] and `.tipInertia` \[kg.m2\] (31 is CantileverBeam's
    /// `input.hold`, which shares this numbering).
    pub const BEAM_BOUNDARY: u32 = 32;
    /// gaugeK.position is GAUGE_BLOCK + 10 (K - 2), then .strainPerCurvature and .strain.
    pub const GAUGE_BLOCK: u32 = 900;
    /// damping.ratio\[k\] is DAMPING_RATIO + k - 1.
    pub const DAMPING_RATIO: u32 = 400;
    /// modal.frequency\[k\] is MODAL_FREQUENCY + k - 1.
    pub const MODAL_FREQUENCY: u32 = 500;
    /// modal.dampingRatio\[k\] is MODAL_DAMPING_RATIO + k - 1.
    pub const MODAL_DAMPING_RATIO: u32 = 600;
    /// modal.staticGain\[k\] is MODAL_STATIC_GAIN + k - 1.
    pub const MODAL_STATIC_GAIN: u32 = 700;
    /// After the modal coordinates, so their positions in a logged group stay put.
    pub const ALPHA_ACTIVE: u32 = 300;
    /// gaugeK.modal.staticGain\[k\] is MODAL_GAUGE_BLOCK + 20 (K - 2) + k - 1, then
    /// gaugeK.modal.staticResidual at + 12 and gaugeK.modal.momentStaticGain at + 13.
    pub const MODAL_GAUGE_BLOCK: u32 = 930;
    /// `modal.momentStaticGain`: gauge 1's static strain per N m of tip moment.
    pub const MODAL_MOMENT_STATIC_GAIN: u32 = 990;
    /// modal.slopePerDeflection\[k\] is MODAL_SLOPE_PER_DEFLECTION + k - 1.
    pub const MODAL_SLOPE_PER_DEFLECTION: u32 = 1000;
    /// estimator.q\[k\] is Q + k - 1.
    pub const Q: u32 = 100;
    /// estimator.qdot\[k\] is QDOT + k - 1.
    pub const QDOT: u32 = 200;
}

/// Every variable, sorted by value reference, as `modelDescription.xml` declares them.
pub static VARIABLES: [Variable; 171] = [
    fixed("beam.length", vr::BEAM_LENGTH),
    fixed("beam.EI", vr::BEAM_EI),
    fixed("beam.massPerLength", vr::BEAM_MASS_PER_LENGTH),
    fixed("beam.damping", vr::BEAM_DAMPING),
    fixed("gauge.position", vr::GAUGE_POSITION),
    fixed("gauge.strainPerCurvature", vr::GAUGE_STRAIN_PER_CURVATURE),
    var(
        "modes",
        vr::MODES,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "alpha",
        vr::ALPHA,
        Kind::Real,
        Causality::Parameter,
        Variability::Tunable,
    ),
    var(
        "strain",
        vr::STRAIN,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    ),
    var(
        "force",
        vr::FORCE,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "forceQuasiStatic",
        vr::FORCE_QUASI_STATIC,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "design.sigmaMin",
        vr::SIGMA_MIN,
        Kind::Real,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "design.minimumPhase",
        vr::MINIMUM_PHASE,
        Kind::Boolean,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "design.firstNaturalFrequency",
        vr::FIRST_NATURAL_FREQUENCY,
        Kind::Real,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "alphaAuto",
        vr::ALPHA_AUTO,
        Kind::Boolean,
        Causality::Parameter,
        Variability::Fixed,
    ),
    fixed("gauge.noiseStd", vr::GAUGE_NOISE_STD),
    var(
        "estimator",
        vr::ESTIMATOR,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    fixed("kalman.forceRateStd", vr::KALMAN_FORCE_RATE_STD),
    var(
        "kalman.lag",
        vr::KALMAN_LAG,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "estimator.delaySamples",
        vr::DELAY_SAMPLES,
        Kind::Integer,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "damping.model",
        vr::DAMPING_MODEL,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "model.kind",
        vr::MODEL_KIND,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    fixed("modal.staticResidual", vr::MODAL_STATIC_RESIDUAL),
    var(
        "gauges",
        vr::GAUGES,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "loads",
        vr::LOADS,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "moment",
        vr::MOMENT,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "momentQuasiStatic",
        vr::MOMENT_QUASI_STATIC,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    fixed("kalman.momentRateStd", vr::KALMAN_MOMENT_RATE_STD),
    var(
        "forceStd",
        vr::FORCE_STD,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "momentStd",
        vr::MOMENT_STD,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    fixed(BOUNDARY_NAMES[0], vr::BEAM_BOUNDARY),
    fixed(BOUNDARY_NAMES[1], vr::BEAM_BOUNDARY + 1),
    fixed(BOUNDARY_NAMES[2], vr::BEAM_BOUNDARY + 2),
    fixed(BOUNDARY_NAMES[3], vr::BEAM_BOUNDARY + 3),
    local("estimator.q[1]", 100),
    local("estimator.q[2]", 101),
    local("estimator.q[3]", 102),
    local("estimator.q[4]", 103),
    local("estimator.q[5]", 104),
    local("estimator.q[6]", 105),
    local("estimator.q[7]", 106),
    local("estimator.q[8]", 107),
    local("estimator.q[9]", 108),
    local("estimator.q[10]", 109),
    local("estimator.q[11]", 110),
    local("estimator.q[12]", 111),
    local("estimator.qdot[1]", 200),
    local("estimator.qdot[2]", 201),
    local("estimator.qdot[3]", 202),
    local("estimator.qdot[4]", 203),
    local("estimator.qdot[5]", 204),
    local("estimator.qdot[6]", 205),
    local("estimator.qdot[7]", 206),
    local("estimator.qdot[8]", 207),
    local("estimator.qdot[9]", 208),
    local("estimator.qdot[10]", 209),
    local("estimator.qdot[11]", 210),
    local("estimator.qdot[12]", 211),
    local("alphaActive", vr::ALPHA_ACTIVE),
    fixed("damping.ratio[1]", 400),
    fixed("damping.ratio[2]", 401),
    fixed("damping.ratio[3]", 402),
    fixed("damping.ratio[4]", 403),
    fixed("damping.ratio[5]", 404),
    fixed("damping.ratio[6]", 405),
    fixed("damping.ratio[7]", 406),
    fixed("damping.ratio[8]", 407),
    fixed("damping.ratio[9]", 408),
    fixed("damping.ratio[10]", 409),
    fixed("damping.ratio[11]", 410),
    fixed("damping.ratio[12]", 411),
    fixed("modal.frequency[1]", 500),
    fixed("modal.frequency[2]", 501),
    fixed("modal.frequency[3]", 502),
    fixed("modal.frequency[4]", 503),
    fixed("modal.frequency[5]", 504),
    fixed("modal.frequency[6]", 505),
    fixed("modal.frequency[7]", 506),
    fixed("modal.frequency[8]", 507),
    fixed("modal.frequency[9]", 508),
    fixed("modal.frequency[10]", 509),
    fixed("modal.frequency[11]", 510),
    fixed("modal.frequency[12]", 511),
    fixed("modal.dampingRatio[1]", 600),
    fixed("modal.dampingRatio[2]", 601),
    fixed("modal.dampingRatio[3]", 602),
    fixed("modal.dampingRatio[4]", 603),
    fixed("modal.dampingRatio[5]", 604),
    fixed("modal.dampingRatio[6]", 605),
    fixed("modal.dampingRatio[7]", 606),
    fixed("modal.dampingRatio[8]", 607),
    fixed("modal.dampingRatio[9]", 608),
    fixed("modal.dampingRatio[10]", 609),
    fixed("modal.dampingRatio[11]", 610),
    fixed("modal.dampingRatio[12]", 611),
    fixed("modal.staticGain[1]", 700),
    fixed("modal.staticGain[2]", 701),
    fixed("modal.staticGain[3]", 702),
    fixed("modal.staticGain[4]", 703),
    fixed("modal.staticGain[5]", 704),
    fixed("modal.staticGain[6]", 705),
    fixed("modal.staticGain[7]", 706),
    fixed("modal.staticGain[8]", 707),
    fixed("modal.staticGain[9]", 708),
    fixed("modal.staticGain[10]", 709),
    fixed("modal.staticGain[11]", 710),
    fixed("modal.staticGain[12]", 711),
    fixed("gauge2.position", 900),
    fixed("gauge2.strainPerCurvature", 901),
    var(
        "gauge2.strain",
        902,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    ),
    fixed("gauge3.position", 910),
    fixed("gauge3.strainPerCurvature", 911),
    var(
        "gauge3.strain",
        912,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    ),
    fixed("gauge4.position", 920),
    fixed("gauge4.strainPerCurvature", 921),
    var(
        "gauge4.strain",
        922,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    ),
    fixed("gauge2.modal.staticGain[1]", 930),
    fixed("gauge2.modal.staticGain[2]", 931),
    fixed("gauge2.modal.staticGain[3]", 932),
    fixed("gauge2.modal.staticGain[4]", 933),
    fixed("gauge2.modal.staticGain[5]", 934),
    fixed("gauge2.modal.staticGain[6]", 935),
    fixed("gauge2.modal.staticGain[7]", 936),
    fixed("gauge2.modal.staticGain[8]", 937),
    fixed("gauge2.modal.staticGain[9]", 938),
    fixed("gauge2.modal.staticGain[10]", 939),
    fixed("gauge2.modal.staticGain[11]", 940),
    fixed("gauge2.modal.staticGain[12]", 941),
    fixed("gauge2.modal.staticResidual", 942),
    fixed("gauge2.modal.momentStaticGain", 943),
    fixed("gauge3.modal.staticGain[1]", 950),
    fixed("gauge3.modal.staticGain[2]", 951),
    fixed("gauge3.modal.staticGain[3]", 952),
    fixed("gauge3.modal.staticGain[4]", 953),
    fixed("gauge3.modal.staticGain[5]", 954),
    fixed("gauge3.modal.staticGain[6]", 955),
    fixed("gauge3.modal.staticGain[7]", 956),
    fixed("gauge3.modal.staticGain[8]", 957),
    fixed("gauge3.modal.staticGain[9]", 958),
    fixed("gauge3.modal.staticGain[10]", 959),
    fixed("gauge3.modal.staticGain[11]", 960),
    fixed("gauge3.modal.staticGain[12]", 961),
    fixed("gauge3.modal.staticResidual", 962),
    fixed("gauge3.modal.momentStaticGain", 963),
    fixed("gauge4.modal.staticGain[1]", 970),
    fixed("gauge4.modal.staticGain[2]", 971),
    fixed("gauge4.modal.staticGain[3]", 972),
    fixed("gauge4.modal.staticGain[4]", 973),
    fixed("gauge4.modal.staticGain[5]", 974),
    fixed("gauge4.modal.staticGain[6]", 975),
    fixed("gauge4.modal.staticGain[7]", 976),
    fixed("gauge4.modal.staticGain[8]", 977),
    fixed("gauge4.modal.staticGain[9]", 978),
    fixed("gauge4.modal.staticGain[10]", 979),
    fixed("gauge4.modal.staticGain[11]", 980),
    fixed("gauge4.modal.staticGain[12]", 981),
    fixed("gauge4.modal.staticResidual", 982),
    fixed("gauge4.modal.momentStaticGain", 983),
    fixed("modal.momentStaticGain", vr::MODAL_MOMENT_STATIC_GAIN),
    fixed("modal.slopePerDeflection[1]", 1000),
    fixed("modal.slopePerDeflection[2]", 1001),
    fixed("modal.slopePerDeflection[3]", 1002),
    fixed("modal.slopePerDeflection[4]", 1003),
    fixed("modal.slopePerDeflection[5]", 1004),
    fixed("modal.slopePerDeflection[6]", 1005),
    fixed("modal.slopePerDeflection[7]", 1006),
    fixed("modal.slopePerDeflection[8]", 1007),
    fixed("modal.slopePerDeflection[9]", 1008),
    fixed("modal.slopePerDeflection[10]", 1009),
    fixed("modal.slopePerDeflection[11]", 1010),
    fixed("modal.slopePerDeflection[12]", 1011),
];

/// Position of value reference `r` in [`VARIABLES`]: 1..=30 and 32..=35, q[1..12] from
/// 100, qdot[1..12] from 200, alphaActive at 300, the four 12-entry parameter arrays from
/// 400, 500, 600 and 700, gauges 2..4 (three variables each) from 900, then the
/// experimental model's further gauges and moment (each further gauge's 12 static gains,
/// residual and moment gain from 930, 950 and 970, gauge 1's moment gain at 990 and the
/// slopes from 1000; a test checks the formula against the table).
#[inline]
pub fn index(r: u32) -> Option<usize> {
    match r {
        1..=30 => Some(r as usize - 1),
        32..=35 => Some(r as usize - 2),
        930..=983 if (r - 930) % 20 < 14 => {
            Some(116 + 14 * ((r - 930) / 20) as usize + ((r - 930) % 20) as usize)
        }
        990 => Some(158),
        1000..=1011 => Some(159 + (r - 1000) as usize),
        900..=922 if (r - 900) % 10 < 3 => {
            Some(107 + 3 * ((r - 900) / 10) as usize + (r % 10) as usize)
        }
        300 => Some(58),
        100..=711 if r % 100 < 12 => match r / 100 {
            1 | 2 => Some(34 + 12 * (r / 100 - 1) as usize + (r % 100) as usize),
            4..=7 => Some(59 + 12 * (r / 100 - 4) as usize + (r % 100) as usize),
            _ => None,
        },
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_formula_is_the_table_index() {
        for r in 0..2000 {
            assert_eq!(
                super::index(r),
                super::VARIABLES.iter().position(|v| v.vr == r),
                "value reference {r}"
            );
        }
    }
}
