//! No two modules of any crate of the workspace import each other, directly or in a
//! loop: every `crate::module` path and every item a module takes from the crate root
//! (mapped to the module `lib.rs` re-exports it from) is an edge, and the edges must form
//! no cycle. A module is a file of `src/` or a folder of them (`matrix/`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// The workspace's crates' `src` folders (the Python extension's too).
fn crates() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut out: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.join("lib.rs").exists() || p.join("main.rs").exists())
        .collect();
    out.push(root.join("python/src"));
    out.sort();
    out
}

/// Every `.rs` file under `dir`, with its module: the file's stem at the top, the folder's
/// name below it.
fn sources(src: &std::path::Path) -> Vec<(String, PathBuf)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let mut stack = vec![p];
            while let Some(d) = stack.pop() {
                for e in std::fs::read_dir(d).unwrap() {
                    let q = e.unwrap().path();
                    if q.is_dir() {
                        stack.push(q);
                    } else if q.extension().is_some_and(|x| x == "rs") {
                        out.push((name.clone(), q));
                    }
                }
            }
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push((p.file_stem().unwrap().to_string_lossy().into_owned(), p));
        }
    }
    out.sort();
    out
}

/// Module name by item re-exported at the root (`pub use module::{A, B}` in lib.rs).
fn reexports(lib: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for line in lib.lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, items)) = rest.split_once("::") else {
            continue;
        };
        let items = items
            .trim_end_matches(';')
            .trim_matches(|c| c == '{' || c == '}');
        for item in items.split(',') {
            out.insert(item.trim().to_owned(), module.to_owned());
        }
    }
    out
}

/// The crate modules `text` (module `me`) refers to.
fn deps(
    text: &str,
    me: &str,
    modules: &BTreeSet<String>,
    roots: &BTreeMap<String, String>,
) -> BTreeSet<String> {
    let code: String = text
        .split("#[cfg(test)]")
        .next()
        .unwrap_or("")
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        let names: Vec<String> = if let Some(list) = rest.strip_prefix('{') {
            let end = list.find('}').unwrap_or(list.len());
            list[..end]
                .split(',')
                .map(|s| s.trim().to_owned())
                .collect()
        } else {
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            vec![rest[..end].to_owned()]
        };
        for n in names {
            let head = n.split("::").next().unwrap_or("").to_owned();
            let module = if modules.contains(&head) {
                Some(head)
            } else {
                roots.get(&head).cloned()
            };
            if let Some(m) = module.filter(|m| m != me && modules.contains(m)) {
                out.insert(m);
            }
        }
    }
    out
}

/// The import graph of the crate at `src`: module -> the modules it imports.
fn import_graph(src: &std::path::Path) -> BTreeMap<String, BTreeSet<String>> {
    // The crate root: a library's lib.rs, else a binary's main.rs.
    let root = ["lib", "main"]
        .into_iter()
        .find(|r| src.join(format!("{r}.rs")).exists())
        .unwrap();
    let lib = std::fs::read_to_string(src.join(format!("{root}.rs"))).unwrap();
    let files = sources(src);
    let modules: BTreeSet<String> = files
        .iter()
        .map(|(m, _)| m.clone())
        .filter(|m| m != root)
        .collect();
    let roots = reexports(&lib);
    let mut graph: BTreeMap<String, BTreeSet<String>> = modules
        .iter()
        .map(|m| (m.clone(), BTreeSet::new()))
        .collect();
    for (m, f) in files.iter().filter(|(m, _)| m != root) {
        let text = std::fs::read_to_string(f).unwrap();
        let d = deps(&text, m, &modules, &roots);
        graph.get_mut(m).unwrap().extend(d);
    }
    graph
}

#[test]
fn no_two_modules_of_a_crate_import_each_other_directly_or_in_a_loop() {
    let all = crates();
    assert!(all.len() >= 11, "{all:?}");
    let loops: Vec<String> = all
        .iter()
        .filter_map(|src| {
            let graph = import_graph(src);
            std::panic::catch_unwind(|| check(src, &graph))
                .err()
                .map(|e| e.downcast_ref::<String>().cloned().unwrap_or_default())
        })
        .collect();
    assert!(loops.is_empty(), "{}", loops.join("\n"));
    // The scan sees imports: the fitter takes the agents' state from `agent`.
    let rt = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../runtime/src");
    assert!(import_graph(&rt)["fitter"].contains("agent"));
}

#[test]
fn a_loop_is_found() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.insert("a".into(), ["b".to_owned()].into());
    g.insert("b".into(), ["c".to_owned()].into());
    g.insert("c".into(), ["a".to_owned()].into());
    let r = std::panic::catch_unwind(|| check(std::path::Path::new("x"), &g));
    assert!(r.is_err(), "a -> b -> c -> a is a loop");
    g.insert("c".into(), BTreeSet::new());
    check(std::path::Path::new("x"), &g);
}

/// Panics on a cycle of `graph`, naming it.
fn check(src: &std::path::Path, graph: &BTreeMap<String, BTreeSet<String>>) {
    // Depth-first search for a cycle: the loop, when there is one.
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<String> {
        if let Some(k) = path.iter().position(|p| p == m) {
            return Some(format!("{} -> {m}", path[k..].join(" -> ")));
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_owned());
        for d in graph.get(m).into_iter().flatten() {
            if let Some(found) = visit(d, graph, path, done) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(m.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        if let Some(found) = visit(m, graph, &mut Vec::new(), &mut done) {
            panic!("{}: a loop of imports: {found}", src.display());
        }
    }
}
