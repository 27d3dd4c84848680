//! Writes or checks the C header `include/reactive_grasp.h` and the Python binding's generated
//! ctypes module `python/reactive_grasp/_abi_generated.py` (see [`python_module`]).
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
//! `RG_CONFIG_PARAMS` X-macro) and the C mirrors of the core's plain structs
//! ([`reactive_grasp_ffi::MIRRORS`]: `rg_planner_output`, `rg_joint_desc`, …, each expanded from
//! the core's one declaration), which go right after the constants (they use `RG_MAX_DOF`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use reactive_grasp::config::{PARAMS, ParamKind, write_number};
use reactive_grasp::cycle::flags;
use reactive_grasp_ffi::{
    ABI_ENUMS, AbiEnumInfo, C_FIELDS, CEnum, CPartKind, Direction, FLAG_PREFIX, MIRRORS, MirrorInfo,
};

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

/// A C mirror exactly as cbindgen writes a `#[repr(C)]` struct, a comment per field. A boolean
/// says it is 1 or 0; an enum of a struct the library reads is an `int32_t` (C may write any
/// value: it is checked), of one it writes the enum's type (but its `open_enums`: `int32_t`).
fn c_mirror(out: &mut String, m: &MirrorInfo) {
    comment(out, "", m.doc);
    let _ = writeln!(out, "typedef struct {} {{", m.c_name);
    for p in (m.parts)() {
        // Rustdoc links read as code in C: [`flags`] -> `flags`.
        let mut doc: Vec<String> = p.doc.iter().map(|l| l.replace("[`", "`").replace("`]", "`")).collect();
        let c_type = match (p.kind, m.direction) {
            (CPartKind::Bool, Direction::Output) => {
                doc.push(" 1 (true) or 0 (false).".into());
                p.c_type
            }
            (CPartKind::Bool, Direction::Input) => {
                doc.push(
                    " 1 (true) or 0 (false); any other byte is refused (`RG_ERR_OUT_OF_RANGE` naming the field)."
                        .into(),
                );
                p.c_type
            }
            (CPartKind::Enum(name), Direction::Output) if m.open_enums.contains(&p.name.as_str()) => {
                doc.push(format!(
                    " An `{name}` value (take one this header does not list, from a newer library, as none)."
                ));
                p.c_type
            }
            (CPartKind::Enum(name), Direction::Output) => name,
            (CPartKind::Enum(name), Direction::Input) => {
                doc.push(format!(" An `{name}` value (any other is refused: `RG_ERR_INVALID_ENUM`)."));
                p.c_type
            }
            (CPartKind::Number, _) => p.c_type,
        };
        comment(out, "    ", &doc.iter().map(String::as_str).collect::<Vec<_>>());
        match &p.len_name {
            Some(len) => writeln!(out, "    {c_type} {}[{len}];", p.name),
            None => writeln!(out, "    {c_type} {};", p.name),
        }
        .expect("writing to a String");
    }
    let _ = writeln!(out, "}} {};\n", m.c_name);
}

/// Puts the mirrors after the constants cbindgen writes (the last is `RG_ERROR_CAPACITY`), before
/// any item that uses them.
fn insert_mirrors(text: &str) -> Result<String, String> {
    const AFTER: &str = "#define RG_ERROR_CAPACITY ";
    let at = text.find(AFTER).ok_or("cbindgen wrote no RG_ERROR_CAPACITY: where do the mirrors go?")?;
    let end = text[at..].find("\n\n").map(|k| at + k + 2).ok_or("no blank line after RG_ERROR_CAPACITY")?;
    let mut mirrors = String::new();
    for m in MIRRORS {
        c_mirror(&mut mirrors, m);
    }
    Ok(format!("{}{mirrors}{}", &text[..end], &text[end..]))
}

/// The Python binding's generated module (`python/reactive_grasp/_abi_generated.py`): the
/// constants, the flag bits and the enums from the same tables as the header (plus `rg_status`,
/// which cbindgen writes), and a ctypes structure of every struct the header declares but
/// `rg_config` (which the binding builds from the library's own parameter table at load), read
/// from the generated header itself, so that nothing is copied by hand.
fn python_module(header: &str) -> Result<String, String> {
    let mut out = String::from(
        "\"\"\"ctypes declarations generated from include/reactive_grasp.h and the tables it is generated from\n\
         (tools/rg-header): do not edit; regenerate with `cargo run -p rg-header -- --write`.\"\"\"\n\n\
         import ctypes\n\
         import enum\n\
         from ctypes import POINTER, c_char_p, c_double, c_int32, c_size_t, c_uint8, c_uint32\n\n",
    );
    let _ = writeln!(out, "RG_ABI_VERSION = {}", reactive_grasp_ffi::RG_ABI_VERSION);
    let _ = writeln!(out, "RG_MAX_DOF = {}", reactive_grasp_ffi::RG_MAX_DOF);
    let _ = writeln!(out, "RG_ERROR_CAPACITY = {}\n", reactive_grasp_ffi::RG_ERROR_CAPACITY);
    out.push_str("# Bits of rg_planner_output.flags.\n");
    for f in flags::ALL {
        let _ = writeln!(out, "{FLAG_PREFIX}{} = {}", f.name, f.value);
    }
    // Every enum: its C typedef (int32 in every struct and call), its values' C names, and a
    // Python IntEnum named as the core's Rust enum, members named as C without the prefix.
    let mut enums = vec![status_enum(header)?];
    for e in ABI_ENUMS {
        let values = e.info.variants.iter().map(|v| (e.variant_c_name(v), v.value)).collect();
        enums.push(PyEnum { name: e.info.name, c_name: e.c_name, prefix: e.prefix, doc: e.info.doc, values });
    }
    for PyEnum { name, c_name, prefix, doc, values } in &enums {
        let _ = writeln!(out, "\n{c_name} = c_int32");
        for (c, v) in values {
            let _ = writeln!(out, "{c} = {v}");
        }
        let _ = writeln!(out, "\n\nclass {name}(enum.IntEnum):");
        let _ = writeln!(out, "    {}\n", py_docstring(doc, "    "));
        for (c, v) in values {
            let member = c.strip_prefix(prefix).ok_or(format!("{c} lacks the prefix {prefix}"))?;
            let _ = writeln!(out, "    {member} = {v}");
        }
        out.push('\n');
    }
    let enum_types: Vec<&str> = enums.iter().map(|e| e.c_name).collect();
    let mut structs = Vec::new();
    for (name, body) in header_structs(header) {
        if name == "rg_config" {
            continue;
        }
        let _ = writeln!(out, "\nclass {name}(ctypes.Structure):\n    _fields_ = [");
        for line in body.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with("//")) {
            let (decl, field, len) = c_field(line).ok_or(format!("{name}: cannot read the field `{line}`"))?;
            let ty = py_ctype(decl, &enum_types, &structs).ok_or(format!("{name}: no ctypes type for `{decl}`"))?;
            let ty = match len {
                Some(len) => format!("{ty} * {len}"),
                None => ty,
            };
            let _ = writeln!(out, "        (\"{field}\", {ty}),");
        }
        out.push_str("    ]\n\n");
        structs.push(name);
    }
    out.push_str("\n# The structs above, in header order (rg_config is the binding's, from the library's table).\n");
    out.push_str("GENERATED_STRUCTS = (\n");
    for s in &structs {
        let _ = writeln!(out, "    {s},");
    }
    out.push_str(")\n");
    Ok(out)
}

/// An enum as the Python module declares it: a Python `IntEnum` named as the core's Rust enum,
/// its members named as C without the prefix, and the C typedef and value names.
struct PyEnum {
    name: &'static str,
    c_name: &'static str,
    prefix: &'static str,
    doc: &'static [&'static str],
    values: Vec<(String, i32)>,
}

/// `rg_status` as cbindgen wrote it into the header (the one enum the ABI crate declares itself).
fn status_enum(header: &str) -> Result<PyEnum, String> {
    let start = header.find("enum rg_status\n").ok_or("the header has no enum rg_status")?;
    let body = &header[start..];
    let end = body.find("};").ok_or("enum rg_status without an end")?;
    let body = &body[body.find('{').ok_or("enum rg_status without a body")? + 1..end];
    let mut values = Vec::new();
    for line in body.lines().map(str::trim).filter(|l| l.starts_with("RG_")) {
        let (name, value) = line.trim_end_matches(',').split_once(" = ").ok_or(format!("rg_status: `{line}`"))?;
        values.push((name.to_string(), value.parse().map_err(|_| format!("rg_status: `{line}`"))?));
    }
    Ok(PyEnum {
        name: "Status",
        c_name: "rg_status",
        prefix: "RG_",
        doc: &[" Status of every call (`rg_status`)."],
        values,
    })
}

fn py_docstring(doc: &[&str], indent: &str) -> String {
    let lines: Vec<&str> = doc.iter().map(|l| l.trim()).collect();
    let text = lines.join(&format!("\n{indent}")).replace('\\', "\\\\").replace("\"\"\"", "\\\"\\\"\\\"");
    format!("\"\"\"{text}\"\"\"")
}

/// The `typedef struct name { body } name;` blocks of the header, in order.
fn header_structs(header: &str) -> Vec<(String, &str)> {
    let mut found = Vec::new();
    let mut rest = header;
    while let Some(at) = rest.find("typedef struct ") {
        let after = &rest[at + "typedef struct ".len()..];
        let Some(open) = after.find(" {\n") else {
            // An opaque handle: `typedef struct rg_x rg_x;`.
            rest = after;
            continue;
        };
        if after[..open].contains(';') {
            rest = after;
            continue;
        }
        let name = &after[..open];
        let close = format!("}} {name};");
        let Some(end) = after.find(&close) else { break };
        found.push((name.to_string(), &after[open + 3..end]));
        rest = &after[end..];
    }
    found
}

/// `type name;` or `type name[len];` → (type, name, len).
fn c_field(line: &str) -> Option<(&str, &str, Option<&str>)> {
    let decl = line.strip_suffix(';')?;
    let (ty, name) = decl.rsplit_once([' ', '*'])?;
    let ty = if decl[ty.len()..].starts_with('*') { &decl[..ty.len() + 1] } else { ty };
    let (name, len) = match name.split_once('[') {
        Some((n, l)) => (n, Some(l.strip_suffix(']')?)),
        None => (name, None),
    };
    Some((ty.trim(), name.trim(), len))
}

fn py_ctype(c: &str, enums: &[&str], structs: &[String]) -> Option<String> {
    let t = match c {
        "double" => "c_double",
        "size_t" => "c_size_t",
        "uint8_t" => "c_uint8",
        "uint32_t" => "c_uint32",
        "int32_t" => "c_int32",
        "const double *" | "double *" => "POINTER(c_double)",
        "const char *" => "c_char_p",
        t if enums.contains(&t) || structs.iter().any(|s| s == t) => t,
        _ => return None,
    };
    Some(t.to_string())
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
    let text = insert_mirrors(&String::from_utf8(text).map_err(|e| e.to_string())?)?;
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
    let generated = match generate(&root.join("rust-ffi")) {
        Ok(header) => python_module(&header).map(|python| [(HEADER, header), (PYTHON, python)]),
        Err(e) => Err(e),
    };
    let files = match generated {
        Ok(files) => files,
        Err(e) => {
            eprintln!("rg-header: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut ok = true;
    for (file, text) in &files {
        let path = root.join(file);
        if mode == "--write" {
            if let Err(e) = std::fs::write(&path, text) {
                eprintln!("rg-header: cannot write {}: {e}", path.display());
                ok = false;
            }
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed == *text {
            println!("{file} is the generated file");
            continue;
        }
        ok = false;
        let line = committed
            .lines()
            .zip(text.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| committed.lines().count().min(text.lines().count()));
        eprintln!(
            "{file} differs from the file generated from rust-core/src and rust-ffi/src (first at line {}):\n  \
             committed: {}\n  generated: {}\n\
             Regenerate it with `cargo run -p rg-header -- --write` and commit it (never edit it by hand).",
            line + 1,
            committed.lines().nth(line).unwrap_or("<end of file>"),
            text.lines().nth(line).unwrap_or("<end of file>"),
        );
    }
    if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}

/// The generated files, relative to the repository root.
const HEADER: &str = "include/reactive_grasp.h";
const PYTHON: &str = "python/reactive_grasp/_abi_generated.py";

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
