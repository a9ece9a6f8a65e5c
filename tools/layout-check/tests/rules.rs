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
            (
                "src/lib.rs",
                "//! Root.\nmod a;\nmod b;\nmod c;\nmod long;\nmod fine;\n#[cfg(test)]\nmod checks;\n".into(),
            ),
            ("src/a.rs", "//! A.\nuse crate::b::B;\npub struct A;\n".into()),
            ("src/b.rs", "//! B.\npub struct B;\nfn f() { super::c::C; }\n".into()),
            ("src/c/mod.rs", "pub struct C;\nuse crate::{a::A as _};\n".into()),
            ("src/long.rs", format!("//! Long.\n{long}")),
            ("src/fine.rs", format!("//! Fine.\n{tests_aside}")),
            ("src/checks.rs", format!("use crate::a::A;\n{}", "\n".repeat(700))),
            ("src/shaders/x.wgsl", "fn x() {}\n".into()),
        ],
    );
    layout_check::write_docs(&dir).unwrap();
    let problems = layout_check::check_crate(&dir).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(problems.len(), 4, "{problems:#?}");
    assert_eq!(problems[0], "src/c/mod.rs: no module doc (a first line of `//!`)");
    assert!(
        problems[1].starts_with("src/long.rs: 60") && problems[1].ends_with("lines, more than 600"),
        "{}",
        problems[1]
    );
    assert_eq!(problems[2], "src/shaders: WGSL without Rust beside it");
    assert!(problems[3].starts_with("module cycle in the crate root: a, b, c;"), "{}", problems[3]);
}

#[test]
fn a_shader_from_another_folder_is_found_and_one_of_its_own_is_not() {
    let dir = fixture(
        "shaders",
        &[
            ("src/lib.rs", "//! Root.\nmod m;\nconst S: &str = include_str!(\"m/x.wgsl\");\n".into()),
            ("src/m/mod.rs", "//! M.\npub const X: &str = include_str!(\"x.wgsl\");\n".into()),
            ("src/m/x.wgsl", "fn x() {}\n".into()),
        ],
    );
    layout_check::write_docs(&dir).unwrap();
    let problems = layout_check::check_crate(&dir).unwrap();
    fs::remove_dir_all(&dir).unwrap();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].starts_with("src/lib.rs:3: includes m/x.wgsl"), "{}", problems[0]);
}

#[test]
fn a_doc_that_no_longer_says_what_the_module_uses_is_found() {
    let dir = fixture(
        "docs",
        &[
            ("src/lib.rs", "//! Root.\nmod a;\nmod b;\n".into()),
            ("src/a.rs", "//! A.\n".into()),
            ("src/b.rs", "//! B.\n".into()),
        ],
    );
    assert_eq!(layout_check::write_docs(&dir).unwrap().len(), 2);
    assert!(layout_check::check_crate(&dir).unwrap().is_empty());
    assert_eq!(
        fs::read_to_string(dir.join("src/a.rs")).unwrap(),
        "//! A.\n//!\n//! Uses: nothing; used by: `crate`.\n"
    );
    // b starts to use a: both docs are now out of date.
    fs::write(dir.join("src/b.rs"), fs::read_to_string(dir.join("src/b.rs")).unwrap() + "use crate::a;\n").unwrap();
    let problems = layout_check::check_crate(&dir).unwrap();
    assert_eq!(
        problems,
        [
            "src/a.rs: its doc says `Uses: nothing; used by: `crate`.`, the code `Uses: nothing; used by: `crate`, `b`.`",
            "src/b.rs: its doc says `Uses: nothing; used by: `crate`.`, the code `Uses: `a`; used by: `crate`.`",
        ]
    );
    layout_check::write_docs(&dir).unwrap();
    assert!(layout_check::check_crate(&dir).unwrap().is_empty());
    fs::remove_dir_all(&dir).unwrap();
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
