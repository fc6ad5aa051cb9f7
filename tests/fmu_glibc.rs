//! Every shipped FMU binary loads on glibc 2.17 (manylinux2014: RHEL 7 and later, Ubuntu
//! 14.04 and later): `objdump -T` lists no symbol version above GLIBC_2.17. fmu_build
//! builds them with cargo-zigbuild and Zig, which the test command installs.

mod fmu_support;

/// The glibc versions `objdump -T` names in `so`, as (major, minor).
fn glibc_versions(so: &std::path::Path) -> Vec<(u32, u32)> {
    let out = std::process::Command::new("objdump")
        .arg("-T")
        .arg(so)
        .output()
        .expect("objdump (binutils) runs");
    assert!(out.status.success(), "objdump -T {}", so.display());
    let text = String::from_utf8_lossy(&out.stdout);
    let mut versions: Vec<(u32, u32)> = text
        .split_whitespace()
        .filter_map(|w| w.trim_start_matches('(').strip_prefix("GLIBC_"))
        .filter_map(|v| {
            let v = v.trim_end_matches(')');
            let mut parts = v.split('.').map(|p| p.parse::<u32>());
            Some((parts.next()?.ok()?, parts.next().unwrap_or(Ok(0)).ok()?))
        })
        .collect();
    versions.sort();
    versions.dedup();
    versions
}

#[test]
fn no_shipped_binary_needs_a_glibc_above_2_17() {
    // Each model's FMI 2.0 archive and its FMI 3.0 one (binaries/x86_64-linux).
    let archives = ["DynamicForceSensor", "CantileverBeam"]
        .into_iter()
        .flat_map(|m| {
            [
                (m, fmu_support::packaged(m)),
                (m, fmu_support::packaged3(m)),
            ]
        });
    for (model, so) in archives {
        let versions = glibc_versions(&so);
        // It links glibc at all (so the parse can fail), and nothing newer than 2.17.
        assert!(
            !versions.is_empty(),
            "{model}: no GLIBC_ symbol versions read"
        );
        let newest = versions.last().copied().unwrap();
        assert!(
            newest <= (2, 17),
            "{model}.so needs GLIBC_{}.{} (all: {versions:?}): build it with cargo-zigbuild \
             and Zig (cargo install --locked cargo-zigbuild; .venv/bin/pip install ziglang)",
            newest.0,
            newest.1
        );
    }
}

#[test]
fn the_parse_reads_a_binary_built_here() {
    // The test binary itself links this machine's glibc (2.34 or newer for Rust's std).
    let me = std::env::current_exe().unwrap();
    let versions = glibc_versions(&me);
    assert!(versions.last().copied().unwrap() > (2, 17), "{versions:?}");
}
