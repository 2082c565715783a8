//! The module structure ARCHITECTURE.md promises, checked on the source:
//! dependencies between the top-level modules of `src/` point one way (no
//! cycle, however small the names that would tie it), and no function is
//! longer than 150 lines from `fn` to its closing brace.
//!
//! It reads text, as `../shared/tools/modgraph.py` does: every
//! `crate::a::…` and `super::…` path of non-test code (a file is cut at its
//! first `#[cfg(test)]`), use-trees expanded one level, names the crate
//! root re-exports (`pub use m::{A, B}` in lib.rs) resolved to their
//! module, so an edge cannot be routed around the rule through the root.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_FN_LINES: usize = 150;

/// Module path of a file under src/ (`render/mod.rs` → `["render"]`).
fn module_path(root: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The file without its test module, block comments and line comments.
fn code_of(src: &str) -> String {
    let src = match src.find("#[cfg(test)]") {
        Some(i) => &src[..i],
        None => src,
    };
    let mut out = String::with_capacity(src.len());
    let b = src.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"/*") {
            i = src[i..].find("*/").map_or(b.len(), |j| i + j + 2);
        } else if b[i..].starts_with(b"//") {
            i = src[i..].find('\n').map_or(b.len(), |j| i + j);
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // A character literal such as '"' or '{': no string, no brace.
            out.push_str("' '");
            i += 3;
        } else if b[i] == b'\'' && b.get(i + 1) == Some(&b'\\') && b.get(i + 3) == Some(&b'\'') {
            out.push_str("' '");
            i += 4;
        } else if b[i] == b'"' {
            // Skip string literals: a path inside a message is no edge.
            out.push('"');
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            out.push('"');
            i += 1;
        } else {
            let c = src[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Every path starting with `crate::` or `super::`, as segments, with a
/// trailing `{a, b::c}` use-tree expanded one level.
fn paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    for head in ["crate::", "super::"] {
        let mut start = 0;
        while let Some(off) = code[start..].find(head) {
            let at = start + off;
            start = at + head.len();
            if at > 0 && is_ident(bytes[at - 1] as char) {
                continue;
            }
            let mut segs = vec![head.trim_end_matches(':').to_string()];
            let mut i = at + head.len();
            loop {
                let rest = &code[i..];
                if rest.starts_with('{') {
                    let close = rest.find('}').unwrap_or(rest.len());
                    for item in rest[1..close].split(',') {
                        let first = item.trim().split("::").next().unwrap_or("");
                        let name: String = first.chars().take_while(|&c| is_ident(c)).collect();
                        if !name.is_empty() {
                            let mut p = segs.clone();
                            p.push(name);
                            out.push(p);
                        }
                    }
                    break;
                }
                let name: String = rest.chars().take_while(|&c| is_ident(c)).collect();
                if name.is_empty() {
                    out.push(segs.clone());
                    break;
                }
                i += name.len();
                segs.push(name);
                if code[i..].starts_with("::") {
                    i += 2;
                } else {
                    out.push(segs.clone());
                    break;
                }
            }
        }
    }
    out
}

/// Names the crate root re-exports, mapped to the module they come from.
fn root_reexports(lib: &str, tops: &BTreeSet<String>) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    let code = code_of(lib);
    let mut rest = code.as_str();
    while let Some(i) = rest.find("pub use ") {
        rest = &rest[i + "pub use ".len()..];
        let end = rest.find(';').unwrap_or(rest.len());
        let stmt = &rest[..end];
        let module: String = stmt.chars().take_while(|&c| is_ident(c)).collect();
        if tops.contains(&module) {
            let names = stmt.rsplit("::").next().unwrap_or("");
            let list = names.trim().trim_start_matches('{').trim_end_matches('}');
            for n in list.split(',') {
                let n = n.trim().rsplit(" as ").next().unwrap_or("").trim();
                let n = n.rsplit("::").next().unwrap_or(n);
                if !n.is_empty() {
                    map.insert(n.to_string(), module.clone());
                }
            }
        }
        rest = &rest[end..];
    }
    map
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

struct Graph {
    edges: BTreeMap<String, BTreeMap<String, BTreeSet<String>>>,
    long_fns: Vec<String>,
}

fn read_graph() -> Graph {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut tops = BTreeSet::new();
    for e in std::fs::read_dir(&root).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if p.is_dir() && name != "bin" || p.extension().is_some_and(|x| x == "rs") && name != "lib"
        {
            tops.insert(name);
        }
    }
    let lib = std::fs::read_to_string(root.join("lib.rs")).unwrap();
    let reexp = root_reexports(&lib, &tops);
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut g = Graph {
        edges: BTreeMap::new(),
        long_fns: Vec::new(),
    };
    for f in files {
        let mp = module_path(&root, &f);
        if mp[0] == "bin" || mp == ["lib"] {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(&f).unwrap());
        for p in paths(&code) {
            let target: Vec<String> = if p[0] == "crate" {
                p[1..].to_vec()
            } else {
                let ups = p.iter().take_while(|s| *s == "super").count();
                let mut t = mp[..mp.len().saturating_sub(ups)].to_vec();
                t.extend_from_slice(&p[ups..]);
                t
            };
            let Some(first) = target.first() else {
                continue;
            };
            let module = if tops.contains(first) {
                first.clone()
            } else if let Some(m) = reexp.get(first) {
                m.clone()
            } else {
                continue;
            };
            if module != mp[0] {
                let name = target.last().unwrap().clone();
                g.edges
                    .entry(mp[0].clone())
                    .or_default()
                    .entry(module)
                    .or_default()
                    .insert(name);
            }
        }
        long_functions(&f, &code, &mut g.long_fns);
    }
    g
}

/// Functions longer than [`MAX_FN_LINES`], by brace depth from each `fn`.
fn long_functions(file: &Path, code: &str, out: &mut Vec<String>) {
    let lines: Vec<&str> = code.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let t = lines[i].trim_start();
        let t = t.strip_prefix("pub ").unwrap_or(t);
        let t = if t.starts_with("pub(") {
            t.split_once(") ").map_or(t, |(_, r)| r)
        } else {
            t
        };
        let t = t.strip_prefix("const ").unwrap_or(t);
        if !t.starts_with("fn ") {
            i += 1;
            continue;
        }
        let (mut depth, mut started, mut j) = (0i64, false, i);
        while j < lines.len() {
            depth += lines[j].matches('{').count() as i64 - lines[j].matches('}').count() as i64;
            started |= lines[j].contains('{');
            if started && depth <= 0 || !started && lines[j].trim_end().ends_with(';') {
                break;
            }
            j += 1;
        }
        if started && j - i + 1 > MAX_FN_LINES {
            out.push(format!(
                "{}:{} ({} lines)",
                file.display(),
                i + 1,
                j - i + 1
            ));
        }
        i = if started { j + 1 } else { i + 1 };
    }
}

/// The strongly connected components with more than one module (Tarjan).
fn cycles(edges: &BTreeMap<String, BTreeMap<String, BTreeSet<String>>>) -> Vec<Vec<String>> {
    struct T<'a> {
        edges: &'a BTreeMap<String, BTreeMap<String, BTreeSet<String>>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn strong<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        if let Some(ws) = t.edges.get(v) {
            for w in ws.keys() {
                let w = w.as_str();
                if !t.index.contains_key(w) {
                    strong(t, w);
                    let lw = t.low[w];
                    let lv = t.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if t.stack.contains(&w) {
                    let iw = t.index[w];
                    let lv = t.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            strong(&mut t, v);
        }
    }
    t.out
}

#[test]
fn top_level_modules_depend_one_way() {
    let g = read_graph();
    let found = cycles(&g.edges);
    let mut report = String::new();
    for c in &found {
        report += &format!("cycle: {}\n", c.join(", "));
        for v in c {
            for (w, names) in &g.edges[v] {
                if c.contains(w) {
                    let names: Vec<_> = names.iter().take(6).cloned().collect();
                    report += &format!("  {v} -> {w}: {}\n", names.join(", "));
                }
            }
        }
    }
    assert!(found.is_empty(), "{report}");
}

#[test]
fn the_checker_sees_a_cycle() {
    // The checker itself: a two-module cycle and a three-module one are
    // found, a chain is not.
    let mut e: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    let mut add = |a: &str, b: &str| {
        e.entry(a.into()).or_default().entry(b.into()).or_default();
    };
    add("a", "b");
    add("b", "c");
    add("c", "a");
    add("d", "e");
    add("e", "d");
    add("f", "a");
    let c = cycles(&e);
    assert_eq!(c.len(), 2, "{c:?}");
    assert!(c.contains(&vec!["a".into(), "b".into(), "c".into()]));
    assert!(c.contains(&vec!["d".into(), "e".into()]));
    let p = paths("use crate::scene::{Scene, obj::load};\nlet x = super::super::fill::Mode::A;");
    assert!(p.contains(&vec!["crate".into(), "scene".into(), "Scene".into()]));
    assert!(p.contains(&vec!["crate".into(), "scene".into(), "obj".into()]));
    assert!(p.contains(&vec![
        "super".into(),
        "super".into(),
        "fill".into(),
        "Mode".into(),
        "A".into()
    ]));
    // The scene module's real edges exist (the reader is not blind).
    let g = read_graph();
    assert!(
        g.edges["render"].contains_key("scene"),
        "{:?}",
        g.edges["render"]
    );
}

#[test]
fn no_function_is_longer_than_150_lines() {
    let g = read_graph();
    assert!(g.long_fns.is_empty(), "{}", g.long_fns.join("\n"));
}

/// The library's clock is `clock::Instant` (zero on wasm32-unknown-unknown,
/// where `std::time::Instant::now` traps): no library file outside
/// `src/clock.rs` takes `std::time::Instant` (the command line may).
#[test]
fn the_library_reads_time_only_through_its_clock() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let bad: Vec<String> = files
        .iter()
        .filter(|f| !f.starts_with(root.join("bin")) && !f.ends_with("clock.rs"))
        .filter(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            text.contains("std::time::Instant") || text.contains("use std::time::{")
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(bad.is_empty(), "std::time::Instant in {bad:?}");
}

/// `unsafe` is fenced into one module, the command's allocator
/// (`src/bin/scanline/huge_pages.rs`, README "Benchmarks"): no other file
/// under `src/` or `web/src/` has an `unsafe` block, function, impl or
/// attribute allowing it (comments and strings aside, by `code_of`).
#[test]
fn unsafe_is_only_in_the_commands_allocator() {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&here.join("src"), &mut files);
    rust_files(&here.join("web").join("src"), &mut files);
    let fence = here.join("src/bin/scanline/huge_pages.rs");
    assert!(files.contains(&fence), "{} is gone", fence.display());
    let bad: Vec<String> = files
        .iter()
        .filter(|f| **f != fence)
        .filter(|f| {
            let code = code_of(&std::fs::read_to_string(f).unwrap());
            code.split(|c: char| !is_ident(c))
                .any(|w| w == "unsafe" || w == "unsafe_code")
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(bad.is_empty(), "unsafe outside the allocator: {bad:?}");
}
