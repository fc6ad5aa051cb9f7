//! The DynamicForceSensor FMU binary: exports the 34 FMI 2.0 and the 75 FMI 3.0 Co-Simulation
//! entry points for [`dynfts_fmu::force_sensor::ForceSensorFmu`], one binary for both standards' archives.
//! Packaged by `cargo run -p fmu_build`.

/// FMI 2.0.
#[allow(non_snake_case)]
mod fmi2 {
    dynfts_fmi::fmi2_functions!(dynfts_fmu::force_sensor::ForceSensorFmu);
}

/// FMI 3.0.
#[allow(non_snake_case)]
mod fmi3 {
    dynfts_fmi::fmi3_functions!(dynfts_fmu::force_sensor::ForceSensorFmu);
}
