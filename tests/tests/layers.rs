//! The layers run one way, checked on the source (docs/architecture.md, "Layers"): no
//! file of the library or the coordinator reaches, through any chain of imports, back to
//! itself, and each crate's top-level modules import only modules of their own layer or
//! below. A knot is caught here, by the test suite, the moment it is tied.
//!
//! The import graph is read from `crate::`, `super::`, `self::` and child-module paths in
//! code (comments and unit-test modules are left out: a test may use whatever its layer
//! can). An import of an enclosing module (its `mod.rs`, a façade of re-exports) is not an
//! edge, nor is a `mod.rs` re-exporting its own children.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One crate's source: module path (e.g. ["sweep", "plan"]) → its file's code.
fn modules(src: &Path) -> BTreeMap<Vec<String>, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel: Vec<String> =
                p.strip_prefix(src).unwrap().iter().map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
            // (A binary's main.rs is a module of its own, `main`, beside the library root.)
            let path: Vec<String> = match rel.last().map(String::as_str) {
                Some("mod") => rel[..rel.len() - 1].to_vec(),
                Some("lib") if rel.len() == 1 => Vec::new(),
                _ => rel,
            };
            out.insert(path, code_of(&std::fs::read_to_string(&p).unwrap()));
        }
    }
    out
}

/// The code of a file without comments and without its unit tests (from `#[cfg(test)]`).
fn code_of(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        let code = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// Paths the code names, as module-path candidates: `crate::a::b`, `super::a`, `self::a`,
/// and `a::` for a child module `a`, with one level of `{x, y::z}` groups expanded.
fn named_paths(me: &[String], code: &str, all: &BTreeSet<Vec<String>>) -> Vec<Vec<String>> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        if !ident(bytes[i]) || (i > 0 && (ident(bytes[i - 1]) || bytes[i - 1] == ':')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < bytes.len() && (ident(bytes[i]) || (bytes[i] == ':' && bytes.get(i + 1) == Some(&':'))) {
            i += if bytes[i] == ':' { 2 } else { 1 };
        }
        let text: String = bytes[start..i].iter().collect();
        let mut parts: Vec<String> = text.split("::").filter(|s| !s.is_empty()).map(String::from).collect();
        if parts.len() < 2 && !(parts.len() == 1 && bytes.get(i) == Some(&'{')) {
            continue;
        }
        let base: Vec<String> = match parts[0].as_str() {
            "crate" => Vec::new(),
            "super" => {
                // Each further `super` goes one module up.
                let ups = parts.iter().take_while(|p| *p == "super").count();
                parts.drain(1..ups);
                me[..me.len().saturating_sub(ups)].to_vec()
            }
            "self" => me.to_vec(),
            first => {
                let child: Vec<String> = me.iter().cloned().chain([first.to_string()]).collect();
                if all.contains(&child) {
                    parts.insert(0, "self".into());
                    me.to_vec()
                } else {
                    continue;
                }
            }
        };
        let rest: Vec<String> = parts[1..].to_vec();
        let head: Vec<String> = base.iter().cloned().chain(rest).collect();
        if bytes.get(i) == Some(&'{') {
            // The matching brace, and the group's items at its top level, each with its own
            // nested groups expanded (`{a::{b, c}, d}` names a::b, a::c and d).
            let mut depth = 0;
            let mut close = bytes.len();
            for (k, c) in bytes.iter().enumerate().skip(i) {
                depth += (*c == '{') as i32 - (*c == '}') as i32;
                if depth == 0 {
                    close = k;
                    break;
                }
            }
            let inner: String = bytes[i + 1..close].iter().collect();
            for item in group_items(&inner) {
                let item = item.split(" as ").next().unwrap_or("").trim().to_string();
                let extra: Vec<String> =
                    item.split("::").filter(|s| !s.is_empty() && *s != "self" && *s != "*").map(String::from).collect();
                out.push(head.iter().cloned().chain(extra).collect());
            }
            i = close;
        } else {
            out.push(head);
        }
    }
    out
}

/// The paths of a `{…}` group's items, nested groups expanded.
fn group_items(inner: &str) -> Vec<String> {
    let (mut items, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    items.push(cur);
    let mut out = Vec::new();
    for item in items.into_iter().map(|s| s.trim().to_string()).filter(|s| !s.is_empty()) {
        match (item.find('{'), item.rfind('}')) {
            (Some(a), Some(b)) if b > a => {
                let prefix = item[..a].trim_end_matches(':').to_string();
                out.extend(group_items(&item[a + 1..b]).into_iter().map(|x| format!("{prefix}::{x}")));
            }
            _ => out.push(item),
        }
    }
    out
}

/// The file (module) a path names: its longest prefix that is a module.
fn resolve(path: &[String], all: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (0..=path.len()).rev().map(|n| path[..n].to_vec()).find(|p| all.contains(p))
}

/// The import graph of a crate: module → modules it imports.
fn graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mods = modules(src);
    let all: BTreeSet<Vec<String>> = mods.keys().cloned().collect();
    let mut g = BTreeMap::new();
    for (me, code) in &mods {
        let mut to = BTreeSet::new();
        for p in named_paths(me, code, &all) {
            let Some(t) = resolve(&p, &all) else { continue };
            // An enclosing module (a façade), or a module's own descendants, is no edge.
            if t == *me || me.starts_with(&t) || t.starts_with(me) {
                continue;
            }
            to.insert(t);
        }
        g.insert(me.clone(), to);
    }
    g
}

/// The strongly connected components with more than one module (Tarjan).
fn cycles(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on: BTreeSet<&'a Vec<String>>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a Vec<String>) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for w in &t.g[v] {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.join("::"));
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
    let mut t = T { g, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), on: BTreeSet::new(), out: Vec::new() };
    for v in g.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// Imports from a top-level module to one of a higher layer.
fn upward(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>, layers: &[&[&str]]) -> Vec<String> {
    upward_in(g, &[], layers)
}

/// Imports between the children of module `within` from one to one of a higher layer.
fn upward_in(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>, within: &[&str], layers: &[&[&str]]) -> Vec<String> {
    let rank = |m: &Vec<String>| {
        let inside = m.len() > within.len() && m.iter().zip(within).all(|(a, b)| a == b);
        inside.then(|| m[within.len()].as_str()).and_then(|child| layers.iter().position(|l| l.contains(&child)))
    };
    let mut bad = Vec::new();
    for (from, tos) in g {
        for to in tos {
            if let (Some(a), Some(b)) = (rank(from), rank(to))
                && b > a
            {
                bad.push(format!("{} -> {}", from.join("::"), to.join("::")));
            }
        }
    }
    bad
}

/// A crate's source folder (`LBSWEEP_LAYERS_ROOT`: another checkout's, to compare).
fn src(krate: &str) -> PathBuf {
    let root = std::env::var_os("LBSWEEP_LAYERS_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
    root.join(krate).join("src")
}

#[test]
fn the_library_has_no_import_cycle_and_its_layers_run_one_way() {
    let g = graph(&src("shared"));
    assert!(g.len() > 50, "{} modules read", g.len());
    assert!(
        g[&vec!["sweep".to_string(), "plan".to_string()]].contains(&vec!["analysis".into(), "library".into()]),
        "the reader sees imports"
    );
    assert_eq!(cycles(&g), Vec::<Vec<String>>::new(), "import cycles");
    // Lowest first; a module may import its own layer and those before it.
    let layers: &[&[&str]] = &[
        &["error", "codec", "math"],
        &["ode", "record"],
        &["model"],
        &["run"],
        &["analysis"],
        &["sweep"],
        &["protocol"],
        &["net"],
        &["cli"],
    ];
    assert_eq!(upward(&g, layers), Vec::<String>::new(), "imports that run up");
}

#[test]
fn the_planners_of_a_sweep_and_the_continuation_of_a_branch_run_one_way() {
    let g = graph(&src("shared"));
    let module = |p: &[&str]| p.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    // A kind's planner makes runs; the builder makes them tasks, the blocks size grids.
    let plan: &[&[&str]] = &[&["blocks", "builder"], &["basins", "bifurcation", "list", "map", "samples"]];
    // The options and step control, the events, the continuation that acts on them.
    let branch: &[&[&str]] = &[&["options"], &["events"], &["continuation"]];
    for (within, layers) in [(&["sweep", "plan"][..], plan), (&["analysis", "orbit", "branch"][..], branch)] {
        for child in layers.iter().flat_map(|l| l.iter()) {
            let m = module(&[within, &[child]].concat());
            assert!(g.contains_key(&m), "{} is a module", m.join("::"));
        }
        assert_eq!(upward_in(&g, within, layers), Vec::<String>::new(), "imports that run up in {}", within.join("::"));
    }
    let continuation = module(&["analysis", "orbit", "branch", "continuation"]);
    assert!(g[&continuation].contains(&module(&["analysis", "orbit", "branch", "events"])), "the reader sees imports");
}

#[test]
fn the_coordinator_has_no_import_cycle_and_its_layers_run_one_way() {
    let g = graph(&src("coordinator"));
    assert!(g.len() > 25, "{} modules read", g.len());
    assert_eq!(cycles(&g), Vec::<Vec<String>>::new(), "import cycles");
    let layers: &[&[&str]] = &[&["error", "progress"], &["output"], &["tables"], &["figures"], &["engine"], &["cli"], &["main"]];
    assert_eq!(upward(&g, layers), Vec::<String>::new(), "imports that run up");
}

/// The scheduler's jobs, each in its own module (`coordinator/src/engine/scheduler/`): the
/// lease state machine and its parts are pure (no I/O, no lock, no clock, and none of the
/// modules that do them), `commit` alone writes the journal, and neither it nor
/// `discovery` reaches the state machine (only the façade joins them, its lock order
/// written down).
#[test]
fn the_scheduler_s_jobs_stay_apart() {
    let root = src("coordinator");
    let g = graph(&root);
    let code = modules(&root);
    let m = |name: &str| -> Vec<String> {
        ["engine", "scheduler"].iter().map(|s| s.to_string()).chain(name.split("::").map(String::from)).collect()
    };
    let pure = ["leases", "sizing", "tags", "workers"];
    for p in pure {
        let me = m(p);
        assert!(g.contains_key(&me), "engine::scheduler::{p} exists");
        // The worker table's figures are plain data (`engine::status`).
        let allowed: Vec<Vec<String>> = pure.iter().map(|q| m(q)).chain([vec!["engine".into(), "status".into()]]).collect();
        let bad: Vec<String> = g[&me].iter().filter(|t| !allowed.contains(t)).map(|t| t.join("::")).collect();
        assert_eq!(bad, Vec::<String>::new(), "engine::scheduler::{p} imports beyond the pure modules");
        for word in ["std::fs", "std::io", "std::net", "std::thread", "Mutex", "Condvar", "RwLock", "Instant::now", "SystemTime"]
        {
            assert!(!code[&me].contains(word), "engine::scheduler::{p} names {word}: it is to stay pure");
        }
    }
    for (path, text) in &code {
        if path.len() > 2 && path[..2] == ["engine", "scheduler"] && path[2] != "commit" {
            for write in [".append(", ".append_all(", "Writer"] {
                assert!(!text.contains(write), "{} writes the journal ({write}): only commit does", path.join("::"));
            }
        }
    }
    for io in ["commit", "discovery", "stats"] {
        assert!(g[&m(io)].iter().all(|t| !pure.iter().any(|p| *t == m(p))), "engine::scheduler::{io} reaches the lease state");
    }
}

#[test]
fn the_checker_sees_a_cycle() {
    // The same reader on a made-up crate that has one: a ⇄ b through `super::`.
    let d = std::env::temp_dir().join(format!("lbsweep-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("m")).unwrap();
    std::fs::write(d.join("lib.rs"), "pub mod m;\n").unwrap();
    std::fs::write(d.join("m").join("mod.rs"), "pub mod a;\npub mod b;\n").unwrap();
    std::fs::write(d.join("m").join("a.rs"), "use super::b::B;\npub struct A;\n").unwrap();
    std::fs::write(d.join("m").join("b.rs"), "// use super::a::A; (a comment is no import)\npub struct B(crate::m::a::A);\n")
        .unwrap();
    assert_eq!(cycles(&graph(&d)), vec![vec!["m::a".to_string(), "m::b".to_string()]]);
    // Through `super::super` and a nested group, from a module two levels down.
    std::fs::write(d.join("m").join("b.rs"), "pub struct B;\n").unwrap();
    std::fs::create_dir_all(d.join("m").join("c")).unwrap();
    std::fs::write(d.join("m").join("mod.rs"), "pub mod a;\npub mod b;\npub mod c;\n").unwrap();
    std::fs::write(d.join("m").join("c").join("mod.rs"), "pub mod deep;\n").unwrap();
    std::fs::write(d.join("m").join("c").join("deep.rs"), "use super::super::{b::B, a::{A}};\npub struct D;\n").unwrap();
    std::fs::write(d.join("m").join("a.rs"), "use crate::m::c::deep::D;\npub struct A;\n").unwrap();
    assert_eq!(cycles(&graph(&d)), vec![vec!["m::a".to_string(), "m::c::deep".to_string()]]);
    let _ = std::fs::remove_dir_all(&d);
}
