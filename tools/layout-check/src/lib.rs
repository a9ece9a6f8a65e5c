//! # layout-check
//!
//! The workspace's layout rules, checked on each crate's `src/` (issue 27):
//!
//! - **No module cycle.** Among the children of any module, draw an edge from `a` to `b` when
//!   code in `a` (or below it) names a path into `b` (or below it), through `use crate::…`,
//!   `super::…`, `self::…` or such a path written in the code. A strongly connected component
//!   of more than one sibling is a cycle. Items under `#[cfg(test)]` are left out: a test may
//!   use any module. A re-export (`pub use`) is read as the module that holds it, not followed.
//! - **A shader lives with its Rust.** A folder that holds `.wgsl` files holds a `.rs` file, and
//!   a Rust file includes only shaders in its own folder (`include_str!("x.wgsl")`, no `/`):
//!   the shared pieces are offered by their own folder's Rust.
//! - **No source file over [`MAX_LINES`] lines** (Rust or WGSL), its `#[cfg(test)]` items aside;
//!   files under `tests/` are not counted.
//!
//! - **Every module says what it is.** A Rust module's file begins with a `//!` comment: what
//!   it holds, and a `Uses: …; used by: …` line that names the modules of the crate it names by
//!   path (its own children and the crate root's re-exports aside) and the modules that name it (its parent, which declares it,
//!   always among them), exactly as the code has them. Methods called on a type defined
//!   elsewhere, and users in other crates, are not seen.
//!   `layout-check --write-docs` writes that line from the code; a change of what a module
//!   uses then shows in the diff of its doc.
//!
//! Test-only modules (`#[cfg(test)] mod x;`) are outside these rules.
//!
//! Run by `.ci/run` (`cargo run -p layout-check`) and by this crate's test of the workspace.

pub mod cycles;
pub mod docs;
pub mod paths;
pub mod source;

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The most lines a source file may have.
pub const MAX_LINES: usize = 600;

/// A module's path from its crate's root (empty for the root).
type ModulePath = Vec<String>;

/// The module that the file at `rel` (relative to `src/`) holds; `None` for a file that is not
/// a module of the crate rooted at `lib.rs` or `main.rs` (under `src/bin/`).
fn module_of(rel: &Path) -> Option<ModulePath> {
    let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.first().is_some_and(|p| p == "bin") {
        return None;
    }
    let (last, dirs) = parts.split_last()?;
    let stem = last.strip_suffix(".rs")?;
    let mut path = dirs.to_vec();
    match stem {
        "mod" => {}
        "lib" | "main" if dirs.is_empty() => {}
        _ => path.push(stem.to_string()),
    }
    Some(path)
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    let mut entries: Vec<_> = fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            files(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

/// The deepest module of `modules` that `path` names (a prefix of it).
fn module_named<'a>(modules: &'a BTreeSet<ModulePath>, path: &[String]) -> &'a [String] {
    let mut best: &[String] = &[];
    for n in 1..=path.len() {
        match modules.get(&path[..n].to_vec()) {
            Some(m) => best = m,
            None => break,
        }
    }
    best
}

/// The edges between sibling modules of one crate: by scope (the parent module's path, joined
/// by `::`, empty for the root), each module to the siblings it names.
pub fn sibling_edges(crate_dir: &Path) -> io::Result<BTreeMap<String, BTreeMap<String, Vec<String>>>> {
    let edges = analyse(crate_dir)?.edges;
    Ok(edges.into_iter().map(|(scope, g)| (scope.join("::"), g)).collect())
}

/// What the rules found wrong in one crate, one line each (empty when it keeps them).
pub fn check_crate(crate_dir: &Path) -> io::Result<Vec<String>> {
    let Analysis { mut problems, edges, witness, files, uses } = analyse(crate_dir)?;
    for (module, file) in &files {
        let Some(expected) = docs::uses_line(module, &uses) else { continue };
        let text = fs::read_to_string(file)?;
        if !text.starts_with("//!") {
            continue; // reported as a module without a doc
        }
        let found = docs::written_uses(&text);
        if found.as_deref() != Some(expected.as_str()) {
            let shown = file.strip_prefix(crate_dir).unwrap_or(file).display();
            problems.push(match found {
                None => format!("{shown}: its doc has no `{expected}`"),
                Some(found) => format!("{shown}: its doc says `{found}`, the code `{expected}`"),
            });
        }
    }
    for (scope, graph) in &edges {
        for cycle in cycles::cycles(graph) {
            let at = if scope.is_empty() { "the crate root".to_string() } else { scope.join("::") };
            let mut why = Vec::new();
            for a in &cycle {
                for b in &graph[a] {
                    if cycle.contains(b) {
                        why.push(format!("{a} -> {b} ({})", witness[&(scope.clone(), a.clone(), b.clone())]));
                    }
                }
            }
            problems.push(format!("module cycle in {at}: {}; {}", cycle.join(", "), why.join("; ")));
        }
    }
    Ok(problems)
}

type Edges = BTreeMap<ModulePath, BTreeMap<String, Vec<String>>>;
type Witness = BTreeMap<(ModulePath, String, String), String>;

/// What one crate's analysis gives besides its problems: each module's file and the modules it
/// names that are neither its ancestors nor inside it (the `Uses:` of its doc).
struct Analysis {
    problems: Vec<String>,
    edges: Edges,
    witness: Witness,
    files: BTreeMap<ModulePath, PathBuf>,
    uses: BTreeMap<ModulePath, BTreeSet<ModulePath>>,
}

/// The per-file problems (sizes, shader folders and includes), the sibling edges, and for
/// each edge the first place that draws it.
fn analyse(crate_dir: &Path) -> io::Result<Analysis> {
    let src = crate_dir.join("src");
    let mut all = Vec::new();
    files(&src, &mut all)?;
    let mut problems = Vec::new();
    let shown = |p: &Path| p.strip_prefix(crate_dir).unwrap_or(p).display().to_string();

    // Modules declared test-only (`#[cfg(test)] mod x;`): none of the rules reads them.
    let mut test_only: BTreeSet<ModulePath> = BTreeSet::new();
    for f in &all {
        let rel = f.strip_prefix(&src).expect("under src");
        if let (Some(m), Some("rs")) = (module_of(rel), f.extension().and_then(|e| e.to_str())) {
            for name in source::test_modules(&fs::read_to_string(f)?) {
                let mut child = m.clone();
                child.push(name);
                test_only.insert(child);
            }
        }
    }
    let is_test_only = |rel: &Path| module_of(rel).is_some_and(|m| test_only.iter().any(|t| m.starts_with(t)));

    // Files by module, and the line counts and shader folders.
    let mut modules: BTreeMap<ModulePath, PathBuf> = BTreeMap::new();
    let mut folders: BTreeMap<PathBuf, (bool, bool)> = BTreeMap::new(); // (has .rs, has .wgsl)
    for f in &all {
        let rel = f.strip_prefix(&src).expect("under src");
        let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("");
        let folder = folders.entry(f.parent().expect("in a folder").to_path_buf()).or_default();
        if ext == "rs" {
            folder.0 = true;
        } else if ext == "wgsl" {
            folder.1 = true;
        } else {
            continue;
        }
        if ext == "rs" && is_test_only(rel) {
            continue;
        }
        let text = fs::read_to_string(f)?;
        let lines = if ext == "rs" { source::shipped_lines(&text) } else { text.lines().count() };
        if lines > MAX_LINES {
            problems.push(format!("{}: {lines} lines, more than {MAX_LINES}", shown(f)));
        }
        if ext == "rs" && !text.starts_with("//!") {
            problems.push(format!("{}: no module doc (a first line of `//!`)", shown(f)));
        }
        if ext == "rs" {
            let tests = source::test_lines(&text);
            for (n, line) in text.lines().enumerate() {
                if tests.iter().any(|&(a, b)| (a..=b).contains(&(n + 1))) {
                    continue;
                }
                let code = line.split("//").next().unwrap_or("");
                for piece in code.split("include_str!(\"").skip(1) {
                    let target = piece.split('"').next().unwrap_or("");
                    if target.ends_with(".wgsl") && target.contains('/') {
                        problems.push(format!(
                            "{}:{}: includes {target} from another folder (its folder's Rust should offer it)",
                            shown(f),
                            n + 1
                        ));
                    }
                }
            }
            if let Some(m) = module_of(rel) {
                modules.insert(m, f.clone());
            }
        }
    }
    for (folder, (rust, wgsl)) in &folders {
        if *wgsl && !rust {
            problems.push(format!("{}: WGSL without Rust beside it", shown(folder)));
        }
    }

    // Edges between siblings, each with the first place that draws it.
    let names: BTreeSet<ModulePath> = modules.keys().cloned().collect();
    let mut edges = Edges::new();
    let mut witness = Witness::new();
    let mut uses: BTreeMap<ModulePath, BTreeSet<ModulePath>> = BTreeMap::new();
    for (module, file) in &modules {
        uses.entry(module.clone()).or_default();
        let text = fs::read_to_string(file)?;
        let t = source::without_test_items(&source::tokens(&source::blank_comments_and_literals(&text)));
        for named in paths::named(module, &t) {
            let target = module_named(&names, &named.path);
            let common = module.iter().zip(target).take_while(|(a, b)| a == b).count();
            // Outside the module (its own children aside), the crate root's re-exports aside.
            if common < module.len() && !target.is_empty() {
                uses.entry(module.clone()).or_default().insert(target.to_vec());
            }
            if common >= module.len() || common >= target.len() {
                continue; // an ancestor and its descendant: not siblings
            }
            let scope = module[..common].to_vec();
            let (from, to) = (module[common].clone(), target[common].clone());
            let graph = edges.entry(scope.clone()).or_default();
            graph.entry(to.clone()).or_default();
            let out = graph.entry(from.clone()).or_default();
            if !out.contains(&to) {
                out.push(to.clone());
            }
            witness
                .entry((scope, from, to))
                .or_insert_with(|| format!("{}:{} names {}", shown(file), named.line, named.path.join("::")));
        }
    }
    Ok(Analysis { problems, edges, witness, files: modules, uses })
}

/// Writes each module's `Uses: …; used by: …` line into its doc, from its code; returns the
/// files it changed.
pub fn write_docs(crate_dir: &Path) -> io::Result<Vec<PathBuf>> {
    let Analysis { files, uses, .. } = analyse(crate_dir)?;
    let mut changed = Vec::new();
    for (module, file) in &files {
        let Some(line) = docs::uses_line(module, &uses) else { continue };
        let text = fs::read_to_string(file)?;
        let new = docs::with_uses(&text, &line);
        if new != text {
            fs::write(file, new)?;
            changed.push(file.clone());
        }
    }
    Ok(changed)
}

/// The crates of the workspace at `root`: every folder under `crates/`, `examples/` and
/// `tools/` with a `Cargo.toml` and a `src/`.
pub fn workspace_crates(root: &Path) -> io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for group in ["crates", "examples", "tools"] {
        let Ok(entries) = fs::read_dir(root.join(group)) else { continue };
        for e in entries {
            let p = e?.path();
            if p.join("Cargo.toml").is_file() && p.join("src").is_dir() {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}
