//! Characters no PDDL text may hold, reported where they are: control characters (a NUL
//! would otherwise end up inside a name and in a written plan), U+FFFD (what a byte that is
//! not UTF-8 becomes when a file is read), and a byte-order mark anywhere but at the start
//! (one at the start is accepted: the lexer skips it).

use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location};
use crate::span::{LineIndex, Span};

/// At most this many invalid characters are reported one by one per file.
const MAX_REPORTED: usize = 10;

/// The byte-order mark.
pub const BOM: char = '\u{feff}';

/// What is wrong with `c`, if it cannot stand in PDDL text at byte `at`.
fn defect(c: char, at: usize) -> Option<String> {
    match c {
        '\t' | '\n' | '\r' | '\u{0b}' | '\u{0c}' => None,
        BOM if at == 0 => None,
        BOM => Some("a byte-order mark (U+FEFF) in the middle of the text".into()),
        '\u{fffd}' => Some(
            "U+FFFD, the replacement character: the file holds bytes that are not UTF-8 here (or this character itself), which PDDL names cannot hold".into(),
        ),
        c if c.is_control() => Some(format!(
            "control character U+{:04X}{} is not allowed in PDDL text",
            u32::from(c),
            if c == '\0' { " (NUL)" } else { "" }
        )),
        _ => None,
    }
}

/// The invalid characters of `text` (the file `role`), each at its position; after
/// [`MAX_REPORTED`] of them, one more diagnostic counts the rest.
pub fn character_defects(text: &str, role: FileRole) -> Vec<Diagnostic> {
    // Most texts are clean ASCII without control characters: one pass over the bytes.
    if text
        .bytes()
        .all(|b| (0x20..0x7f).contains(&b) || matches!(b, b'\t' | b'\n' | b'\r' | 0x0b | 0x0c))
    {
        return Vec::new();
    }
    let lines = LineIndex::new(text);
    let mut out = Vec::new();
    let mut more = 0usize;
    for (at, c) in text.char_indices() {
        let Some(message) = defect(c, at) else { continue };
        if out.len() == MAX_REPORTED {
            more += 1;
            continue;
        }
        let end = at + c.len_utf8();
        let span = Span::from_u32(
            u32::try_from(at).unwrap_or(u32::MAX),
            u32::try_from(end).unwrap_or(u32::MAX),
        );
        out.push(Diagnostic::error(
            DiagnosticKind::InvalidCharacter,
            Location::new(role, &lines, span),
            message,
        ));
    }
    if more > 0 {
        let loc = Location::new(role, &lines, Span::at(0));
        out.push(Diagnostic::error(
            DiagnosticKind::InvalidCharacter,
            loc,
            format!("... and {more} more invalid characters in this file"),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn messages(text: &str) -> Vec<(u32, String)> {
        character_defects(text, FileRole::Domain)
            .into_iter()
            .map(|d| (d.location.start.col, d.message))
            .collect()
    }

    #[test]
    fn clean_text_and_a_leading_bom_pass() {
        assert!(messages("(define (domain d))\n\t; comment\r\n").is_empty());
        assert!(messages("\u{feff}(define (domain d))").is_empty());
        assert!(messages("(define (domain café))").is_empty(), "non-ASCII letters are names");
    }

    #[test]
    fn control_characters_replacements_and_inner_boms_are_located() {
        let found = messages("(a\0b \u{fffd} \u{feff}\u{7})");
        assert_eq!(found.len(), 4, "{found:?}");
        assert_eq!(found[0].0, 3);
        assert!(found[0].1.contains("U+0000 (NUL)"), "{found:?}");
        assert!(found[1].1.starts_with("U+FFFD"), "{found:?}");
        assert!(found[2].1.contains("byte-order mark"), "{found:?}");
        assert!(found[3].1.contains("U+0007"), "{found:?}");
    }

    #[test]
    fn a_flood_is_counted_not_listed() {
        let found = messages(&"\0".repeat(25));
        assert_eq!(found.len(), MAX_REPORTED + 1);
        assert_eq!(found[MAX_REPORTED].1, "... and 15 more invalid characters in this file");
    }
}
