//! Writes or checks the C header `include/reactive_grasp.h`.
//!
//! ```text
//! cargo run -p rg-header -- --write   # regenerate the committed header
//! cargo run -p rg-header -- --check   # fail if the committed header is not the generated one
//! ```
//!
//! cbindgen (pinned by Cargo.lock) writes the functions and `#[repr(C)]` items of rust-ffi/src
//! (the ABI crate). What macros generate, which cbindgen cannot see, is written here from the
//! tables the core and the ABI crate export: the enums (the core's values,
//! [`reactive_grasp_ffi::ABI_ENUMS`]'s C names), the flag bits
//! ([`reactive_grasp::cycle::flags::ALL`]) and the configuration ([`reactive_grasp::config::PARAMS`]
//! and [`reactive_grasp_ffi::C_FIELDS`]: `rg_config` with a comment per field, and the
//! `RG_CONFIG_PARAMS` X-macro).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use reactive_grasp::config::{PARAMS, ParamKind, write_number};
use reactive_grasp::cycle::flags;
use reactive_grasp_ffi::{ABI_ENUMS, AbiEnumInfo, C_FIELDS, CEnum, FLAG_PREFIX};

/// A C comment line per documentation line, in cbindgen's style (`// text`).
fn comment(out: &mut String, indent: &str, lines: &[&str]) {
    for l in lines {
        let l = l.trim_end();
        let _ = writeln!(out, "{indent}//{l}");
    }
}

/// An enum exactly as cbindgen writes a `#[repr(i32)]` enum with this configuration.
fn c_enum(out: &mut String, e: &AbiEnumInfo) {
    comment(out, "", e.info.doc);
    let n = e.c_name;
    let _ = writeln!(out, "enum {n}");
    out.push_str("#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n  : int32_t\n");
    out.push_str("#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n {\n");
    for v in e.info.variants {
        comment(out, "    ", v.doc);
        let _ = writeln!(out, "    {} = {},", e.variant_c_name(v), v.value);
    }
    out.push_str("};\n#ifndef __cplusplus\n#if __STDC_VERSION__ >= 202311L\n");
    let _ = writeln!(out, "typedef enum {n} {n};\n#else\ntypedef int32_t {n};");
    out.push_str("#endif // __STDC_VERSION__ >= 202311L\n#endif // __cplusplus\n\n");
}

fn kind_name(kind: ParamKind) -> String {
    let value = i32::from(kind);
    ParamKind::ABI
        .info
        .variants
        .iter()
        .find(|v| v.value == value)
        .map_or("?".into(), |v| ParamKind::ABI.variant_c_name(v))
}

/// The C name of value `v` of the ABI enum `c_type`.
fn enum_value_name(c_type: &str, v: f64) -> String {
    ABI_ENUMS
        .iter()
        .find(|e| e.c_name == c_type)
        .and_then(|e| e.info.variants.iter().find(|x| f64::from(x.value) == v).map(|x| e.variant_c_name(x)))
        .unwrap_or_else(|| "?".into())
}

/// The bits of `rg_planner_output.flags`, one `#define` each.
fn c_flags(out: &mut String) {
    for f in flags::ALL {
        comment(out, "", f.doc);
        let _ = writeln!(out, "#define {FLAG_PREFIX}{} {}\n", f.name, f.value);
    }
}

/// `rg_config` and the X-macro over its fields, from the table.
fn c_config(out: &mut String) {
    out.push_str(
        "// The rg_config parameters in table order, for X-macros: X(field name, C type, rg_param_kind).\n\
         #define RG_CONFIG_PARAMS(X) \\\n",
    );
    for (k, (p, f)) in PARAMS.iter().zip(C_FIELDS).enumerate() {
        let end = if k + 1 == PARAMS.len() { "\n\n" } else { " \\\n" };
        let _ = write!(out, "    X({}, {}, {}){end}", p.info.name(), f.c_type, kind_name(p.info.kind));
    }
    out.push_str(
        "// Parameters of the planner and of the 1 kHz stream (one struct for both, so the two loops\n\
         // agree). Initialise with `rg_config_init`, which also sets `struct_size`; change fields\n\
         // (directly, or by name with `rg_config_set_param`, which checks the value); pass to\n\
         // `rg_controller_new` / `rg_interpolator_new`. Each field: what it is; its unit, default\n\
         // and valid range (the table `rg_config_param_info` returns; `rg_config_validate` also\n\
         // checks sample_period_s <= setpoint_period_s <= stale_after_s and d_min_m < d_max_m).\n\
         typedef struct rg_config {\n\
         \x20   // `sizeof(rg_config)` as the caller compiled it: checked against this library's.\n\
         \x20   size_t struct_size;\n",
    );
    for (p, f) in PARAMS.iter().zip(C_FIELDS) {
        let i = &p.info;
        let _ = writeln!(out, "    // {}", i.doc());
        out.push_str("    // ");
        if !i.unit().is_empty() {
            let _ = write!(out, "[{}], ", i.unit());
        }
        out.push_str("default ");
        match i.kind {
            ParamKind::Bool => out.push_str(if p.default_value() != 0.0 { "1" } else { "0" }),
            ParamKind::Enum => out.push_str(&enum_value_name(f.c_type, p.default_value())),
            _ => {
                let _ = write_number(out, p.default_value());
            }
        }
        if i.kind == ParamKind::Bool {
            out.push_str(", 0 or 1 (any other byte is refused)");
        } else {
            out.push_str(", range ");
            let _ = i.write_range(out);
        }
        let _ = writeln!(out, ".\n    {} {};", f.c_type, i.name());
    }
    out.push_str("} rg_config;");
}

fn generate(crate_dir: &Path) -> Result<String, String> {
    let mut config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml"))?;
    let mut items = String::from("\n");
    for e in ABI_ENUMS {
        c_enum(&mut items, e);
    }
    c_flags(&mut items);
    c_config(&mut items);
    config.after_includes = Some(items);
    let bindings = cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .map_err(|e| format!("cbindgen: {e}"))?;
    let mut text = Vec::new();
    bindings.write(&mut text);
    let text = String::from_utf8(text).map_err(|e| e.to_string())?;
    check_macro_names(&text)?;
    Ok(text)
}

/// Every macro of the header is the ABI's (`RG_…`, the include guard `REACTIVE_GRASP_H`): cbindgen
/// exports every public constant of the crate not excluded in cbindgen.toml, and an unprefixed one
/// would land in every C caller's namespace.
fn check_macro_names(header: &str) -> Result<(), String> {
    let leaked: Vec<&str> = header
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| l.split([' ', '(']).next())
        .filter(|name| !name.starts_with("RG_") && *name != "REACTIVE_GRASP_H")
        .collect();
    if leaked.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "the header would define {} without the RG_ prefix: a core constant, not the ABI's; add it to \
             [export] exclude in rust-ffi/cbindgen.toml (or export an RG_ constant from rust-ffi/src)",
            leaked.join(", ")
        ))
    }
}

fn main() -> ExitCode {
    let mode = std::env::args().nth(1).unwrap_or_default();
    if mode != "--write" && mode != "--check" {
        eprintln!("usage: cargo run -p rg-header -- --write | --check");
        return ExitCode::from(2);
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let header = root.join("include/reactive_grasp.h");
    let generated = match generate(&root.join("rust-ffi")) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("rg-header: {e}");
            return ExitCode::FAILURE;
        }
    };
    if mode == "--write" {
        if let Err(e) = std::fs::write(&header, &generated) {
            eprintln!("rg-header: cannot write {}: {e}", header.display());
            return ExitCode::FAILURE;
        }
        return ExitCode::SUCCESS;
    }
    let committed = std::fs::read_to_string(&header).unwrap_or_default();
    if committed == generated {
        println!("include/reactive_grasp.h is the generated header");
        return ExitCode::SUCCESS;
    }
    let line = committed
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| committed.lines().count().min(generated.lines().count()));
    eprintln!(
        "include/reactive_grasp.h differs from the header generated from rust-core/src and rust-ffi/src (first at line {}):\n  \
         committed: {}\n  generated: {}\n\
         Regenerate it with `cargo run -p rg-header -- --write` and commit it (never edit it by hand).",
        line + 1,
        committed.lines().nth(line).unwrap_or("<end of file>"),
        generated.lines().nth(line).unwrap_or("<end of file>"),
    );
    ExitCode::FAILURE
}

#[cfg(test)]
mod tests {
    use super::check_macro_names;

    #[test]
    fn an_unprefixed_macro_is_refused_and_the_abi_s_are_accepted() {
        let ok = "#ifndef REACTIVE_GRASP_H\n#define REACTIVE_GRASP_H\n#define RG_MAX_DOF 7\n#define RG_CONFIG_PARAMS(X) \\\n";
        assert!(check_macro_names(ok).is_ok());
        let e = check_macro_names("#define RG_MAX_DOF 7\n#define MAX_EXTERNAL_FORCE_N 1e4\n").unwrap_err();
        assert!(e.contains("MAX_EXTERNAL_FORCE_N") && !e.contains("RG_MAX_DOF"), "{e}");
    }
}
