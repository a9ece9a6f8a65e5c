//! Errors a user sees: each names the file, the field and, where known, the line.
//!
//! Uses: nothing; used by: `crate`, `assets`, `geometry::mesh`, `method`, `scene::load`,
//! `scene::validate`, `scene::validate::air`, `scene::validate::contents`, `texture`.

use std::fmt;
use std::path::{Path, PathBuf};

/// An error in user input (a scene file or an asset it names). Displayed on one line as
/// `FILE:LINE: FIELD: MESSAGE` (the line and field are left out where unknown).
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file at fault (the scene file, or the asset file it names).
    pub file: PathBuf,
    /// 1-based line in `file`, where the parser knows it.
    pub line: Option<usize>,
    /// Dotted path of the field, e.g. `lights[1].cone_deg`; empty for whole-file errors.
    pub field: String,
    /// What is wrong, in plain words.
    pub message: String,
}

impl InputError {
    /// An error about a field of a file, with no line known yet.
    pub fn new(file: &Path, field: impl Into<String>, message: impl Into<String>) -> Self {
        InputError { file: file.to_path_buf(), line: None, field: field.into(), message: message.into() }
    }

    /// The same error with its line set.
    pub fn at_line(mut self, line: Option<usize>) -> Self {
        self.line = line;
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", one_line(&self.field, 80))?;
        }
        // Keep the error on one line whatever the underlying message holds.
        let message = self.message.split_whitespace().collect::<Vec<_>>().join(" ");
        write!(f, ": {}", one_line(&message, 400))
    }
}

/// `s` fit for one line of a message: control characters escaped (a quoted key may hold a
/// newline), and past `max` characters cut, saying how many were left out (a 1 MB key must not
/// make a 1 MB line).
pub fn one_line(s: &str, max: usize) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push_str(&format!("... ({} more characters)", s.chars().count() - max));
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// "unknown X; did you mean Y?" or the list of known names.
pub fn unknown_name(name: &str, known: &[&str]) -> String {
    let best = known.iter().map(|k| (strsim::jaro_winkler(name, k), *k)).max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((score, k)) if score > 0.7 => format!("unknown value \"{name}\"; did you mean \"{k}\"?"),
        _ => format!("unknown value \"{name}\"; expected one of {}", known.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_and_messages_stay_on_one_short_line() {
        let e = InputError::new(Path::new("s.toml"), "medium.\"a\nb\"", "bad\nvalue");
        assert_eq!(e.to_string(), "s.toml: medium.\"a\\nb\": bad value");
        let long = "k".repeat(1 << 20);
        let e = InputError::new(Path::new("s.toml"), long.clone(), long);
        let line = e.to_string();
        assert!(line.len() < 600 && !line.contains('\n'), "{} characters", line.len());
        assert!(line.contains(&format!("({} more characters)", (1 << 20) - 80)), "{line}");
    }
}

impl std::error::Error for InputError {}
