//! Compiles the logger binary's C-variadic FMI logger shim. The object is linked into the
//! `dynfts` binary only, never into the FMU library.

fn main() {
    println!("cargo:rerun-if-changed=src/master/logger_shim.c");
    let objects = cc::Build::new()
        .file("src/master/logger_shim.c")
        .warnings(true)
        .cargo_metadata(false)
        .compile_intermediates();
    for o in objects {
        println!("cargo:rustc-link-arg-bins={}", o.display());
    }
}
