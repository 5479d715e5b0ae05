//! The module graph has no cycle: no two top-level modules of `src/` import each other, directly
//! or through others. The graph is read from the source (every `crate::name` path outside
//! comments, grouped `use crate::{a, b}` included), so a new import that closes a loop fails
//! here with the chain of files and lines that makes it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One import of module `to` by a file of module `from`, at `file:line`.
#[derive(Clone, Debug)]
struct Edge {
    to: String,
    file: String,
    line: usize,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules: `src/NAME.rs` and `src/NAME/` (not `lib.rs` and `main.rs`).
fn top_modules(src: &Path) -> BTreeSet<String> {
    std::fs::read_dir(src)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            let name = p.file_stem()?.to_string_lossy().into_owned();
            let ok = p.is_dir() || p.extension().is_some_and(|x| x == "rs");
            (ok && name != "lib" && name != "main").then_some(name)
        })
        .collect()
}

/// The line without its `//` comment (string literals holding `//` are rare enough in
/// import lines to ignore).
fn code_of(line: &str) -> &str {
    match line.find("//") {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Module names referred to as `crate::name` or inside `crate::{name, other::x}` (a group may
/// span lines), with the byte offset of each.
fn referenced_at(code: &str) -> Vec<(String, usize)> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = code[from..].find("crate::") {
        let at = from + i;
        let after = &code[at + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            // Top-level names in the group: those at brace depth 0, up to its closing brace.
            let mut depth = 0;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && depth == 0 && !c.is_whitespace() => {
                        out.push((ident(&group[k..]), at));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            out.push((ident(after), at));
        }
        from = at + 1;
    }
    out
}

/// The module names of [`referenced_at`], without offsets.
fn referenced(code: &str) -> Vec<String> {
    referenced_at(code).into_iter().map(|(m, _)| m).collect()
}

/// Every edge between distinct top-level modules.
fn graph(src: &Path) -> BTreeMap<String, Vec<Edge>> {
    let mods = top_modules(src);
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut g: BTreeMap<String, Vec<Edge>> = mods.iter().map(|m| (m.clone(), vec![])).collect();
    for f in files {
        let rel = f.strip_prefix(src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let from = first.trim_end_matches(".rs").to_string();
        if !mods.contains(&from) {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let code: Vec<&str> = text.lines().map(code_of).collect();
        let code = code.join("\n");
        for (to, at) in referenced_at(&code) {
            if to != from && mods.contains(&to) {
                g.get_mut(&from).unwrap().push(Edge {
                    to,
                    file: format!("src/{}", rel.display()),
                    line: code[..at].matches('\n').count() + 1,
                });
            }
        }
    }
    g
}

/// A path of edges from `from` back to `target`, if there is one.
fn path_to(
    g: &BTreeMap<String, Vec<Edge>>,
    from: &str,
    target: &str,
    seen: &mut BTreeSet<String>,
) -> Option<Vec<Edge>> {
    if !seen.insert(from.to_string()) {
        return None;
    }
    let mut tos = BTreeSet::new();
    for e in &g[from] {
        if !tos.insert(e.to.clone()) {
            continue;
        }
        if e.to == target {
            return Some(vec![e.clone()]);
        }
        if let Some(mut rest) = path_to(g, &e.to, target, seen) {
            rest.insert(0, e.clone());
            return Some(rest);
        }
    }
    None
}

/// Longest import chain (modules along it), for the report; the graph is acyclic here.
fn longest_chain(
    g: &BTreeMap<String, Vec<Edge>>,
    m: &str,
    memo: &mut BTreeMap<String, usize>,
) -> usize {
    if let Some(&d) = memo.get(m) {
        return d;
    }
    let d = g[m]
        .iter()
        .map(|e| 1 + longest_chain(g, &e.to, memo))
        .max()
        .unwrap_or(1);
    memo.insert(m.to_string(), d);
    d
}

#[test]
fn the_parser_finds_plain_grouped_and_inline_paths() {
    assert_eq!(referenced("use crate::math::Vec3;"), ["math"]);
    assert_eq!(
        referenced("use crate::{params::{Param, Type}, math::Rgb};"),
        ["params", "math"]
    );
    assert_eq!(
        referenced("let x = crate::film::Image::new(crate::math::W, 2);"),
        ["film", "math"]
    );
    assert_eq!(
        referenced("use crate::{\n    film::Image,\n    load::{a, b},\n};"),
        ["film", "load"]
    );
    assert_eq!(code_of("let a = 1; // crate::scene"), "let a = 1; ");
}

#[test]
fn a_cycle_is_found_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::create_dir(src.join("a")).unwrap();
    std::fs::write(src.join("a/mod.rs"), "use crate::b::X;\n").unwrap();
    std::fs::write(
        src.join("b.rs"),
        "// crate::a in a comment\nuse crate::c;\n",
    )
    .unwrap();
    std::fs::write(src.join("c.rs"), "fn f() { crate::a::g() }\n").unwrap();
    let g = graph(src);
    let cycle = path_to(&g, "a", "a", &mut BTreeSet::new()).expect("a → b → c → a");
    let hops: Vec<_> = cycle.iter().map(|e| (e.to.as_str(), e.line)).collect();
    assert_eq!(hops, [("b", 1), ("c", 2), ("a", 1)]);
}

#[test]
fn no_two_top_level_modules_import_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    assert!(g.len() > 10, "found only {} modules in src/", g.len());
    let mut cycles = Vec::new();
    for m in g.keys() {
        if let Some(c) = path_to(&g, m, m, &mut BTreeSet::new()) {
            let hops: Vec<String> = c
                .iter()
                .map(|e| format!("→ {} ({}:{})", e.to, e.file, e.line))
                .collect();
            cycles.push(format!("{m} {}", hops.join(" ")));
        }
    }
    assert!(
        cycles.is_empty(),
        "import cycles between top-level modules:\n{}",
        cycles.join("\n")
    );
    let mut memo = BTreeMap::new();
    let longest = g.keys().map(|m| longest_chain(&g, m, &mut memo)).max();
    println!("{} modules, longest import chain {longest:?}", g.len());
}
