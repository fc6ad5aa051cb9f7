//! Compiles the logger's C-variadic FMI logger shim (src/import/logger_shim.c), which
//! the master hands to the FMUs it loads: Rust cannot define a C-variadic function on stable.
//! The FMU's own exports never reference it.

fn main() {
    println!("cargo:rerun-if-changed=src/import/logger_shim.c");
    cc::Build::new()
        .file("src/import/logger_shim.c")
        .warnings(true)
        .compile("dynfts_logger_shim");
}
