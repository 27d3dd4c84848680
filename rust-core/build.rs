//! Gives the shared library a SONAME carrying the ABI version. (The C header is not written
//! by the build: `cargo run -p rg-header -- --write` regenerates it, `--check` compares it.)

/// Must equal `ffi::RG_ABI_VERSION` (checked by a test).
const ABI_MAJOR: u32 = 2;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-env=RG_ABI_MAJOR={ABI_MAJOR}");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libreactive_grasp.so.{ABI_MAJOR}");
    }
}
