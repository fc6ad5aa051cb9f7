//! DynamicForceSensor's FMI 3.0 variables, exactly as `modelDescription/DynamicForceSensor/fmi3/modelDescription.xml` declares them (a test
//! checks every entry, and that each FMI 2.0 scalar is the element of exactly one of them):
//! the same scalars as the FMI 2.0 table, with the gauges' as arrays sized by the
//! structural parameter `gauges` and the per-mode ones as arrays of 12.

use super::variables::BOUNDARY_NAMES;
use dynfts_fmi::fmi3::{Shape, TIME, Type, Variable, var};
use dynfts_fmi::variable::{Causality, Variability};

/// `gauges`, whose value sizes the gauges' arrays.
const GAUGES: Shape = Shape::Structural(24);

/// Each value reference's place in [`VARIABLES3`], built at compile time (which checks
/// the table); [`index`] gives the same places by formula, with no table to load.
pub static INDEX3: [u8; dynfts_fmi::fmi3::INDEXED] = dynfts_fmi::fmi3::index(&VARIABLES3);

/// Position of value reference `r` in [`VARIABLES3`]: time and the scalars 1..=30 at
/// their own value reference, 32..=35 one before it, then the arrays at 100, 200, ...,
/// 700 (a test checks this against [`INDEX3`]).
#[inline]
pub fn index(r: u32) -> Option<usize> {
    match r {
        0..=30 => Some(r as usize),
        32..=35 => Some(r as usize - 1),
        100 | 200 | 300 | 400 | 500 | 600 | 700 => Some(34 + (r / 100) as usize),
        _ => None,
    }
}

/// The grey-box ends, Float64 fixed parameters at 32..35 (CantileverBeam's too), each
/// the FMI 2.0 scalar of its value reference.
pub const BOUNDARY3: [Variable; 4] = [
    end(BOUNDARY_NAMES[0], 32, &[32]),
    end(BOUNDARY_NAMES[1], 33, &[33]),
    end(BOUNDARY_NAMES[2], 34, &[34]),
    end(BOUNDARY_NAMES[3], 35, &[35]),
];

const fn end(name: &'static str, vr: u32, elements: &'static [u32]) -> Variable {
    var(
        name,
        vr,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        elements,
    )
}

/// Every FMI 3.0 variable, sorted by value reference.
pub static VARIABLES3: [Variable; 42] = [
    TIME,
    var(
        "beam.length",
        1,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[1],
    ),
    var(
        "beam.EI",
        2,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[2],
    ),
    var(
        "beam.massPerLength",
        3,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[3],
    ),
    var(
        "beam.damping",
        4,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[4],
    ),
    var(
        "gauge.position",
        5,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        GAUGES,
        &[5, 900, 910, 920],
    ),
    var(
        "gauge.strainPerCurvature",
        6,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        GAUGES,
        &[6, 901, 911, 921],
    ),
    var(
        "modes",
        7,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[7],
    ),
    var(
        "alpha",
        8,
        Type::Float64,
        Causality::Parameter,
        Variability::Tunable,
        Shape::Scalar,
        &[8],
    ),
    var(
        "strain",
        9,
        Type::Float64,
        Causality::Input,
        Variability::Continuous,
        GAUGES,
        &[9, 902, 912, 922],
    ),
    var(
        "force",
        10,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[10],
    ),
    var(
        "forceQuasiStatic",
        11,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[11],
    ),
    var(
        "design.sigmaMin",
        12,
        Type::Float64,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[12],
    ),
    var(
        "design.minimumPhase",
        13,
        Type::Boolean,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[13],
    ),
    var(
        "design.firstNaturalFrequency",
        14,
        Type::Float64,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[14],
    ),
    var(
        "alphaAuto",
        15,
        Type::Boolean,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[15],
    ),
    var(
        "gauge.noiseStd",
        16,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[16],
    ),
    var(
        "estimator",
        17,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[17],
    ),
    var(
        "kalman.forceRateStd",
        18,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[18],
    ),
    var(
        "kalman.lag",
        19,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[19],
    ),
    var(
        "estimator.delaySamples",
        20,
        Type::Int32,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[20],
    ),
    var(
        "damping.model",
        21,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[21],
    ),
    var(
        "model.kind",
        22,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[22],
    ),
    var(
        "modal.staticResidual",
        23,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[23],
    ),
    var(
        "gauges",
        24,
        Type::UInt64,
        Causality::StructuralParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[24],
    ),
    var(
        "loads",
        25,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[25],
    ),
    var(
        "moment",
        26,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[26],
    ),
    var(
        "momentQuasiStatic",
        27,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[27],
    ),
    var(
        "kalman.momentRateStd",
        28,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[28],
    ),
    var(
        "forceStd",
        29,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[29],
    ),
    var(
        "momentStd",
        30,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[30],
    ),
    BOUNDARY3[0],
    BOUNDARY3[1],
    BOUNDARY3[2],
    BOUNDARY3[3],
    var(
        "estimator.q",
        100,
        Type::Float64,
        Causality::Local,
        Variability::Continuous,
        Shape::Fixed,
        &[100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111],
    ),
    var(
        "estimator.qdot",
        200,
        Type::Float64,
        Causality::Local,
        Variability::Continuous,
        Shape::Fixed,
        &[200, 201, 202, 203, 204, 205, 206, 207, 208, 209, 210, 211],
    ),
    var(
        "alphaActive",
        300,
        Type::Float64,
        Causality::Local,
        Variability::Continuous,
        Shape::Scalar,
        &[300],
    ),
    var(
        "damping.ratio",
        400,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Fixed,
        &[400, 401, 402, 403, 404, 405, 406, 407, 408, 409, 410, 411],
    ),
    var(
        "modal.frequency",
        500,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Fixed,
        &[500, 501, 502, 503, 504, 505, 506, 507, 508, 509, 510, 511],
    ),
    var(
        "modal.dampingRatio",
        600,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Fixed,
        &[600, 601, 602, 603, 604, 605, 606, 607, 608, 609, 610, 611],
    ),
    var(
        "modal.staticGain",
        700,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Fixed,
        &[700, 701, 702, 703, 704, 705, 706, 707, 708, 709, 710, 711],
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
