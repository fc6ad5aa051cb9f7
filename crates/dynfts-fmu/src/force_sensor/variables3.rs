//! DynamicForceSensor's FMI 3.0 variables, exactly as `modelDescription/DynamicForceSensor/fmi3/modelDescription.xml` declares them (a test
//! checks every entry, and that each FMI 2.0 scalar is the element of exactly one of them):
//! the same scalars as the FMI 2.0 table, with the gauges' as arrays sized by the
//! structural parameter `gauges` and the per-mode ones as arrays of 12.

use super::variables::BOUNDARY_NAMES;
use dynfts_fmi::fmi3::{
    Shape, TIME, Type, Variable, calculated, continuous_array, local, output, parameter,
    parameter_array, scalar,
};
use dynfts_fmi::variable::{Causality, Variability};

/// `gauges`, whose value sizes the gauges' arrays.
const GAUGES: Shape = Shape::Structural(24);

/// Each value reference's place in [`VARIABLES3`], built at compile time (which checks
/// the table); [`index`] gives the same places by formula, with no table to load.
pub static INDEX3: [u8; dynfts_fmi::fmi3::INDEXED] = dynfts_fmi::fmi3::index(&VARIABLES3);

/// Position of value reference `r` in [`VARIABLES3`]: time and the scalars 1..=30 at
/// their own value reference, 32..=35 one before it, then the arrays at 100, 200, ...,
/// 700, and the experimental model's further gauges (930, 950 and 970, each with its
/// residual at + 12) and moment (990, 1000) (a test checks this against [`INDEX3`]).
#[inline]
pub fn index(r: u32) -> Option<usize> {
    match r {
        0..=30 => Some(r as usize),
        32..=35 => Some(r as usize - 1),
        100 | 200 | 300 | 400 | 500 | 600 | 700 => Some(34 + (r / 100) as usize),
        930 | 942 | 950 | 962 | 970 | 982 => {
            Some(42 + ((r - 930) / 20 * 2 + (r - 930) % 20 / 12) as usize)
        }
        990 => Some(48),
        1000 => Some(49),
        _ => None,
    }
}

/// The grey-box ends, Float64 fixed parameters at 32..35 (CantileverBeam's too), each
/// the FMI 2.0 scalar of its value reference.
pub const BOUNDARY3: [Variable; 4] = [
    parameter(BOUNDARY_NAMES[0], &[32], Type::Float64),
    parameter(BOUNDARY_NAMES[1], &[33], Type::Float64),
    parameter(BOUNDARY_NAMES[2], &[34], Type::Float64),
    parameter(BOUNDARY_NAMES[3], &[35], Type::Float64),
];

/// The beam, the gauges' positions and factors, and N: value references 1..7, the same
/// in CantileverBeam.
pub const BEAM3: [Variable; 7] = [
    parameter("beam.length", &[1], Type::Float64),
    parameter("beam.EI", &[2], Type::Float64),
    parameter("beam.massPerLength", &[3], Type::Float64),
    parameter("beam.damping", &[4], Type::Float64),
    parameter_array("gauge.position", 5, GAUGES, &[5, 900, 910, 920]),
    parameter_array("gauge.strainPerCurvature", 6, GAUGES, &[6, 901, 911, 921]),
    parameter("modes", &[7], Type::Int32),
];

/// Every FMI 3.0 variable, sorted by value reference.
pub static VARIABLES3: [Variable; 50] = [
    TIME,
    BEAM3[0],
    BEAM3[1],
    BEAM3[2],
    BEAM3[3],
    BEAM3[4],
    BEAM3[5],
    BEAM3[6],
    scalar(
        "alpha",
        &[8],
        Type::Float64,
        Causality::Parameter,
        Variability::Tunable,
    ),
    continuous_array("strain", 9, Causality::Input, GAUGES, &[9, 902, 912, 922]),
    output("force", &[10]),
    output("forceQuasiStatic", &[11]),
    calculated("design.sigmaMin", &[12], Type::Float64),
    calculated("design.minimumPhase", &[13], Type::Boolean),
    calculated("design.firstNaturalFrequency", &[14], Type::Float64),
    parameter("alphaAuto", &[15], Type::Boolean),
    parameter("gauge.noiseStd", &[16], Type::Float64),
    parameter("estimator", &[17], Type::Int32),
    parameter("kalman.forceRateStd", &[18], Type::Float64),
    parameter("kalman.lag", &[19], Type::Int32),
    calculated("estimator.delaySamples", &[20], Type::Int32),
    parameter("damping.model", &[21], Type::Int32),
    parameter("model.kind", &[22], Type::Int32),
    parameter("modal.staticResidual", &[23], Type::Float64),
    scalar(
        "gauges",
        &[24],
        Type::UInt64,
        Causality::StructuralParameter,
        Variability::Fixed,
    ),
    parameter("loads", &[25], Type::Int32),
    output("moment", &[26]),
    output("momentQuasiStatic", &[27]),
    parameter("kalman.momentRateStd", &[28], Type::Float64),
    output("forceStd", &[29]),
    output("momentStd", &[30]),
    BOUNDARY3[0],
    BOUNDARY3[1],
    BOUNDARY3[2],
    BOUNDARY3[3],
    continuous_array(
        "estimator.q",
        100,
        Causality::Local,
        Shape::Fixed,
        &[100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111],
    ),
    continuous_array(
        "estimator.qdot",
        200,
        Causality::Local,
        Shape::Fixed,
        &[200, 201, 202, 203, 204, 205, 206, 207, 208, 209, 210, 211],
    ),
    local("alphaActive", &[300]),
    parameter_array(
        "damping.ratio",
        400,
        Shape::Fixed,
        &[400, 401, 402, 403, 404, 405, 406, 407, 408, 409, 410, 411],
    ),
    parameter_array(
        "modal.frequency",
        500,
        Shape::Fixed,
        &[500, 501, 502, 503, 504, 505, 506, 507, 508, 509, 510, 511],
    ),
    parameter_array(
        "modal.dampingRatio",
        600,
        Shape::Fixed,
        &[600, 601, 602, 603, 604, 605, 606, 607, 608, 609, 610, 611],
    ),
    parameter_array(
        "modal.staticGain",
        700,
        Shape::Fixed,
        &[700, 701, 702, 703, 704, 705, 706, 707, 708, 709, 710, 711],
    ),
    parameter_array(
        "gauge2.modal.staticGain",
        930,
        Shape::Fixed,
        &[930, 931, 932, 933, 934, 935, 936, 937, 938, 939, 940, 941],
    ),
    parameter("gauge2.modal.staticResidual", &[942], Type::Float64),
    parameter_array(
        "gauge3.modal.staticGain",
        950,
        Shape::Fixed,
        &[950, 951, 952, 953, 954, 955, 956, 957, 958, 959, 960, 961],
    ),
    parameter("gauge3.modal.staticResidual", &[962], Type::Float64),
    parameter_array(
        "gauge4.modal.staticGain",
        970,
        Shape::Fixed,
        &[970, 971, 972, 973, 974, 975, 976, 977, 978, 979, 980, 981],
    ),
    parameter("gauge4.modal.staticResidual", &[982], Type::Float64),
    parameter_array("modal.momentStaticGain", 990, GAUGES, &[990, 943, 963, 983]),
    parameter_array(
        "modal.slopePerDeflection",
        1000,
        Shape::Fixed,
        &[
            1000, 1001, 1002, 1003, 1004, 1005, 1006, 1007, 1008, 1009, 1010, 1011,
        ],
    ),
];

#[cfg(test)]
mod tests {
    #[test]
    fn the_formula_is_the_table_index() {
        for r in 0..dynfts_fmi::fmi3::INDEXED as u32 {
            assert_eq!(
                super::index(r),
                dynfts_fmi::fmi3::position(&super::INDEX3, r),
                "value reference {r}"
            );
        }
    }
}
