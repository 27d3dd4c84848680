//! The core's structure: its modules' `crate::` edges form no cycle (each module builds only
//! on modules below it; a module's `#[cfg(test)] mod tests`, which may drive the whole
//! controller, is not part of the library's graph), and the core knows nothing of C (no `#[repr(C)]`, no `extern "C"`, no
//! `rg_` item, no import of the ABI crate: that is rust-ffi's, above the core).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The code of a source file without its comments (line comments and doc comments; the core
/// has no block comments) and without string literals' contents.
fn code_of(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let mut in_str = false;
        let mut prev = '\0';
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            if in_str {
                if c == '"' && prev != '\\' {
                    in_str = false;
                    out.push('"');
                }
            } else if c == '"' {
                in_str = true;
                out.push('"');
            } else if c == '/' && chars.peek() == Some(&'/') {
                break;
            } else {
                out.push(c);
            }
            prev = if prev == '\\' && c == '\\' { '\0' } else { c };
        }
        out.push('\n');
    }
    out
}

/// The modules `code` names through `crate::` (`crate::a::b`, `crate::{a, b::c}`).
fn crate_edges(code: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let mut edges = BTreeSet::new();
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        let after = &rest[k + "crate::".len()..];
        let names: Vec<String> = if let Some(group) = after.strip_prefix('{') {
            // Top-level names of the group, up to its closing brace.
            let (mut depth, mut end) = (0, group.len());
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        end = i;
                        break;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            let mut top = String::new();
            let mut depth = 0;
            for c in group[..end].chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ if depth == 0 => top.push(c),
                    _ => {}
                }
            }
            top.split(',').map(|p| p.trim().split("::").next().unwrap_or("").trim().to_string()).collect()
        } else {
            vec![after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()]
        };
        edges.extend(names.into_iter().filter(|n| modules.contains(n)));
        rest = after;
    }
    edges
}

/// A cycle of `graph` if it has one (depth-first search, colours white/grey/black).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == m).unwrap_or(0);
                    let mut cycle = stack[from..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

fn core_sources() -> BTreeMap<String, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        assert!(!path.is_dir(), "{}: the core's modules are files (a folder module is not checked)", path.display());
        if path.extension().is_some_and(|e| e == "rs") {
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            files.insert(stem, std::fs::read_to_string(&path).unwrap());
        }
    }
    files
}

#[test]
fn the_core_module_graph_has_no_cycle() {
    let files = core_sources();
    let modules: BTreeSet<String> = files.keys().filter(|m| *m != "lib").cloned().collect();
    let graph: BTreeMap<String, BTreeSet<String>> = files
        .iter()
        .filter(|(m, _)| *m != "lib")
        .map(|(m, text)| {
            let code = code_of(text);
            let library = code.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
            let mut e = crate_edges(library, &modules);
            e.remove(m);
            (m.clone(), e)
        })
        .collect();
    assert!(graph.len() > 20, "{} modules", graph.len());
    assert!(graph["controller"].contains("pick"), "the scan sees the controller's edges: {:?}", graph["controller"]);
    if let Some(cycle) = find_cycle(&graph) {
        panic!("the core's modules import each other in a cycle: {}", cycle.join(" -> "));
    }
}

#[test]
fn the_cycle_check_finds_a_cycle_and_grouped_imports() {
    let modules: BTreeSet<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let e = crate_edges(&code_of("use crate::{a::X, b::{Y, Z}};\n// crate::c\nlet s = \"crate::c\";"), &modules);
    assert_eq!(e, ["a", "b"].iter().map(|s| s.to_string()).collect());
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.insert("a".into(), ["b".to_string()].into());
    g.insert("b".into(), ["c".to_string()].into());
    g.insert("c".into(), BTreeSet::new());
    assert_eq!(find_cycle(&g), None);
    g.get_mut("c").unwrap().insert("a".into());
    assert_eq!(find_cycle(&g), Some(vec!["a".into(), "b".into(), "c".into(), "a".into()]));
}

#[test]
fn the_core_knows_nothing_of_c() {
    for (m, text) in core_sources() {
        let code = code_of(&text);
        for banned in ["repr(C)", "extern \"C\"", "no_mangle", "reactive_grasp_ffi", "rg_", "RG_"] {
            assert!(!code.contains(banned), "rust-core/src/{m}.rs: `{banned}` in code (the C ABI is rust-ffi's)");
        }
    }
}
