//! The code's shape rules (issue 17), checked on the sources of every crate so that they hold
//! after the next change too: no source file over 800 lines, no function over 150 lines outside
//! test modules, and no cycle among the top-level modules of a crate (module A using `crate::B`
//! while B uses `crate::A`, directly or through others).
//!
//! The parsing is line-based and relies on rustfmt's layout (`cargo fmt` is part of every
//! commit): a function starts at a line `<indent>[pub[(..)] ][const ][async ][unsafe ]fn name` and
//! ends at the first later line that is `<indent>}`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 800;
const MAX_FN_LINES: usize = 150;
const CRATES: [&str; 3] = ["isph", "compare", "openfoam_cases"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The lines of a file before its `#[cfg(test)]` module (unit tests may be long).
fn non_test_lines(text: &str) -> Vec<&str> {
    text.lines().take_while(|l| l.trim() != "#[cfg(test)]").collect()
}

/// Name and length of every function in `lines`.
fn functions(lines: &[&str]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let indent = line.len() - line.trim_start().len();
        let mut rest = line.trim_start();
        for prefix in ["pub(crate) ", "pub(super) ", "pub ", "const ", "async ", "unsafe "] {
            rest = rest.strip_prefix(prefix).unwrap_or(rest);
        }
        let Some(sig) = rest.strip_prefix("fn ") else { continue };
        if line.trim_end().ends_with(';') {
            continue; // a trait method without a body
        }
        let name: String = sig.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(end) = lines[i + 1..].iter().position(|l| l.trim_end() == close) {
            out.push((name, i + 1, end + 2));
        }
    }
    out
}

/// The top-level module a source file belongs to (`lib`/`main` for the crate roots).
fn top_module(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy()
        .to_string();
    first.trim_end_matches(".rs").to_string()
}

#[test]
fn no_file_over_800_lines_and_no_function_over_150() {
    let mut breaches = Vec::new();
    for krate in CRATES {
        for file in sources(&root().join(krate).join("src")) {
            let text = std::fs::read_to_string(&file).unwrap();
            let n = text.lines().count();
            let rel = file.strip_prefix(root()).unwrap().display().to_string();
            if n > MAX_FILE_LINES {
                breaches.push(format!("{rel}: {n} lines (at most {MAX_FILE_LINES})"));
            }
            for (name, start, len) in functions(&non_test_lines(&text)) {
                if len > MAX_FN_LINES {
                    breaches.push(format!(
                        "{rel}:{start}: fn {name} has {len} lines (at most {MAX_FN_LINES})"
                    ));
                }
            }
        }
    }
    assert!(breaches.is_empty(), "shape rules broken:\n{}", breaches.join("\n"));
}

#[test]
fn the_function_finder_sees_functions_and_their_ends() {
    // the checker must be able to fail: a 3-line function, a method and a trait declaration
    let text = "fn a() {\n    1\n}\nimpl X {\n    pub fn b(&self) {\n    }\n}\ntrait T {\n    fn c();\n}\n";
    let f = functions(&non_test_lines(text));
    assert_eq!(f, vec![("a".to_string(), 1, 3), ("b".to_string(), 5, 2)]);
}

/// Edges A -> B of the modules of one crate: A's files name `crate::B`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let files = sources(src);
    let modules: BTreeSet<String> = files.iter().map(|f| top_module(src, f)).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let from = top_module(src, file);
        if from == "lib" || from == "main" {
            continue; // the roots declare and re-export every module
        }
        let text = std::fs::read_to_string(file).unwrap();
        for line in non_test_lines(&text) {
            if line.trim_start().starts_with("//") {
                continue;
            }
            let mut rest = line;
            while let Some(k) = rest.find("crate::") {
                rest = &rest[k + "crate::".len()..];
                let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if name != from && modules.contains(&name) {
                    graph.entry(from.clone()).or_default().insert(name);
                }
            }
            // `use crate::{a, b::c}`
            if let Some(k) = line.find("use crate::{") {
                let inner = &line[k + "use crate::{".len()..];
                for part in inner.split([',', '}']) {
                    let name: String = part
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if name != from && modules.contains(&name) {
                        graph.entry(from.clone()).or_default().insert(name);
                    }
                }
            }
        }
    }
    graph
}

/// One cycle of the graph, if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = path.iter().position(|p| p == n) {
            let mut c = path[k..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        if let Some(c) = visit(n, graph, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_module_cycles() {
    let mut cycles = Vec::new();
    for krate in CRATES {
        // list every cycle: report one, cut its last edge, look again
        let mut graph = module_graph(&root().join(krate).join("src"));
        while let Some(c) = find_cycle(&graph) {
            cycles.push(format!("{krate}: {}", c.join(" -> ")));
            let n = c.len();
            graph.get_mut(&c[n - 2]).unwrap().remove(&c[n - 1]);
        }
    }
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let edge = |a: &str, b: &[&str]| (a.to_string(), b.iter().map(|s| s.to_string()).collect());
    let g: BTreeMap<String, BTreeSet<String>> = [edge("a", &["b"]), edge("b", &["c"]), edge("c", &["a"])].into();
    assert_eq!(find_cycle(&g).unwrap(), ["a", "b", "c", "a"]);
    let g: BTreeMap<String, BTreeSet<String>> = [edge("a", &["b", "c"]), edge("b", &["c"])].into();
    assert_eq!(find_cycle(&g), None);
}
