//! The crate's files import one another without a circle: data flows one way, from the FMI
//! layer over the model to the physics, and within the physics from a part to what it builds
//! on. Every `crate::…`, `super::…` and `use child::…` path of every file under `src/` is
//! resolved to the file it names; the graph of those imports must have no cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file under `dir`, with its module path (`physics/rotor/mod.rs` → physics::rotor).
fn modules(dir: &Path, root: &Path, out: &mut BTreeMap<Module, PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            modules(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(root).unwrap().with_extension("");
            let mut m: Module = rel.iter().map(|c| c.to_string_lossy().into()).collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib")) {
                m.pop();
            }
            out.insert(m, path);
        }
    }
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The `a::b::c` path that starts at byte `at` of `code`.
fn path_at(code: &str, at: usize) -> Vec<String> {
    let rest = &code[at..];
    let end = rest
        .find(|c: char| !(is_ident(c) || c == ':'))
        .unwrap_or(rest.len());
    rest[..end]
        .split("::")
        .take_while(|s| !s.is_empty())
        .map(String::from)
        .collect()
}

/// `code` without its inline modules (`mod tests { … }`), and each of those with its name.
fn inline_modules(code: &str) -> (String, Vec<(String, String)>) {
    let mut outer = String::new();
    let mut inner = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find("mod ") {
        let after = &rest[at + 4..];
        let name: String = after.chars().take_while(|&c| is_ident(c)).collect();
        let tail = after[name.len()..].trim_start();
        let starts_word = !rest[..at].chars().next_back().is_some_and(is_ident);
        if !(starts_word && !name.is_empty() && tail.starts_with('{')) {
            outer.push_str(&rest[..at + 4]);
            rest = after;
            continue;
        }
        outer.push_str(&rest[..at]);
        let open = rest.len() - tail.len();
        let mut depth = 0;
        let mut end = rest.len();
        for (i, c) in rest[open..].char_indices() {
            depth += match c {
                '{' => 1,
                '}' => -1,
                _ => 0,
            };
            if depth == 0 {
                end = open + i + 1;
                break;
            }
        }
        inner.push((name, rest[open + 1..end - 1].to_string()));
        rest = &rest[end..];
    }
    outer.push_str(rest);
    (outer, inner)
}

/// The modules that `code`, the text of module `me`, refers to.
fn references(me: &Module, code: &str, known: &BTreeMap<Module, PathBuf>) -> BTreeSet<Module> {
    let resolve = |mut base: Module, rest: &[String]| -> Option<Module> {
        base.extend(rest.iter().cloned());
        (1..=base.len())
            .rev()
            .map(|k| base[..k].to_vec())
            .find(|m| known.contains_key(m))
    };
    let code: String = code
        .lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    // An inline module's `super` is this module: its references count as this file's.
    let (code, inline) = inline_modules(&code);
    let mut found = BTreeSet::new();
    for (name, body) in inline {
        let mut inner = me.clone();
        inner.push(name);
        found.extend(references(&inner, &body, known));
    }
    for (at, _) in code
        .match_indices("crate::")
        .chain(code.match_indices("super::"))
    {
        if code[..at].chars().next_back().is_some_and(is_ident) {
            continue;
        }
        let path = path_at(&code, at);
        let (base, rest) = if path[0] == "crate" {
            (Vec::new(), &path[1..])
        } else {
            // Each `super` is one module up, for `a/b.rs` as for `a/b/mod.rs`.
            let supers = path.iter().take_while(|s| *s == "super").count();
            let mut base = me.clone();
            base.truncate(base.len().saturating_sub(supers));
            (base, &path[supers..])
        };
        found.extend(resolve(base, rest));
    }
    // `use child::…` of a child module.
    for line in code.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("use ") {
            let path = path_at(rest, 0);
            if let Some(first) = path.first() {
                let mut child = me.clone();
                child.push(first.clone());
                if known.contains_key(&child) {
                    found.extend(resolve(me.clone(), &path));
                }
            }
        }
    }
    found.remove(me);
    found
}

/// A cycle of the graph, if it has one, by depth-first search.
fn cycle(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Option<Vec<Module>> {
    fn visit(
        m: &Module,
        graph: &BTreeMap<Module, BTreeSet<Module>>,
        done: &mut BTreeSet<Module>,
        path: &mut Vec<Module>,
    ) -> Option<Vec<Module>> {
        if let Some(i) = path.iter().position(|p| p == m) {
            let mut c = path[i..].to_vec();
            c.push(m.clone());
            return Some(c);
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.clone());
        for next in &graph[m] {
            if let Some(c) = visit(next, graph, done, path) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.clone());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|m| visit(m, graph, &mut done, &mut Vec::new()))
}

fn graph_of(src: &Path) -> BTreeMap<Module, BTreeSet<Module>> {
    let mut known = BTreeMap::new();
    modules(src, src, &mut known);
    known
        .iter()
        .map(|(m, path)| {
            let code = std::fs::read_to_string(path).unwrap();
            (m.clone(), references(m, &code, &known))
        })
        .collect()
}

#[test]
fn no_file_imports_a_file_that_imports_it_back() {
    let graph = graph_of(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    // The graph is read at all: the model uses the physics, the FMI layer the model.
    let m = |s: &str| -> Module { s.split("::").map(String::from).collect() };
    assert!(graph[&m("model")].contains(&m("physics::body::rigid_body")));
    assert!(graph[&m("fmi::instance")].contains(&m("model")));
    assert!(graph[&m("physics::rotor::generator")].contains(&m("physics::rotor")));
    if let Some(c) = cycle(&graph) {
        let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
        panic!("import circle: {}", names.join(" → "));
    }
}

#[test]
fn a_circle_is_found() {
    // Two files that use each other, as model.rs and equilibrium.rs once did.
    let dir = std::env::temp_dir().join(format!("module_graph_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("model")).unwrap();
    std::fs::write(dir.join("lib.rs"), "pub mod model;\n").unwrap();
    std::fs::write(
        dir.join("model/mod.rs"),
        "mod start;\nuse start::settle; // and back\n",
    )
    .unwrap();
    std::fs::write(dir.join("model/start.rs"), "use super::Simulation;\n").unwrap();
    let c = cycle(&graph_of(&dir)).expect("the circle");
    std::fs::remove_dir_all(&dir).unwrap();
    let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
    assert_eq!(names, ["model", "model::start", "model"]);
}
