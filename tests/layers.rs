//! The library's layering, read from its source: no import cycle between sibling modules at any
//! level of the module tree (`src/lib.rs` and every `mod` below it), and no file in `src/` over
//! 400 lines.
//!
//! A module depends on another when it names it in a `use` or an inline path (`crate::…`,
//! `super::…`, `self::…`, or a child module's name); a path through a re-export (`pub use`) counts
//! for the module that defines the item. At each level the children of one module form a graph
//! (a child stands for its whole subtree); a child naming its parent's own items, or a parent its
//! children, is containment, not layering. `#[cfg(test)]` modules, comments and string contents
//! are ignored. `cargo test --release --test layers -- --nocapture` prints the graph, level by
//! level.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Most lines a source file may have (the project's standard).
const MAX_LINES: usize = 400;

/// Dependencies `(scope, from, to)` known to close a cycle and waiting for their fix, left out of
/// the graph; each must still exist (the test fails once it is gone, so the entry goes too).
/// - `wing → sweep`: the crate `Error` (today in `wing.rs`) wraps `SweepError` while the sweep
///   builds `WingModel`s and returns `Error`; issue 11 moves the errors (the CLI's error wraps both).
const PENDING: &[(&str, &str, &str)] = &[];

type ModPath = Vec<String>;

/// One module file: its code with comments, strings and test modules blanked.
struct Module {
    file: PathBuf,
    code: String,
}

/// `code` with comments removed and the contents of string and char literals replaced by spaces,
/// so that braces and `::` seen afterwards are code.
fn blank(source: &str) -> String {
    let c: Vec<char> = source.chars().collect();
    let mut out = String::with_capacity(source.len());
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c[i] == 'r' && (next == Some('"') || next == Some('#')) && !c.get(i.wrapping_sub(1)).is_some_and(|p| p.is_alphanumeric() || *p == '_') {
            let hashes = c[i + 1..].iter().take_while(|&&h| h == '#').count();
            if c.get(i + 1 + hashes) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            i += 2 + hashes;
            while i < c.len() && !(c[i] == '"' && c[i + 1..].iter().take(hashes).filter(|&&h| h == '#').count() == hashes) {
                i += 1;
            }
            i += 1 + hashes;
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' && (c.get(i + 2) == Some(&'\'') || next == Some('\\')) {
            i += 1;
            while i < c.len() && c[i] != '\'' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// `code` without its `#[cfg(test)]` items (the brace block after each such attribute).
fn strip_tests(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        let Some(open) = after.find(['{', ';']) else { break };
        if after.as_bytes()[open] == b';' {
            rest = &after[open + 1..];
            continue;
        }
        let mut depth = 0;
        let mut end = after.len();
        for (k, ch) in after[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The `mod NAME;` declarations of a file's code.
fn declared_modules(code: &str) -> Vec<String> {
    let words: Vec<&str> = code.split(|ch: char| !(is_ident(ch) || ch == ';' || ch == '{')).filter(|w| !w.is_empty()).collect();
    let mut names = Vec::new();
    for pair in words.windows(2) {
        if pair[0] == "mod" {
            if let Some(name) = pair[1].strip_suffix(';') {
                names.push(name.to_string());
            }
        }
    }
    names
}

/// Reads the module tree from `src/lib.rs`.
fn load_modules(src: &Path) -> BTreeMap<ModPath, Module> {
    let mut modules = BTreeMap::new();
    let mut pending = vec![(Vec::new(), src.join("lib.rs"))];
    while let Some((path, file)) = pending.pop() {
        let source = fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let code = strip_tests(&blank(&source));
        let is_dir_module = matches!(file.file_name().and_then(|n| n.to_str()), Some("lib.rs" | "mod.rs"));
        let dir = if is_dir_module { file.parent().unwrap().to_path_buf() } else { file.with_extension("") };
        for name in declared_modules(&code) {
            let flat = dir.join(format!("{name}.rs"));
            let child = if flat.exists() { flat } else { dir.join(&name).join("mod.rs") };
            let mut child_path = path.clone();
            child_path.push(name);
            pending.push((child_path, child));
        }
        modules.insert(path, Module { file, code });
    }
    modules
}

/// One path a module names, as written: its segments and, for a `pub use`, the exported name.
struct Named {
    segments: Vec<String>,
    exported_as: Option<String>,
}

/// Expands a `use` tree (`a::{b, c::{d as e, self}}`) after `prefix`.
fn expand_use(tree: &str, prefix: &[String], public: bool, out: &mut Vec<Named>) {
    let tree = tree.trim();
    let (head, group) = match tree.find('{') {
        Some(open) => (&tree[..open], Some(&tree[open + 1..tree.rfind('}').unwrap_or(tree.len())])),
        None => (tree, None),
    };
    let mut segments = prefix.to_vec();
    let (head, alias) = match head.split_once(" as ") {
        Some((h, a)) => (h, Some(a.trim().to_string())),
        None => (head, None),
    };
    segments.extend(head.split("::").map(str::trim).filter(|s| !s.is_empty()).map(String::from));
    match group {
        None => {
            if segments.last().is_some_and(|s| s == "self") {
                segments.pop();
            }
            let exported_as = public.then(|| alias.or_else(|| segments.last().cloned())).flatten().filter(|n| n != "*");
            out.push(Named { segments, exported_as });
        }
        Some(group) => {
            let mut depth = 0;
            let mut start = 0;
            for (k, ch) in group.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand_use(&group[start..k], &segments, public, out);
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            if !group[start..].trim().is_empty() {
                expand_use(&group[start..], &segments, public, out);
            }
        }
    }
}

/// Every path a module's code names: its `use` trees and its inline `crate::`/`super::`/`self::`
/// paths.
fn named_paths(code: &str) -> Vec<Named> {
    let mut out = Vec::new();
    let mut rest = String::new();
    let mut remaining = code;
    while let Some(at) = find_word(remaining, "use") {
        rest.push_str(&remaining[..at]);
        let before = remaining[..at].trim_end();
        let public = before.ends_with("pub") || before.ends_with(')') && before.rsplit_once("pub").is_some_and(|(_, r)| r.starts_with('('));
        let end = remaining[at..].find(';').map_or(remaining.len(), |e| at + e);
        expand_use(&remaining[at + 3..end], &[], public, &mut out);
        remaining = &remaining[(end + 1).min(remaining.len())..];
    }
    rest.push_str(remaining);
    for root in ["crate", "super", "self"] {
        let mut from = 0;
        while let Some(at) = find_word(&rest[from..], root) {
            let start = from + at;
            let path: String = rest[start..].chars().take_while(|&ch| is_ident(ch) || ch == ':').collect();
            from = start + path.len().max(1);
            if path.contains("::") {
                out.push(Named { segments: path.split("::").filter(|s| !s.is_empty()).map(String::from).collect(), exported_as: None });
            }
        }
    }
    out
}

/// The byte offset of `word` standing alone in `text`.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(at) = text[from..].find(word) {
        let start = from + at;
        let end = start + word.len();
        let before_ok = !text[..start].chars().next_back().is_some_and(|ch| is_ident(ch) || ch == ':');
        let after_ok = !text[end..].chars().next().is_some_and(is_ident);
        if before_ok && after_ok {
            return Some(start);
        }
        from = end;
    }
    None
}

/// The library's module graph.
struct Graph {
    modules: BTreeMap<ModPath, Module>,
    /// Per module: re-exported name → the path it names, as written.
    exports: BTreeMap<ModPath, BTreeMap<String, Vec<String>>>,
}

impl Graph {
    fn new(src: &Path) -> Graph {
        let modules = load_modules(src);
        let exports = modules
            .iter()
            .map(|(path, m)| {
                let names = named_paths(&m.code).into_iter().filter_map(|n| n.exported_as.map(|e| (e, n.segments))).collect();
                (path.clone(), names)
            })
            .collect();
        Graph { modules, exports }
    }

    /// The module that defines what `segments` names from module `from`; `None` outside the crate.
    fn resolve(&self, from: &[String], segments: &[String], depth: usize) -> Option<ModPath> {
        let mut current: ModPath = from.to_vec();
        let mut rest = segments;
        match rest.first().map(String::as_str) {
            Some("crate") => {
                current.clear();
                rest = &rest[1..];
            }
            Some("self") => rest = &rest[1..],
            Some("super") => {
                while rest.first().is_some_and(|s| s == "super") {
                    current.pop();
                    rest = &rest[1..];
                }
            }
            Some(first) if self.modules.contains_key(&[from, &[first.to_string()]].concat()) => {}
            _ => return None,
        }
        for segment in rest {
            let mut child = current.clone();
            child.push(segment.clone());
            if self.modules.contains_key(&child) {
                current = child;
                continue;
            }
            let target = self.exports.get(&current).and_then(|e| e.get(segment));
            return match target {
                Some(target) if depth < 16 => self.resolve(&current, target, depth + 1).or(Some(current)),
                _ => Some(current),
            };
        }
        Some(current)
    }

    /// Every dependency `from → to` with the path that makes it.
    fn edges(&self) -> Vec<(ModPath, ModPath, String)> {
        let mut edges = Vec::new();
        for (path, module) in &self.modules {
            for named in named_paths(&module.code) {
                if let Some(target) = self.resolve(path, &named.segments, 0) {
                    if &target != path {
                        edges.push((path.clone(), target, named.segments.join("::")));
                    }
                }
            }
        }
        edges
    }
}

/// The sibling graphs: per parent module, child → child with one witness (file and path) each.
fn sibling_graphs(graph: &Graph) -> BTreeMap<ModPath, BTreeMap<(String, String), String>> {
    let mut levels: BTreeMap<ModPath, BTreeMap<(String, String), String>> = BTreeMap::new();
    for (from, to, named) in graph.edges() {
        let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
        if from.len() > common && to.len() > common {
            let witness = format!("{} names {named}", graph.modules[&from].file.display());
            levels.entry(from[..common].to_vec()).or_default().entry((from[common].clone(), to[common].clone())).or_insert(witness);
        }
    }
    levels
}

/// The import cycles of `edges`: each strongly connected set of two or more modules, as one
/// cycle through it (its nodes in order, the first repeated at the end).
fn find_cycles(edges: &BTreeMap<(String, String), String>) -> Vec<Vec<String>> {
    let nodes: BTreeSet<&String> = edges.keys().flat_map(|(a, b)| [a, b]).collect();
    let reaches = |from: &String| {
        let mut seen = BTreeSet::new();
        let mut pending = vec![from];
        while let Some(n) = pending.pop() {
            for (a, b) in edges.keys() {
                if a == n && seen.insert(b) {
                    pending.push(b);
                }
            }
        }
        seen
    };
    let reach: BTreeMap<&String, BTreeSet<&String>> = nodes.iter().map(|&n| (n, reaches(n))).collect();
    let mut cycles = Vec::new();
    let mut placed = BTreeSet::new();
    for &n in &nodes {
        if placed.contains(n) || !reach[n].contains(n) {
            continue;
        }
        let component: BTreeSet<&String> = reach[n].iter().copied().filter(|m| reach[m].contains(n)).collect();
        placed.extend(component.iter().copied());
        // Walk inside the component from `n` until a node repeats.
        let mut path = vec![n];
        loop {
            let last = *path.last().unwrap();
            let next = edges.keys().find(|(a, b)| a == last && component.contains(b) && (b == n || !path.contains(&b))).map(|(_, b)| b);
            let next = next.or_else(|| edges.keys().find(|(a, b)| a == last && component.contains(b)).map(|(_, b)| b)).unwrap();
            if let Some(at) = path.iter().position(|p| *p == next) {
                let mut cycle: Vec<String> = path[at..].iter().map(|p| p.to_string()).collect();
                cycle.push(next.clone());
                cycles.push(cycle);
                break;
            }
            path.push(next);
        }
    }
    cycles
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_module_imports_a_sibling_that_imports_it_back() {
    let graph = Graph::new(&src_dir());
    let mut levels = sibling_graphs(&graph);
    for &(scope, from, to) in PENDING {
        let parent: ModPath = if scope == "crate" { Vec::new() } else { scope.split("::").map(String::from).collect() };
        let removed = levels.get_mut(&parent).and_then(|edges| edges.remove(&(from.to_string(), to.to_string())));
        assert!(removed.is_some(), "PENDING lists {scope}: {from} → {to}, which no longer exists: remove the entry");
    }
    let mut cycles = Vec::new();
    for (parent, edges) in &levels {
        for cycle in find_cycles(edges) {
            let scope = if parent.is_empty() { "crate".to_string() } else { parent.join("::") };
            let witnesses: Vec<String> = cycle.windows(2).map(|w| format!("    {} → {}: {}", w[0], w[1], edges[&(w[0].clone(), w[1].clone())])).collect();
            cycles.push(format!("in {scope}: {}\n{}", cycle.join(" → "), witnesses.join("\n")));
        }
    }
    for (parent, edges) in &levels {
        println!("in {}:", if parent.is_empty() { "crate".to_string() } else { parent.join("::") });
        let mut by_module: BTreeMap<&String, Vec<&String>> = BTreeMap::new();
        for (a, b) in edges.keys() {
            by_module.entry(a).or_default().push(b);
        }
        for (module, deps) in by_module {
            println!("  {module} → {}", deps.iter().map(|d| d.as_str()).collect::<Vec<_>>().join(", "));
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_checker_sees_a_cycle_through_a_re_export() {
    // A fixture crate: `b` names `a::X` through `a`'s re-export of `a::inner::X`, `a::inner` names `b`.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    fs::write(src.join("lib.rs"), "pub mod a;\npub mod b;\n// use crate::b; (a comment)\n").unwrap();
    fs::create_dir(src.join("a")).unwrap();
    fs::write(src.join("a/mod.rs"), "mod inner;\npub use inner::X;\n#[cfg(test)]\nmod tests { use crate::b::Y; }\n").unwrap();
    fs::write(src.join("a/inner.rs"), "pub struct X;\nfn f() -> usize { crate::b::Y::size(\"crate::a\") }\n").unwrap();
    fs::write(src.join("b.rs"), "use crate::a::{X};\npub struct Y;\n").unwrap();
    let levels = sibling_graphs(&Graph::new(src));
    let top = &levels[&Vec::new()];
    assert!(top.contains_key(&("b".into(), "a".into())) && top.contains_key(&("a".into(), "b".into())), "{top:?}");
    assert_eq!(find_cycles(top), vec![vec!["a".to_string(), "b".into(), "a".into()]]);
    // Without the inline path only `b → a` remains: no cycle (test modules, comments and strings don't count).
    fs::write(src.join("a/inner.rs"), "pub struct X;\nfn f() -> &'static str { \"crate::b\" }\n").unwrap();
    let levels = sibling_graphs(&Graph::new(src));
    assert!(find_cycles(&levels[&Vec::new()]).is_empty());
}

#[test]
fn no_source_file_is_over_400_lines() {
    let mut long = Vec::new();
    let mut pending = vec![src_dir()];
    while let Some(dir) = pending.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let lines = fs::read_to_string(&path).unwrap().lines().count();
                if lines > MAX_LINES {
                    long.push(format!("{}: {lines} lines", path.display()));
                }
            }
        }
    }
    long.sort();
    assert!(long.is_empty(), "files over {MAX_LINES} lines (split them by concept):\n{}", long.join("\n"));
}
