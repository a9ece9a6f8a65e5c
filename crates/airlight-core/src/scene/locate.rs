//! Finding where a field sits in the TOML text, for error messages: a dotted path such as
//! `lights[1].cone_deg` to its line, and a byte span (from the parser) back to the path.
//!
//! Uses: nothing; used by: `scene`, `scene::validate`.

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// 1-based line of byte offset `pos` in `text`.
pub fn line_of(text: &str, pos: usize) -> usize {
    text.as_bytes()[..pos.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(path: &str) -> Vec<Seg<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Seg::Key(key));
        }
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                out.push(Seg::Index(i));
            }
        }
    }
    out
}

/// The line of the value at `path`, or of its deepest ancestor present in the file. (Parses
/// the text; for many lookups in one text use a [`Locator`].)
#[cfg(test)]
pub fn line_of_path(text: &str, path: &str) -> Option<usize> {
    Locator::new(text).line_of_path(path)
}

/// One text parsed once for many lookups: a scene with thousands of warnings locates each in
/// the time of its path, not of the file (the whole text was parsed again per warning, which
/// made 5 000 warnings take minutes).
pub struct Locator<'a> {
    text: &'a str,
    doc: Option<Spanned<DeTable<'a>>>,
    /// Byte offset of each line's first byte.
    line_starts: Vec<usize>,
}

impl<'a> Locator<'a> {
    pub fn new(text: &'a str) -> Locator<'a> {
        let line_starts = std::iter::once(0)
            .chain(text.bytes().enumerate().filter(|(_, b)| *b == b'\n').map(|(i, _)| i + 1))
            .collect();
        Locator { text, doc: DeTable::parse(text).ok(), line_starts }
    }

    /// 1-based line of byte offset `pos`.
    pub fn line_of(&self, pos: usize) -> usize {
        let pos = pos.min(self.text.len());
        self.line_starts.partition_point(|&s| s <= pos)
    }

    /// The line of the value at `path`, or of its deepest ancestor present in the file.
    /// A locator that places nothing: for text the program made up (a glTF given alone), whose
    /// line numbers would mean nothing to the reader.
    pub fn lineless(text: &'a str) -> Locator<'a> {
        Locator { text, doc: None, line_starts: vec![0] }
    }

    pub fn line_of_path(&self, path: &str) -> Option<usize> {
        let root = self.doc.as_ref()?.get_ref();
        let mut span = None;
        let mut value: Option<&Spanned<DeValue>> = None;
        for seg in segments(path) {
            match seg {
                Seg::Key(k) => {
                    let table = match value {
                        None => root,
                        Some(v) => match v.get_ref() {
                            DeValue::Table(t) => t,
                            _ => break,
                        },
                    };
                    let Some((key, v)) = table.iter().find(|(key, _)| key.get_ref().as_ref() == k) else { break };
                    span = Some(key.span().start);
                    value = Some(v);
                }
                Seg::Index(i) => {
                    let Some(DeValue::Array(a)) = value.map(|v| v.get_ref()) else { break };
                    let Some(v) = a.get(i) else { break };
                    span = Some(v.span().start);
                    value = Some(v);
                }
            }
        }
        span.map(|s| self.line_of(s))
    }
}

/// The dotted path of the innermost value whose span holds byte offset `pos`.
pub fn path_at(text: &str, pos: usize) -> String {
    let Ok(doc) = DeTable::parse(text) else { return String::new() };
    let mut path = String::new();
    let mut table = Some(doc.get_ref());
    let mut array: Option<&toml::de::DeArray> = None;
    loop {
        let next: Option<&Spanned<DeValue>> = if let Some(t) = table.take() {
            t.iter().find(|(k, v)| k.span().contains(&pos) || v.span().contains(&pos) || table_contains(v, pos)).map(
                |(k, v)| {
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(k.get_ref());
                    v
                },
            )
        } else if let Some(a) = array.take() {
            a.iter().enumerate().find(|(_, v)| v.span().contains(&pos) || table_contains(v, pos)).map(|(i, v)| {
                path.push_str(&format!("[{i}]"));
                v
            })
        } else {
            None
        };
        match next.map(|v| v.get_ref()) {
            Some(DeValue::Table(t)) => table = Some(t),
            Some(DeValue::Array(a)) => array = Some(a),
            _ => return path,
        }
    }
}

/// Whether a table (whose own span may be empty for `[header]` tables) holds `pos` in one of
/// its entries.
fn table_contains(v: &Spanned<DeValue>, pos: usize) -> bool {
    match v.get_ref() {
        DeValue::Table(t) => {
            t.iter().any(|(k, v)| k.span().contains(&pos) || v.span().contains(&pos) || table_contains(v, pos))
        }
        DeValue::Array(a) => a.iter().any(|v| v.span().contains(&pos) || table_contains(v, pos)),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "[camera]\nfov_y_deg = 45.0\n\n[[lights]]\ntype = \"point\"\n\n[[lights]]\ntype = \"spot\"\ncone_deg = 95.0\n";

    #[test]
    fn finds_lines_of_paths() {
        assert_eq!(line_of_path(TEXT, "camera.fov_y_deg"), Some(2));
        assert_eq!(line_of_path(TEXT, "lights[1].cone_deg"), Some(9));
        assert_eq!(line_of_path(TEXT, "lights[0].type"), Some(5));
    }

    #[test]
    fn the_locator_counts_lines_as_line_of() {
        let l = Locator::new(TEXT);
        for pos in 0..=TEXT.len() + 2 {
            assert_eq!(l.line_of(pos), line_of(TEXT, pos), "offset {pos}");
        }
    }

    #[test]
    fn finds_paths_of_offsets() {
        let pos = TEXT.find("95.0").unwrap();
        assert_eq!(path_at(TEXT, pos), "lights[1].cone_deg");
    }
}
