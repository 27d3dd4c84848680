//! Generates the C header from src/ffi.rs with cbindgen (pinned by Cargo.lock) and gives the
//! shared library a SONAME carrying the ABI version.

use std::path::PathBuf;

/// Must equal `ffi::RG_ABI_VERSION` (checked by a test).
const ABI_MAJOR: u32 = 1;

fn main() {
    let crate_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    println!("cargo:rerun-if-changed=src/ffi.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rustc-env=RG_ABI_MAJOR={ABI_MAJOR}");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libreactive_grasp.so.{ABI_MAJOR}");
    }
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml is valid");
    let header = crate_dir.join("../include/reactive_grasp.h");
    match cbindgen::Builder::new().with_crate(&crate_dir).with_config(config).generate() {
        // Writes only when the contents change, so the header's mtime stays put otherwise.
        Ok(bindings) => {
            bindings.write_to_file(&header);
        }
        Err(e) => panic!("cbindgen could not generate include/reactive_grasp.h: {e}"),
    }
}
