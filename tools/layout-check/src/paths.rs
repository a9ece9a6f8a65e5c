//! The paths a module's code names, made absolute: `use` trees (`use crate::a::{b, c::d}`),
//! and paths written in the code (`crate::a::f()`, `super::b::T`).
//!
//! A path is absolute from the crate's root (`["beams", "quality", "Preset"]`); `self::` and
//! `super::` are resolved against the naming module. Paths that start with an external crate
//! or a name brought in by `use` are not module paths of this crate and are left out (the `use`
//! that brought the name in is itself counted). Used by `lib`, which reads them as edges.
//!
//! Uses: `source`; used by: `crate`.

use crate::source::Token;

/// A path named on a line.
#[derive(Clone, Debug, PartialEq)]
pub struct Named {
    pub path: Vec<String>,
    pub line: usize,
}

/// Resolves the first segment of a path written in `module` (`crate`, `self`, `super`
/// repeated); `None` if it does not start with one of them.
fn anchor(module: &[String], segments: &[String]) -> Option<Vec<String>> {
    let first = segments.first()?;
    let mut base: Vec<String> = match first.as_str() {
        "crate" => Vec::new(),
        "self" => module.to_vec(),
        "super" => module[..module.len().checked_sub(1)?].to_vec(),
        _ => return None,
    };
    let mut rest = &segments[1..];
    while rest.first().is_some_and(|s| s == "super") {
        base.pop()?;
        rest = &rest[1..];
    }
    base.extend(rest.iter().filter(|s| s.as_str() != "self").cloned());
    Some(base)
}

/// Expands the use tree that starts at `t[*i]` with `prefix` already read, into `out`;
/// leaves `*i` past the tree.
fn use_tree(t: &[Token], i: &mut usize, prefix: Vec<String>, out: &mut Vec<(Vec<String>, usize)>) {
    let mut path = prefix;
    while *i < t.len() {
        let tok = &t[*i];
        match tok.text.as_str() {
            "::" => *i += 1,
            "{" => {
                *i += 1;
                loop {
                    use_tree(t, i, path.clone(), out);
                    match t.get(*i).map(|t| t.text.as_str()) {
                        Some(",") => *i += 1,
                        Some("}") => {
                            *i += 1;
                            return;
                        }
                        _ => return,
                    }
                    if t.get(*i).is_some_and(|t| t.text == "}") {
                        *i += 1;
                        return;
                    }
                }
            }
            "*" => {
                *i += 1;
                out.push((path, tok.line));
                return;
            }
            "as" => {
                *i += 2;
                out.push((path, tok.line));
                return;
            }
            "," | "}" | ";" => {
                out.push((path, tok.line));
                return;
            }
            word => {
                path.push(word.to_string());
                *i += 1;
            }
        }
    }
}

/// The absolute paths that `tokens` (the code of the module at `module`) names.
pub fn named(module: &[String], t: &[Token]) -> Vec<Named> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        if t[i].text == "use" {
            let line = t[i].line;
            i += 1;
            let mut trees = Vec::new();
            use_tree(t, &mut i, Vec::new(), &mut trees);
            for (path, _) in trees {
                if let Some(path) = anchor(module, &path) {
                    out.push(Named { path, line });
                }
            }
        } else if matches!(t[i].text.as_str(), "crate" | "super" | "self")
            && t.get(i + 1).is_some_and(|x| x.text == "::")
            && !(i > 0 && t[i - 1].text == "::")
        {
            let line = t[i].line;
            let mut segments = vec![t[i].text.clone()];
            let mut j = i + 1;
            while t.get(j).is_some_and(|x| x.text == "::")
                && t.get(j + 1).is_some_and(|x| x.text.starts_with(|c: char| c.is_alphanumeric() || c == '_'))
            {
                segments.push(t[j + 1].text.clone());
                j += 2;
            }
            if let Some(path) = anchor(module, &segments) {
                out.push(Named { path, line });
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::{blank_comments_and_literals, tokens};

    fn paths(module: &[&str], code: &str) -> Vec<String> {
        let module: Vec<String> = module.iter().map(|s| s.to_string()).collect();
        named(&module, &tokens(&blank_comments_and_literals(code))).into_iter().map(|n| n.path.join("::")).collect()
    }

    #[test]
    fn use_trees_and_written_paths_resolve_from_the_module() {
        let code = "use crate::a::{b, c::{d as e, f}, *};\nuse super::g;\nuse std::fmt;\nuse self::h::i;\n\
                    fn x() { crate::j::k(); super::super::l::m(); other::n(); }";
        assert_eq!(paths(&["p", "q"], code), ["a::b", "a::c::d", "a::c::f", "a", "p::g", "p::q::h::i", "j::k", "l::m"]);
        assert_eq!(paths(&["p"], "pub(crate) fn f() {}"), Vec::<String>::new());
    }
}
