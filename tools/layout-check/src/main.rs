//! `layout-check [WORKSPACE]`: checks every crate of the workspace (default: the one this tool
//! belongs to) by the rules of the library's doc, prints what breaks them, and exits with 1 if
//! anything does.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = std::env::args_os()
        .nth(1)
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
