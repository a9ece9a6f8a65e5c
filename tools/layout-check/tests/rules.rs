//! The rules on a crate made to break each of them, and on this workspace, which keeps them.

use std::fs;
use std::path::{Path, PathBuf};

/// A crate under the system's temporary folder with the given files (relative to the crate).
fn fixture(name: &str, files: &[(&str, String)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("layout-check-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    for (path, text) in files {
        let p = dir.join(path);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(p, text).unwrap();
    }
    dir
}

#[test]
fn a_cycle_a_bare_shader_folder_and_a_long_file_are_each_found() {
    let long = "fn f() {}\n".repeat(layout_check::MAX_LINES + 1);
    let tests_aside = format!("fn g() {{}}\n#[cfg(test)]\nmod tests {{\n{}}}\n", "    use crate::a::A;\n".repeat(700));
    let dir = fixture(
        "broken",
        &[
            ("src/lib.rs", "mod a;\nmod b;\nmod c;\nmod long;\nmod fine;\n#[cfg(test)]\nmod checks;\n".into()),
            ("src/a.rs", "use crate::b::B;\npub struct A;\n".into()),
            ("src/b.rs", "pub struct B;\nfn f() { super::c::C; }\n".into()),
            ("src/c/mod.rs", "pub struct C;\nuse crate::{a::A as _};\n".into()),
            ("src/long.rs", long),
            ("src/fine.rs", tests_aside),
            ("src/checks.rs", format!("use crate::a::A;\n{}", "\n".repeat(700))),
            ("src/shaders/x.wgsl", "fn x() {}\n".into()),
        ],
    );
    let problems = layout_check::check_crate(&dir).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(problems.len(), 3, "{problems:#?}");
    assert!(problems[0].starts_with("src/long.rs: 601 lines"), "{}", problems[0]);
    assert_eq!(problems[1], "src/shaders: WGSL without Rust beside it");
    assert!(problems[2].starts_with("module cycle in the crate root: a, b, c;"), "{}", problems[2]);
}

#[test]
fn a_shader_from_another_folder_is_found_and_one_of_its_own_is_not() {
    let dir = fixture(
        "shaders",
        &[
            ("src/lib.rs", "mod m;\nconst S: &str = include_str!(\"m/x.wgsl\");\n".into()),
            ("src/m/mod.rs", "pub const X: &str = include_str!(\"x.wgsl\");\n".into()),
            ("src/m/x.wgsl", "fn x() {}\n".into()),
        ],
    );
    let problems = layout_check::check_crate(&dir).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].starts_with("src/lib.rs:2: includes m/x.wgsl"), "{}", problems[0]);
}

#[test]
fn this_workspace_keeps_the_rules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let crates = layout_check::workspace_crates(&root).unwrap();
    assert!(crates.len() >= 5, "{crates:?}");
    let mut problems = Vec::new();
    for c in &crates {
        problems.extend(layout_check::check_crate(c).unwrap().into_iter().map(|p| format!("{}: {p}", c.display())));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
