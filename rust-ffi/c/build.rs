//! Gives the shared library a SONAME carrying the ABI version, read from its one definition,
//! `RG_ABI_VERSION` in rust-ffi/src/lib.rs. (The C header is not written by the build:
//! `cargo run -p rg-header -- --write` regenerates it, `--check` compares it.)

fn main() {
    let source = "../src/lib.rs";
    println!("cargo:rerun-if-changed={source}");
    let text = std::fs::read_to_string(source).expect("rust-ffi/src/lib.rs");
    let major: u32 = text
        .lines()
        .find_map(|l| l.strip_prefix("pub const RG_ABI_VERSION: u32 = "))
        .and_then(|v| v.trim_end_matches(';').parse().ok())
        .expect("rust-ffi/src/lib.rs defines `pub const RG_ABI_VERSION: u32 = <n>;`");
    println!("cargo:rustc-env=RG_ABI_MAJOR={major}");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libreactive_grasp.so.{major}");
    }
}
