//! `layout-check [WORKSPACE]`: checks every crate of the workspace (default: the one this tool
//! belongs to) by the rules of the library's doc, prints what breaks them, and exits with 1 if
//! anything does. `layout-check --edges CRATE_DIR` prints which sibling modules each module of
//! one crate uses (the map a module's doc summarises); `layout-check --write-docs [WORKSPACE]`
//! writes each module's `Uses: …; used by: …` doc line from its code.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    if std::env::args().nth(1).as_deref() == Some("--edges") {
        let dir = PathBuf::from(std::env::args_os().nth(2).unwrap_or_default());
        return match layout_check::sibling_edges(&dir) {
            Ok(edges) => {
                for (scope, graph) in edges {
                    for (from, to) in graph.iter().filter(|(_, to)| !to.is_empty()) {
                        println!(
                            "{}{from} -> {}",
                            if scope.is_empty() { String::new() } else { format!("{scope}::") },
                            to.join(", ")
                        );
                    }
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: reading {}: {e}", dir.display());
                ExitCode::from(2)
            }
        };
    }
    let write = std::env::args().nth(1).as_deref() == Some("--write-docs");
    let root = std::env::args_os()
        .nth(if write { 2 } else { 1 })
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."));
    let crates = match layout_check::workspace_crates(&root) {
        Ok(c) if !c.is_empty() => c,
        Ok(_) => {
            eprintln!("error: no crates under {}/{{crates,examples,tools}}", root.display());
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("error: reading {}: {e}", root.display());
            return ExitCode::from(2);
        }
    };
    if write {
        for c in &crates {
            match layout_check::write_docs(c) {
                Ok(changed) => changed.iter().for_each(|f| println!("wrote {}", f.display())),
                Err(e) => {
                    eprintln!("error: writing the docs of {}: {e}", c.display());
                    return ExitCode::from(2);
                }
            }
        }
    }
    let mut bad = 0;
    for c in &crates {
        match layout_check::check_crate(c) {
            Ok(problems) => {
                for p in &problems {
                    println!("{}: {p}", c.file_name().unwrap_or_default().to_string_lossy());
                }
                bad += problems.len();
            }
            Err(e) => {
                eprintln!("error: reading {}: {e}", c.display());
                return ExitCode::from(2);
            }
        }
    }
    println!("layout-check: {} crates, {bad} problems", crates.len());
    if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
