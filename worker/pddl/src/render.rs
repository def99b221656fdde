//! Human-readable rendering of diagnostics: a GNU `FILE:LINE:COL: error: message` line that
//! editors parse, then the source line with a caret under the offending text.

use std::fmt::Write as _;

use crate::diagnostic::{Diagnostic, FileRole, Location, Severity};
use crate::span::LineIndex;

/// A source text and the name to show for it (usually its path).
#[derive(Clone, Copy, Debug)]
pub struct SourceFile<'a> {
    /// Shown before `:LINE:COL`.
    pub name: &'a str,
    /// The text the diagnostics' spans point into.
    pub text: &'a str,
}

/// The inputs diagnostics may point into.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sources<'a> {
    /// The domain file.
    pub domain: Option<SourceFile<'a>>,
    /// The problem file.
    pub problem: Option<SourceFile<'a>>,
    /// The plan file.
    pub plan: Option<SourceFile<'a>>,
}

impl<'a> Sources<'a> {
    /// The file for `role`, if given.
    pub fn get(&self, role: FileRole) -> Option<SourceFile<'a>> {
        match role {
            FileRole::Domain => self.domain,
            FileRole::Problem => self.problem,
            FileRole::Plan => self.plan,
        }
    }
}

const TAB_WIDTH: usize = 4;

/// Renders one diagnostic, with its hints and notes, ending in a newline.
pub fn render(diagnostic: &Diagnostic, sources: &Sources<'_>) -> String {
    let mut out = String::new();
    let severity = match diagnostic.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    header(&mut out, &diagnostic.location, sources, severity);
    let _ = writeln!(out, "{} [{}]", diagnostic.message, diagnostic.kind.code());
    snippet(&mut out, &diagnostic.location, sources, diagnostic.label.as_deref());
    for hint in &diagnostic.hints {
        let _ = writeln!(out, "  = hint: {hint}");
    }
    for note in &diagnostic.notes {
        header(&mut out, &note.location, sources, "note");
        let _ = writeln!(out, "{}", note.message);
        snippet(&mut out, &note.location, sources, None);
    }
    out
}

/// Renders all diagnostics, separated by blank lines.
pub fn render_all(diagnostics: &[Diagnostic], sources: &Sources<'_>) -> String {
    diagnostics.iter().map(|d| render(d, sources)).collect::<Vec<_>>().join("\n")
}

fn header(out: &mut String, loc: &Location, sources: &Sources<'_>, severity: &str) {
    let name = sources.get(loc.file).map_or(default_name(loc.file), |f| f.name);
    let _ = write!(out, "{name}:{}:{}: {severity}: ", loc.start.line, loc.start.col);
}

fn default_name(role: FileRole) -> &'static str {
    match role {
        FileRole::Domain => "domain.pddl",
        FileRole::Problem => "problem.pddl",
        FileRole::Plan => "plan",
    }
}

fn snippet(out: &mut String, loc: &Location, sources: &Sources<'_>, label: Option<&str>) {
    let Some(file) = sources.get(loc.file) else { return };
    let lines = LineIndex::new(file.text);
    let line_no = loc.start.line;
    let text = lines.line_text(line_no);
    let (shown, caret_start) = expand_tabs(text, loc.start.col as usize);
    // The caret covers the span's part on its first line, at least one character.
    let width = if loc.end.line == loc.start.line {
        let (_, caret_end) = expand_tabs(text, loc.end.col as usize);
        caret_end.saturating_sub(caret_start).max(1)
    } else {
        shown.chars().count().saturating_sub(caret_start).max(1)
    };
    let (shown, caret_start, width) = clip(&shown, caret_start, width);
    let gutter = line_no.to_string().len();
    let _ = writeln!(out, "{line_no:>gutter$} | {shown}");
    let _ = write!(out, "{:gutter$} | {}{}", "", " ".repeat(caret_start), "^".repeat(width));
    match label {
        Some(label) => {
            let _ = writeln!(out, " {label}");
        }
        None => out.push('\n'),
    }
}

/// Lines longer than this are shown as a window around the caret.
const MAX_SHOWN: usize = 120;

/// Cuts a long line to a window around the caret, marking the cuts with `...`.
fn clip(shown: &str, caret: usize, width: usize) -> (String, usize, usize) {
    let chars: Vec<char> = shown.chars().collect();
    if chars.len() <= MAX_SHOWN {
        return (shown.to_string(), caret, width);
    }
    let start = caret.saturating_sub(MAX_SHOWN / 2);
    let end = (start + MAX_SHOWN).min(chars.len());
    let mut s = String::new();
    let mut caret_out = caret - start;
    if start > 0 {
        s.push_str("...");
        caret_out += 3;
    }
    s.extend(&chars[start..end]);
    if end < chars.len() {
        s.push_str("...");
    }
    (s, caret_out, width.min(end.saturating_sub(caret)).max(1))
}

/// Expands tabs in `line` and returns it with the 0-based display column of 1-based `col`.
fn expand_tabs(line: &str, col: usize) -> (String, usize) {
    let mut shown = String::with_capacity(line.len());
    let mut caret = None;
    let mut width = 0;
    for (i, c) in line.chars().enumerate() {
        if i + 1 == col {
            caret = Some(width);
        }
        if c == '\t' {
            let n = TAB_WIDTH - width % TAB_WIDTH;
            shown.extend(std::iter::repeat_n(' ', n));
            width += n;
        } else {
            shown.push(c);
            width += 1;
        }
    }
    (shown, caret.unwrap_or(width))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::DiagnosticKind;
    use crate::span::Span;

    #[test]
    fn renders_gnu_header_and_caret() {
        let text = "(define (domain d)\n\t(:predicates (p))\n)";
        let lines = LineIndex::new(text);
        let start = text.find("(p)").unwrap() + 1;
        let loc = Location::new(FileRole::Domain, &lines, Span::new(start, start + 1));
        let d = Diagnostic::error(DiagnosticKind::Suspicious, loc, "something")
            .with_label("here")
            .with_hint("try harder");
        let sources =
            Sources { domain: Some(SourceFile { name: "d.pddl", text }), ..Sources::default() };
        let expected = "\
d.pddl:2:16: error: something [suspicious]
2 |     (:predicates (p))
  |                   ^ here
  = hint: try harder
";
        assert_eq!(render(&d, &sources), expected);
    }
}
