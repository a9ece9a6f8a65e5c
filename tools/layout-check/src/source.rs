//! A Rust file reduced to what the checks read: its code without comments, string and
//! character literals, and without the items under `#[cfg(test)]` (a test may use any module;
//! the layout rules are about the code that ships), as tokens with their line numbers.
//!
//! Used by `paths` (the module paths a file names) and `lib` (the lines a file counts).
//!
//! Uses: nothing; used by: `crate`, `paths`.

/// One token of Rust code: an identifier or keyword, or one punctuation character (`::` is one
/// token), and the 1-based line it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub text: String,
    pub line: usize,
}

/// `text` with comments and literals blanked (newlines kept, so line numbers still hold).
pub fn blank_comments_and_literals(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    // Pushes a blank for c[i] (its newline if it is one).
    let blank = |ch: char, out: &mut String| out.push(if ch == '\n' { '\n' } else { ' ' });
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
                out.push(' ');
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            // Block comments nest in Rust.
            let mut depth = 0;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(c[i], &mut out);
                    i += 1;
                }
            }
        } else if c[i] == 'r' && matches!(c.get(i + 1), Some('"') | Some('#')) && !ident_char(prev(&c, i)) {
            // A raw string r"…" or r#"…"#: it ends at a quote followed by as many hashes.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            while j < c.len() && !(c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#'))) {
                j += 1;
            }
            let end = (j + 1 + hashes).min(c.len());
            for &ch in &c[i..end] {
                blank(ch, &mut out);
            }
            i = end;
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < c.len() && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(c.len());
            for &ch in &c[i..end] {
                blank(ch, &mut out);
            }
            i = end;
        } else if c[i] == '\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a), which stays.
            let end = if c.get(i + 1) == Some(&'\\') {
                let mut j = i + 2;
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                Some(j + 1)
            } else if c.get(i + 2) == Some(&'\'') {
                Some(i + 3)
            } else {
                None
            };
            match end {
                Some(end) => {
                    let end = end.min(c.len());
                    for &ch in &c[i..end] {
                        blank(ch, &mut out);
                    }
                    i = end;
                }
                None => {
                    out.push(c[i]);
                    i += 1;
                }
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn prev(c: &[char], i: usize) -> char {
    if i == 0 {
        ' '
    } else {
        c[i - 1]
    }
}

fn ident_char(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The tokens of code already blanked by [`blank_comments_and_literals`].
pub fn tokens(code: &str) -> Vec<Token> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ident_char(ch) {
            let start = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            out.push(Token { text: c[start..i].iter().collect(), line });
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(Token { text: "::".into(), line });
            i += 2;
        } else {
            out.push(Token { text: ch.to_string(), line });
            i += 1;
        }
    }
    out
}

/// The index just past the item that starts at `start` (after its attributes): past its `;` or
/// its balanced `{ … }`, whichever comes first at depth 0.
fn item_end(t: &[Token], start: usize) -> usize {
    let mut depth = 0usize;
    let mut i = start;
    while i < t.len() {
        match t[i].text.as_str() {
            "{" | "(" | "[" => depth += 1,
            "}" | ")" | "]" => {
                depth = depth.saturating_sub(1);
                if depth == 0 && t[i].text == "}" {
                    return i + 1;
                }
            }
            ";" if depth == 0 => return i + 1,
            _ => {}
        }
        i += 1;
    }
    t.len()
}

/// `t` without the items that carry `#[cfg(test)]` (with the attribute itself).
pub fn without_test_items(t: &[Token]) -> Vec<Token> {
    let mut out = Vec::with_capacity(t.len());
    let mut i = 0;
    while i < t.len() {
        if is_cfg_test(t, i) {
            i = item_end(t, i + 7);
        } else {
            out.push(t[i].clone());
            i += 1;
        }
    }
    out
}

/// Whether `t[i..]` starts with `#[cfg(test)]`.
fn is_cfg_test(t: &[Token], i: usize) -> bool {
    ["#", "[", "cfg", "(", "test", ")", "]"].iter().enumerate().all(|(k, w)| t.get(i + k).is_some_and(|x| x.text == *w))
}

/// The line ranges (first, last, 1-based, inclusive) of the `#[cfg(test)]` items of `text`.
pub fn test_lines(text: &str) -> Vec<(usize, usize)> {
    let t = tokens(&blank_comments_and_literals(text));
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        if is_cfg_test(&t, i) {
            let end = item_end(&t, i + 7);
            let last = t.get(end.saturating_sub(1)).map_or(t[i].line, |x| x.line);
            out.push((t[i].line, last));
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// The lines of `text` that ship: its line count less the lines of its `#[cfg(test)]` items.
pub fn shipped_lines(text: &str) -> usize {
    let all = text.lines().count();
    let tests: usize = test_lines(text).iter().map(|(a, b)| b + 1 - a).sum();
    all - tests.min(all)
}

/// The modules that `text` declares as test-only files (`#[cfg(test)] mod name;`).
pub fn test_modules(text: &str) -> Vec<String> {
    let t = tokens(&blank_comments_and_literals(text));
    let mut out = Vec::new();
    for i in 0..t.len() {
        if is_cfg_test(&t, i) {
            let mut j = i + 7;
            if t.get(j).is_some_and(|x| x.text == "pub") {
                j += 1;
            }
            if t.get(j).is_some_and(|x| x.text == "mod") && t.get(j + 2).is_some_and(|x| x.text == ";") {
                out.push(t[j + 1].text.clone());
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_and_literals_are_blanked_and_lines_kept() {
        let text =
            "a // crate::x\n/* crate::y /* nested */ still */ b \"crate::z\" r#\"crate::w\"# 'c' '\\n' &'a str\nc";
        let blank = blank_comments_and_literals(text);
        assert!(!blank.contains("crate"), "{blank}");
        assert_eq!(blank.lines().count(), 3);
        let t: Vec<String> = tokens(&blank).into_iter().map(|t| t.text).collect();
        assert_eq!(t, ["a", "b", "&", "'", "a", "str", "c"]);
    }

    #[test]
    fn test_items_are_dropped_and_not_counted() {
        let text = "use a;\n#[cfg(test)]\nmod tests {\n    use b;\n}\nfn f() {}\n";
        let t = without_test_items(&tokens(&blank_comments_and_literals(text)));
        let words: Vec<&str> = t.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(words, ["use", "a", ";", "fn", "f", "(", ")", "{", "}"]);
        assert_eq!(shipped_lines(text), 2);
        assert_eq!(shipped_lines("#[cfg(test)]\nmod layout;\nfn g() {}\n"), 1);
        assert_eq!(test_modules("#[cfg(test)]\nmod layout;\n#[cfg(test)]\nmod tests {}\nmod a;"), ["layout"]);
    }
}
