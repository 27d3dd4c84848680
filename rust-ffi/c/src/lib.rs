//! `libreactive_grasp`: the C library. Every type and export is `reactive_grasp_ffi`'s (the C
//! ABI crate); this crate only links them into a shared (SONAME `libreactive_grasp.so.<ABI>`,
//! see build.rs) and a static library under the name C callers link with.

pub use reactive_grasp_ffi::*;

// The SONAME's number is the ABI version the exports report.
const _: () = assert!(const_parse(env!("RG_ABI_MAJOR")) == RG_ABI_VERSION);

const fn const_parse(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut v = 0;
    let mut i = 0;
    while i < b.len() {
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}
