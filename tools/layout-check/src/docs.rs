//! The `Uses: …; used by: …` line of a module's doc: what the code says it should be, what the
//! doc says, and the doc rewritten with it.
//!
//!
//! Uses: nothing; used by: `crate`.

use std::collections::{BTreeMap, BTreeSet};

/// The widest line of the doc comment this writes (its `//! ` included).
const WIDTH: usize = 100;

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "`crate`".to_string()
    } else {
        format!("`{}`", m.join("::"))
    }
}

fn list(ms: &BTreeSet<&Vec<String>>) -> String {
    if ms.is_empty() {
        "nothing".to_string()
    } else {
        ms.iter().map(|m| name(m)).collect::<Vec<_>>().join(", ")
    }
}

/// The line for `module` from every module's uses (`None` for the crate root). Its users are
/// its parent (which declares it; `crate` for the root) and every module whose uses name it.
pub fn uses_line(module: &[String], uses: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<String> {
    let (_, parent) = module.split_last()?;
    let mine: BTreeSet<&Vec<String>> = uses.get(module).into_iter().flatten().collect();
    let parent = parent.to_vec();
    let users: BTreeSet<&Vec<String>> = uses
        .iter()
        .filter(|(_, targets)| targets.iter().any(|t| t == module))
        .map(|(m, _)| m)
        .chain(std::iter::once(&parent))
        .collect();
    Some(format!("Uses: {}; used by: {}.", list(&mine), list(&users)))
}

/// The `Uses:` line the doc of `text` holds (its wrapped lines joined), if any.
pub fn written_uses(text: &str) -> Option<String> {
    let doc: Vec<&str> = text.lines().take_while(|l| l.starts_with("//!")).collect();
    let start = doc.iter().position(|l| l.starts_with("//! Uses:"))?;
    let mut parts = Vec::new();
    for l in &doc[start..] {
        let body = l.trim_start_matches("//!").trim();
        if body.is_empty() {
            break;
        }
        parts.push(body);
    }
    Some(parts.join(" "))
}

/// `line` wrapped into `//!` lines of at most [`WIDTH`] characters (a name is never cut).
fn wrapped(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::from("//!");
    for word in line.split(' ') {
        if current.len() + 1 + word.len() > WIDTH && current != "//!" {
            out.push(std::mem::replace(&mut current, String::from("//!")));
        }
        current.push(' ');
        current.push_str(word);
    }
    out.push(current);
    out
}

/// `text` with its doc's `Uses:` paragraph replaced by `line` (or, where it has none, added as
/// the doc's last paragraph); unchanged where it has no doc (what a module holds is for a person
/// to write).
pub fn with_uses(text: &str, line: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let doc_end = lines.iter().position(|l| !l.starts_with("//!")).unwrap_or(lines.len());
    if doc_end == 0 {
        return text.to_string();
    }
    let mut out: Vec<String> = Vec::new();
    let start = lines[..doc_end].iter().position(|l| l.starts_with("//! Uses:"));
    match start {
        Some(s) => {
            let end = (s..doc_end).find(|&k| lines[k].trim_start_matches("//!").trim().is_empty()).unwrap_or(doc_end);
            out.extend(lines[..s].iter().map(|l| l.to_string()));
            out.extend(wrapped(line));
            out.extend(lines[end..].iter().map(|l| l.to_string()));
        }
        None => {
            out.extend(lines[..doc_end].iter().map(|l| l.to_string()));
            out.push("//!".into());
            out.extend(wrapped(line));
            out.extend(lines[doc_end..].iter().map(|l| l.to_string()));
        }
    }
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(s: &str) -> Vec<String> {
        s.split("::").map(String::from).collect()
    }

    #[test]
    fn the_line_names_uses_and_users_and_round_trips_through_a_doc() {
        let uses: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = [
            (m("a"), [m("b::c"), m("d")].into_iter().collect()),
            (m("b::c"), BTreeSet::new()),
            (m("d"), [m("b::c")].into_iter().collect()),
        ]
        .into_iter()
        .collect();
        assert_eq!(uses_line(&m("a"), &uses).unwrap(), "Uses: `b::c`, `d`; used by: `crate`.");
        assert_eq!(uses_line(&m("b::c"), &uses).unwrap(), "Uses: nothing; used by: `a`, `b`, `d`.");
        assert_eq!(uses_line(&[], &uses), None);
        let long = format!("Uses: {}; used by: nothing.", vec!["`some::module`"; 12].join(", "));
        let text = "//! What it holds.\n\nuse x;\n";
        let once = with_uses(text, &long);
        assert!(once.lines().all(|l| l.len() <= WIDTH), "{once}");
        assert_eq!(written_uses(&once).unwrap(), long);
        let twice = with_uses(&once, "Uses: nothing; used by: nothing.");
        assert_eq!(twice, "//! What it holds.\n//!\n//! Uses: nothing; used by: nothing.\n\nuse x;\n");
        assert_eq!(written_uses(text), None);
        assert_eq!(with_uses("use x;\n", &long), "use x;\n");
    }
}
