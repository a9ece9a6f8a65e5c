//! Errors a user sees: each names the file, the field and, where known, the line.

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
            write!(f, ": {}", self.field)?;
        }
        // Keep the error on one line whatever the underlying message holds.
        let message = self.message.split_whitespace().collect::<Vec<_>>().join(" ");
        write!(f, ": {message}")
    }
}

impl std::error::Error for InputError {}
