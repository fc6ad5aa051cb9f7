//! CantileverBeam's FMI 3.0 variables, exactly as `modelDescription/CantileverBeam/fmi3/modelDescription.xml` declares them (a test
//! checks every entry, and that each FMI 2.0 scalar is the element of exactly one of them):
//! the same scalars as the FMI 2.0 table, with the gauges' as arrays sized by the
//! structural parameter `gauges` and the per-mode ones as arrays of 12.

use crate::force_sensor::variables3::BOUNDARY3;
use dynfts_fmi::fmi3::{Shape, TIME, Type, Variable, var};
use dynfts_fmi::variable::{Causality, Variability};

/// `gauges`, whose value sizes the gauges' arrays.
const GAUGES: Shape = Shape::Structural(24);

/// Each value reference's place in [`VARIABLES3`] (the step's lookups in O(1)).
pub static INDEX3: [u8; dynfts_fmi::fmi3::INDEXED] = dynfts_fmi::fmi3::index(&VARIABLES3);

/// Every FMI 3.0 variable, sorted by value reference.
pub static VARIABLES3: [Variable; 21] = [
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
        "strain",
        9,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        GAUGES,
        &[9, 902, 912, 922],
    ),
    var(
        "force",
        10,
        Type::Float64,
        Causality::Input,
        Variability::Continuous,
        Shape::Scalar,
        &[10],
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
        "gauges",
        24,
        Type::UInt64,
        Causality::StructuralParameter,
        Variability::Fixed,
        Shape::Scalar,
        &[24],
    ),
    var(
        "moment",
        26,
        Type::Float64,
        Causality::Input,
        Variability::Continuous,
        Shape::Scalar,
        &[26],
    ),
    var(
        "tipDeflection",
        29,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[29],
    ),
    var(
        "tipSlope",
        30,
        Type::Float64,
        Causality::Output,
        Variability::Continuous,
        Shape::Scalar,
        &[30],
    ),
    var(
        "input.hold",
        31,
        Type::Int32,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Scalar,
        &[31],
    ),
    BOUNDARY3[0],
    BOUNDARY3[1],
    BOUNDARY3[2],
    BOUNDARY3[3],
    var(
        "damping.ratio",
        400,
        Type::Float64,
        Causality::Parameter,
        Variability::Fixed,
        Shape::Fixed,
        &[400, 401, 402, 403, 404, 405, 406, 407, 408, 409, 410, 411],
    ),
];
