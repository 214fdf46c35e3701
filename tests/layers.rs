//! House rules on the source tree's shape, held by a test rather than by memory: no source file
//! over 600 lines; the planning core imports nothing of io, scene, render, the app or the table;
//! scene and render never call the planner; the app's panels send actions rather than assign to
//! the state; and no two files import each other, directly or round a loop.
//!
//! Imports are read as text: every `crate::...` path and every `super::...` path in the code
//! (comments and strings left out), resolved to the file that defines the module it names. A
//! `pub use` re-export is not a dependency of the file that re-exports (it only exposes), and
//! `mod x;` is a declaration, not an import; a path that names an item a `mod.rs` re-exports is
//! followed to the file the item comes from.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `src/`, by its path relative to `src/`.
fn sources() -> BTreeMap<String, String> {
    fn walk(dir: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).expect("src is readable") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(src()).expect("under src").to_path_buf();
                let text = std::fs::read_to_string(&p).expect("source is text");
                out.insert(rel.to_string_lossy().replace('\\', "/"), text);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(&src(), &mut out);
    out
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The module path of a library file (`core/plan/pivot.rs` -> `["core", "plan", "pivot"]`);
/// `None` for the binary's files.
fn module_of(file: &str) -> Option<Vec<String>> {
    if file.starts_with("bin/") {
        return None;
    }
    let mut parts: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    Some(parts)
}

/// The code of a file without comments, string literals and its `#[cfg(test)]` module (tests
/// may reach anywhere).
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // A char literal such as '"'.
            i += 3;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The use statements of `code` whose tree is re-exported (`pub use`, `pub(crate) use`, ...).
fn is_reexport(code: &str, at: usize) -> bool {
    let line_start = code[..at].rfind(['\n', ';', '{', '}']).map_or(0, |i| i + 1);
    let head = code[line_start..at].trim_start();
    head.starts_with("pub use")
        || head.starts_with("pub(crate) use")
        || head.starts_with("pub(super) use")
}

/// Every path in `code` that starts at `crate::` or `super::`, as written (brace groups of a
/// use tree expanded one level), with whether it sits in a re-export.
fn paths(code: &str) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while i < b.len() {
        let starts = (code[i..].starts_with("crate::") || code[i..].starts_with("super::"))
            && (i == 0 || !ident(b[i - 1]) && b[i - 1] != b':');
        if !starts {
            i += 1;
            continue;
        }
        let begin = i;
        while i < b.len() && (ident(b[i]) || b[i] == b':') {
            i += 1;
        }
        let prefix = code[begin..i].trim_end_matches(':').to_string();
        let reexport = is_reexport(code, begin);
        if code[i..].starts_with('{') || code[begin..i].ends_with("::") && b.get(i) == Some(&b'{') {
            // A use tree: `prefix::{a::B, c, d::{E, F}}` gives prefix::a, prefix::c, prefix::d.
            let close = matching_brace(code, i);
            for item in split_top(&code[i + 1..close]) {
                let head: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                let head = head.trim_end_matches(':');
                if !head.is_empty() && head != "self" {
                    out.push((format!("{prefix}::{head}"), reexport));
                } else if head == "self" {
                    out.push((prefix.clone(), reexport));
                }
            }
            i = close;
        } else {
            out.push((prefix, reexport));
        }
    }
    out
}

fn matching_brace(code: &str, open: usize) -> usize {
    let mut depth = 0;
    for (k, c) in code[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return open + k;
                }
            }
            _ => {}
        }
    }
    code.len()
}

fn split_top(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0, 0);
    for (k, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// The tree's modules: module path -> file.
fn modules(files: &BTreeMap<String, String>) -> BTreeMap<Vec<String>, String> {
    files
        .keys()
        .filter_map(|f| module_of(f).map(|m| (m, f.clone())))
        .collect()
}

/// The absolute module path a path written in `module` means.
fn absolute(module: &[String], path: &str) -> Vec<String> {
    let mut segs: Vec<&str> = path.split("::").collect();
    let mut base: Vec<String> = if segs[0] == "crate" {
        segs.remove(0);
        Vec::new()
    } else {
        // In a mod.rs (or lib.rs) the module is the folder; `super` is its parent.
        module.to_vec()
    };
    while segs.first() == Some(&"super") {
        segs.remove(0);
        base.pop();
    }
    base.extend(segs.iter().map(|s| s.to_string()));
    base
}

/// The file a path resolves to: the deepest module it names, followed through a `mod.rs`'s
/// re-export when the next segment is an item that file re-exports from a child.
fn resolve(
    abs: &[String],
    mods: &BTreeMap<Vec<String>, String>,
    reexports: &BTreeMap<String, BTreeMap<String, Vec<String>>>,
) -> Option<String> {
    let mut k = abs.len();
    while k > 0 && !mods.contains_key(&abs[..k]) {
        k -= 1;
    }
    if k == 0 {
        return None;
    }
    let file = mods[&abs[..k]].clone();
    if let (Some(item), Some(map)) = (abs.get(k), reexports.get(&file)) {
        if let Some(target) = map.get(item) {
            return resolve(target, mods, reexports).or(Some(file));
        }
    }
    Some(file)
}

/// For each file, the items it re-exports (`pub use a::b::C;`): item name -> absolute path.
fn reexport_map(
    files: &BTreeMap<String, String>,
) -> BTreeMap<String, BTreeMap<String, Vec<String>>> {
    let mut out = BTreeMap::new();
    for (f, text) in files {
        let Some(module) = module_of(f) else { continue };
        let code = code(text);
        let mut map = BTreeMap::new();
        for stmt in code.split(';') {
            let s = stmt.trim();
            let Some(rest) = ["pub use ", "pub(crate) use ", "pub(super) use "]
                .iter()
                .find_map(|p| s.strip_prefix(p))
            else {
                continue;
            };
            let rest: String = rest.split_whitespace().collect();
            let (prefix, items) = match rest.find('{') {
                Some(i) => (
                    rest[..i].trim_end_matches(':').to_string(),
                    split_top(&rest[i + 1..rest.len() - 1])
                        .into_iter()
                        .map(String::from)
                        .collect::<Vec<_>>(),
                ),
                None => match rest.rsplit_once("::") {
                    Some((p, item)) => (p.to_string(), vec![item.to_string()]),
                    None => continue,
                },
            };
            let prefix = if prefix.starts_with("crate") || prefix.starts_with("super") {
                prefix
            } else {
                format!("self::{prefix}")
            };
            for item in items {
                let name = item.rsplit("::").next().unwrap_or("").trim().to_string();
                if name.is_empty() || name.contains('{') {
                    continue;
                }
                let full = format!("{prefix}::{}", item.trim());
                let abs = if let Some(local) = full.strip_prefix("self::") {
                    let mut m = module.clone();
                    m.extend(local.split("::").map(String::from));
                    m
                } else {
                    absolute(&module, &full)
                };
                map.insert(name, abs);
            }
        }
        out.insert(f.clone(), map);
    }
    out
}

/// The file-to-file import graph of the library (re-exports and self-edges left out), with one
/// path that makes each edge.
fn graph(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeMap<String, String>> {
    let mods = modules(files);
    let reexports = reexport_map(files);
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for (f, text) in files {
        let Some(module) = module_of(f) else { continue };
        let entry = g.entry(f.clone()).or_default();
        for (p, reexport) in paths(&code(text)) {
            if reexport {
                continue;
            }
            let abs = absolute(&module, &p);
            if let Some(to) = resolve(&abs, &mods, &reexports) {
                // A child naming its own ancestors' module path (e.g. `super::X` defined in
                // the parent's mod.rs) is an edge like any other; a file naming itself is not.
                if &to != f {
                    entry.entry(to).or_insert(p);
                }
            }
        }
    }
    g
}

#[test]
fn the_core_imports_nothing_above_it() {
    let mut bad = Vec::new();
    for (f, text) in sources().iter().filter(|(f, _)| f.starts_with("core/")) {
        for (p, _) in paths(&code(text)) {
            for layer in ["io", "scene", "render", "app", "table"] {
                if p.starts_with(&format!("crate::{layer}")) {
                    bad.push(format!("{f}: {p}"));
                }
            }
        }
        for banned in ["wgpu::", "winit::", "egui::", "eframe::", "clap::"] {
            if code(text).contains(banned) {
                bad.push(format!("{f}: {banned}"));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "the core imports above itself:\n{}",
        bad.join("\n")
    );
}

#[test]
fn io_never_imports_the_table_report() {
    let bad: Vec<String> = sources()
        .iter()
        .filter(|(f, _)| f.starts_with("io/"))
        .flat_map(|(f, text)| {
            paths(&code(text))
                .into_iter()
                .filter(|(p, _)| p.starts_with("crate::table"))
                .map(move |(p, _)| format!("{f}: {p}"))
        })
        .collect();
    assert!(bad.is_empty(), "io imports the table:\n{}", bad.join("\n"));
}

#[test]
fn scene_and_render_never_plan() {
    let planners = [
        "crate::core::plan",
        "GraspPlanner",
        "pivot_matrix",
        "crate::core::action::simulate",
    ];
    let mut bad = Vec::new();
    for (f, text) in sources()
        .iter()
        .filter(|(f, _)| f.starts_with("scene/") || f.starts_with("render/"))
    {
        let c = code(text);
        for p in planners {
            if c.contains(p) {
                bad.push(format!("{f}: {p}"));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "the scene or the renderer plans:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_two_files_import_each_other() {
    let g = graph(&sources());
    // Strongly connected components (Tarjan), each of more than one file, is a loop.
    let nodes: Vec<&String> = g.keys().collect();
    let index_of: BTreeMap<&String, usize> =
        nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let adj: Vec<Vec<usize>> = nodes
        .iter()
        .map(|n| {
            g[*n]
                .keys()
                .filter_map(|t| index_of.get(t).copied())
                .collect()
        })
        .collect();
    let loops = components(&adj)
        .into_iter()
        .filter(|c| c.len() > 1)
        .map(|c| {
            let members: BTreeSet<usize> = c.iter().copied().collect();
            let mut edges = Vec::new();
            for &a in &c {
                for (t, p) in &g[nodes[a]] {
                    if index_of.get(t).is_some_and(|b| members.contains(b)) {
                        edges.push(format!("  {} -> {t} ({p})", nodes[a]));
                    }
                }
            }
            edges.join("\n")
        })
        .collect::<Vec<_>>();
    assert!(
        loops.is_empty(),
        "files that import each other:\n{}",
        loops.join("\n\n")
    );
}

/// Tarjan's strongly connected components.
fn components(adj: &[Vec<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        adj: &'a [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T<'_>, v: usize) {
        t.index[v] = Some(t.next);
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on[v] = true;
        for &w in &t.adj[v] {
            match t.index[w] {
                None => {
                    visit(t, w);
                    t.low[v] = t.low[v].min(t.low[w]);
                }
                Some(iw) if t.on[w] => t.low[v] = t.low[v].min(iw),
                _ => {}
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let mut c = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on[w] = false;
                c.push(w);
                if w == v {
                    break;
                }
            }
            t.out.push(c);
        }
    }
    let n = adj.len();
    let mut t = T {
        adj,
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn the_rules_find_what_they_look_for() {
    // The readers on a tree of their own: a loop, a re-export that is not one, a use tree.
    let files: BTreeMap<String, String> = [
        (
            "a/mod.rs",
            "mod b;\nmod c;\npub use b::Thing;\nuse c::helper;\n",
        ),
        (
            "a/b.rs",
            "use super::c::{helper, Other};\npub struct Thing;\n",
        ),
        (
            "a/c.rs",
            "use crate::a::Thing; // comment crate::x\npub fn helper() {}\n",
        ),
    ]
    .into_iter()
    .map(|(f, t)| (f.to_string(), t.to_string()))
    .collect();
    let g = graph(&files);
    assert!(g["a/b.rs"].contains_key("a/c.rs"), "{g:?}");
    // `crate::a::Thing` is b's, re-exported by a/mod.rs: the edge goes to b.
    assert!(g["a/c.rs"].contains_key("a/b.rs"), "{g:?}");
    assert!(
        !g["a/mod.rs"].contains_key("a/b.rs"),
        "a re-export is no import: {g:?}"
    );
    let nodes: Vec<&String> = g.keys().collect();
    let idx: BTreeMap<&String, usize> = nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let adj: Vec<Vec<usize>> = nodes
        .iter()
        .map(|n| g[*n].keys().filter_map(|t| idx.get(t).copied()).collect())
        .collect();
    assert!(
        components(&adj).iter().any(|c| c.len() == 2),
        "b and c import each other"
    );
}

/// The most lines a source file may have: past it, the concerns inside have names of their own.
const MAX_FILE_LINES: usize = 600;

#[test]
fn no_source_file_is_over_600_lines() {
    let long: Vec<String> = sources()
        .iter()
        .map(|(f, text)| (f, text.lines().count()))
        .filter(|(_, n)| *n > MAX_FILE_LINES)
        .map(|(f, n)| format!("{f}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "split these by concept:\n{}",
        long.join("\n")
    );
}

/// An assignment to the app's state (`self.state.x = ...`, `self.state.x.y += ...`), or a
/// mutable borrow of it (`&mut self.state.x`), in `code`: the panels read the state and send
/// actions. Handing the state to the action and job layer (`dispatch`, `poll`) is the door.
fn state_writes(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in code.lines() {
        let t = line.trim();
        let door = ["dispatch(&mut self.state,", "poll(&mut self.state,"]
            .iter()
            .any(|d| t.contains(d));
        if t.contains("&mut self.state") && !door {
            out.push(t.to_string());
            continue;
        }
        let Some(i) = t.find("self.state.") else {
            continue;
        };
        let rest = &t[i + "self.state.".len()..];
        let path_end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
            .unwrap_or(rest.len());
        let after = rest[path_end..].trim_start();
        let assigns = ["= ", "+=", "-=", "*=", "/="]
            .iter()
            .any(|op| after.starts_with(op))
            && !after.starts_with("==");
        if assigns {
            out.push(t.to_string());
        }
    }
    out
}

#[test]
fn the_panels_send_actions_rather_than_change_the_state() {
    let mut bad = Vec::new();
    for (f, text) in sources().iter().filter(|(f, _)| f.starts_with("app/ui/")) {
        for w in state_writes(&code(text)) {
            bad.push(format!("{f}: {w}"));
        }
    }
    assert!(
        bad.is_empty(),
        "the panels change the state:\n{}",
        bad.join("\n")
    );
    // The reader finds what it looks for.
    let sample = "let a = self.state.goal;\nself.state.clock.t = 1.0;\nui.add(x(&mut self.state.folder));\nif self.state.mode == m {}\ndispatch(&mut self.state, &mut self.jobs, a);";
    assert_eq!(state_writes(sample).len(), 2, "{:?}", state_writes(sample));
}
