//! Links the `barchain` executable at a fixed address on Linux (`-no-pie`). As a
//! position-independent executable it carries ≈ 16 000 relative relocations (vtables and
//! string tables of its dependencies, wgpu's included) that the loader applies at every start,
//! touching ≈ 65 more pages before `main` — a tenth of a millisecond or more of every short
//! `flutter` run (issue 10). Only the binaries are affected; the library, tests and the Python
//! module are linked as before.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let linux_gnu = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") && std::env::var("CARGO_CFG_TARGET_ENV").as_deref() == Ok("gnu");
    if linux_gnu {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
