//! The CantileverBeam FMU binary: exports the 34 FMI 2.0 Co-Simulation entry points for
//! [`dynfts::beam_fmu::CantileverBeamFmu`]. Packaged by `cargo run -p fmu_build`.

dynfts::fmi2_functions!(dynfts::beam_fmu::CantileverBeamFmu);
