//! The CantileverBeam FMU binary: exports the 34 FMI 2.0 Co-Simulation entry points for
//! [`dynfts_fmu::cantilever_beam::CantileverBeamFmu`]. Packaged by `cargo run -p fmu_build`.

dynfts_fmi::fmi2_functions!(dynfts_fmu::cantilever_beam::CantileverBeamFmu);
