//! CantileverBeam's variable table, exactly as
//! `modelDescription/CantileverBeam/modelDescription.xml` declares it (a test checks every
//! entry). Names and value references shared with DynamicForceSensor are the sensor's,
//! so one parameter set (and one SSP parameter list) serves both.

use crate::force_sensor::variables::BOUNDARY_NAMES;
use dynfts_fmi::variable::{Variable, fixed, input, integer, output};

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
    /// `strain` \[1\].
    pub const STRAIN: u32 = 9;
    /// `force` \[N\].
    pub const FORCE: u32 = 10;
    /// `damping.model`.
    pub const DAMPING_MODEL: u32 = 21;
    /// `gauges`.
    pub const GAUGES: u32 = 24;
    /// `moment` \[N.m\].
    pub const MOMENT: u32 = 26;
    /// `tipDeflection` \[m\].
    pub const TIP_DEFLECTION: u32 = 29;
    /// `tipSlope` \[1\].
    pub const TIP_SLOPE: u32 = 30;
    /// `input.hold`.
    pub const INPUT_HOLD: u32 = 31;
    /// `beam.clampRotationCompliance` .. `beam.tipInertia`: the sensor's 32..35.
    pub const BEAM_BOUNDARY: u32 = 32;
    /// damping.ratio\[k\] is DAMPING_RATIO + k - 1.
    pub const DAMPING_RATIO: u32 = 400;
    /// gaugeK.position is GAUGE_BLOCK + 10 (K - 2), then .strainPerCurvature and .strain.
    pub const GAUGE_BLOCK: u32 = 900;
}

/// Every variable, sorted by value reference.
pub static VARIABLES: [Variable; 40] = [
    fixed("beam.length", vr::BEAM_LENGTH),
    fixed("beam.EI", vr::BEAM_EI),
    fixed("beam.massPerLength", vr::BEAM_MASS_PER_LENGTH),
    fixed("beam.damping", vr::BEAM_DAMPING),
    fixed("gauge.position", vr::GAUGE_POSITION),
    fixed("gauge.strainPerCurvature", vr::GAUGE_STRAIN_PER_CURVATURE),
    integer("modes", vr::MODES),
    output("strain", vr::STRAIN),
    input("force", vr::FORCE),
    integer("damping.model", vr::DAMPING_MODEL),
    integer("gauges", vr::GAUGES),
    input("moment", vr::MOMENT),
    output("tipDeflection", vr::TIP_DEFLECTION),
    output("tipSlope", vr::TIP_SLOPE),
    integer("input.hold", vr::INPUT_HOLD),
    fixed(BOUNDARY_NAMES[0], vr::BEAM_BOUNDARY),
    fixed(BOUNDARY_NAMES[1], vr::BEAM_BOUNDARY + 1),
    fixed(BOUNDARY_NAMES[2], vr::BEAM_BOUNDARY + 2),
    fixed(BOUNDARY_NAMES[3], vr::BEAM_BOUNDARY + 3),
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
    fixed("gauge2.position", 900),
    fixed("gauge2.strainPerCurvature", 901),
    output("gauge2.strain", 902),
    fixed("gauge3.position", 910),
    fixed("gauge3.strainPerCurvature", 911),
    output("gauge3.strain", 912),
    fixed("gauge4.position", 920),
    fixed("gauge4.strainPerCurvature", 921),
    output("gauge4.strain", 922),
];
