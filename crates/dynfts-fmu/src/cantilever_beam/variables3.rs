//! CantileverBeam's FMI 3.0 variables, exactly as `modelDescription/CantileverBeam/fmi3/modelDescription.xml` declares them (a test
//! checks every entry, and that each FMI 2.0 scalar is the element of exactly one of them):
//! the same scalars as the FMI 2.0 table, with the gauges' as arrays sized by the
//! structural parameter `gauges` and the per-mode ones as arrays of 12.

use crate::force_sensor::variables3::{BEAM3, BOUNDARY3};
use dynfts_fmi::fmi3::{
    Shape, TIME, Type, Variable, continuous_array, input, output, parameter, parameter_array,
    scalar,
};
use dynfts_fmi::variable::{Causality, Variability};

/// `gauges`, whose value sizes the gauges' arrays.
const GAUGES: Shape = Shape::Structural(24);

/// Each value reference's place in [`VARIABLES3`] (the step's lookups in O(1)).
pub static INDEX3: [u8; dynfts_fmi::fmi3::INDEXED] = dynfts_fmi::fmi3::index(&VARIABLES3);

/// Every FMI 3.0 variable, sorted by value reference.
pub static VARIABLES3: [Variable; 21] = [
    TIME,
    BEAM3[0],
    BEAM3[1],
    BEAM3[2],
    BEAM3[3],
    BEAM3[4],
    BEAM3[5],
    BEAM3[6],
    continuous_array("strain", 9, Causality::Output, GAUGES, &[9, 902, 912, 922]),
    input("force", &[10]),
    parameter("damping.model", &[21], Type::Int32),
    scalar(
        "gauges",
        &[24],
        Type::UInt64,
        Causality::StructuralParameter,
        Variability::Fixed,
    ),
    input("moment", &[26]),
    output("tipDeflection", &[29]),
    output("tipSlope", &[30]),
    parameter("input.hold", &[31], Type::Int32),
    BOUNDARY3[0],
    BOUNDARY3[1],
    BOUNDARY3[2],
    BOUNDARY3[3],
    parameter_array(
        "damping.ratio",
        400,
        Shape::Fixed,
        &[400, 401, 402, 403, 404, 405, 406, 407, 408, 409, 410, 411],
    ),
];
