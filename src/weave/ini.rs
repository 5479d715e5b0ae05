//! The INI-like layer of a WIF file: sections of `key=value` lines, each remembered with its line
//! number so later checks can name it. Tolerant as real files need: section and key names in any
//! case, blank lines, `;` comment lines, CRLF or LF (or both), a UTF-8 byte-order mark, bytes that
//! are not UTF-8 (read as Latin-1). Lines of sections nobody reads are kept unchecked.

use std::collections::BTreeMap;

/// One `key=value` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The key, upper-cased and trimmed.
    pub key: String,
    /// The value as written (trimmed), comments included.
    pub value: String,
    /// 1-based line number in the file.
    pub line: usize,
}

/// One `[NAME]` section: where its header is and its lines in file order.
#[derive(Clone, Debug, Default)]
pub struct Section {
    /// Line number of the (first) header.
    pub line: usize,
    /// The `key=value` lines.
    pub lines: Vec<Line>,
    /// Lines that are neither blank, comments nor `key=value` (number, text).
    pub stray: Vec<(usize, String)>,
}

impl Section {
    /// Whether the section holds no `key=value` line (an empty section counts as absent).
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The last line with `key` (upper-case).
    pub fn get(&self, key: &str) -> Option<&Line> {
        self.lines.iter().rev().find(|l| l.key == key)
    }
}

/// A parsed file: sections by upper-cased name (a repeated section is merged into the first).
#[derive(Clone, Debug, Default)]
pub struct Ini {
    /// The sections.
    pub sections: BTreeMap<String, Section>,
    /// Content lines before the first section header (number, text).
    pub preamble: Vec<(usize, String)>,
}

/// Decodes file bytes: UTF-8 when valid, else Latin-1 (every byte one character).
pub fn decode(bytes: &[u8]) -> String {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| b as char).collect(),
    }
}

/// The value with a trailing `; comment` removed (for numbers, lists and booleans).
pub fn strip_comment(value: &str) -> &str {
    value.split(';').next().unwrap_or_default().trim()
}

impl Ini {
    /// Splits `text` into sections and lines; never fails (what a line means is checked later).
    pub fn parse(text: &str) -> Ini {
        let mut ini = Ini::default();
        let mut current: Option<String> = None;
        for (k, raw) in text.split('\n').enumerate() {
            let n = k + 1;
            let line = raw.trim_end_matches('\r').trim();
            if line.is_empty() || line.starts_with(';') {
                continue;
            }
            if let Some(rest) = line.strip_prefix('[') {
                if let Some(end) = rest.find(']') {
                    let name = rest[..end].trim().to_ascii_uppercase();
                    ini.sections.entry(name.clone()).or_insert_with(|| Section {
                        line: n,
                        ..Section::default()
                    });
                    current = Some(name);
                    continue;
                }
            }
            let Some(name) = &current else {
                ini.preamble.push((n, line.to_string()));
                continue;
            };
            let section = ini.sections.get_mut(name).expect("current section exists");
            match line.split_once('=') {
                Some((key, value)) => section.lines.push(Line {
                    key: key.trim().to_ascii_uppercase(),
                    value: value.trim().to_string(),
                    line: n,
                }),
                None => section.stray.push((n, line.to_string())),
            }
        }
        ini
    }

    /// The section `name` (upper-case) if it has any line.
    pub fn section(&self, name: &str) -> Option<&Section> {
        self.sections.get(name).filter(|s| !s.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_keys_comments_and_line_endings() {
        let text =
            "\u{feff}; made by hand\r\n[wif]\r\nVersion=1.1\r\n\r\n[Weaving]\nshafts = 4 ; four\n\
                    Rising Shed=yes\n[PRIVATE X]\nwhatever\n[weaving]\nTreadles=6\n";
        let ini = Ini::parse(&decode(text.as_bytes()));
        let w = ini.section("WEAVING").unwrap();
        assert_eq!(w.line, 5);
        assert_eq!(w.get("SHAFTS").unwrap().value, "4 ; four");
        assert_eq!(w.get("SHAFTS").unwrap().line, 6);
        assert_eq!(strip_comment(&w.get("SHAFTS").unwrap().value), "4");
        assert_eq!(w.get("TREADLES").unwrap().line, 11);
        assert_eq!(
            ini.sections["PRIVATE X"].stray,
            vec![(9, "whatever".to_string())]
        );
        assert!(ini.preamble.is_empty());
        assert_eq!(decode(b"a\xe9"), "a\u{e9}");
    }
}
