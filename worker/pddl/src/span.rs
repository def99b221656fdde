//! Byte ranges into a source text and their translation to line:column positions.

use serde::{Deserialize, Serialize};

/// A half-open byte range `start..end` into one source text.
///
/// Spans are locations, not content: two spans always compare equal, so that AST equality is
/// structural (`parse(print(ast)) == ast` although every position moved). Use [`Span::same`]
/// to compare positions.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Span {
    /// First byte.
    pub start: u32,
    /// One past the last byte.
    pub end: u32,
}

impl PartialEq for Span {
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

impl Eq for Span {}

impl std::hash::Hash for Span {
    fn hash<H: std::hash::Hasher>(&self, _state: &mut H) {}
}

impl Span {
    /// A span from byte offsets.
    pub fn new(start: usize, end: usize) -> Span {
        Span { start: clamp_u32(start), end: clamp_u32(end.max(start)) }
    }

    /// A span from offsets already known to fit in `u32` (the lexer's texts are checked
    /// once up front).
    #[inline]
    pub(crate) fn from_u32(start: u32, end: u32) -> Span {
        Span { start, end }
    }

    /// The empty span at `offset`.
    pub fn at(offset: usize) -> Span {
        Span::new(offset, offset)
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span { start: self.start.min(other.start), end: self.end.max(other.end) }
    }

    /// Whether both spans cover the same bytes (spans otherwise always compare equal).
    pub fn same(self, other: Span) -> bool {
        self.start == other.start && self.end == other.end
    }

    /// The byte range, for slicing the source.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }

    /// Number of bytes covered.
    pub fn len(self) -> usize {
        (self.end - self.start) as usize
    }

    /// Whether the span covers no bytes.
    pub fn is_empty(self) -> bool {
        self.start == self.end
    }
}

fn clamp_u32(x: usize) -> u32 {
    u32::try_from(x).unwrap_or(u32::MAX)
}

/// A 1-based line and column; the column counts characters, not bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct LineCol {
    /// 1-based line number.
    pub line: u32,
    /// 1-based column, in Unicode scalar values.
    pub col: u32,
}

impl std::fmt::Display for LineCol {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// The start offsets of the lines of one text, to turn byte offsets into [`LineCol`]s.
#[derive(Clone, Debug)]
pub struct LineIndex<'s> {
    text: &'s str,
    line_starts: Vec<u32>,
}

impl<'s> LineIndex<'s> {
    /// Indexes the lines of `text` (`\n`, `\r\n` and lone `\r` end a line).
    pub fn new(text: &'s str) -> LineIndex<'s> {
        let bytes = text.as_bytes();
        let mut line_starts = vec![0u32];
        if !bytes.contains(&b'\r') {
            // The common case: `match_indices` finds newlines with a fast byte search.
            line_starts.extend(text.match_indices('\n').map(|(i, _)| clamp_u32(i + 1)));
            return LineIndex { text, line_starts };
        }
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' => line_starts.push(clamp_u32(i + 1)),
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => line_starts.push(clamp_u32(i + 1)),
                _ => {}
            }
            i += 1;
        }
        LineIndex { text, line_starts }
    }

    /// The text this index was built from.
    pub fn text(&self) -> &'s str {
        self.text
    }

    /// The line and column of a byte offset (clamped to the text).
    pub fn line_col(&self, offset: u32) -> LineCol {
        let offset = offset.min(clamp_u32(self.text.len()));
        let line_idx = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line_idx] as usize;
        let mut end = offset as usize;
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        let col = self.text[start..end].chars().count() + 1;
        LineCol { line: clamp_u32(line_idx + 1), col: clamp_u32(col) }
    }

    /// The text of 1-based line `line`, without its line terminator.
    pub fn line_text(&self, line: u32) -> &'s str {
        let idx = (line.max(1) - 1) as usize;
        let Some(&start) = self.line_starts.get(idx) else { return "" };
        let end = self.line_starts.get(idx + 1).map_or(self.text.len(), |&e| e as usize);
        self.text[start as usize..end].trim_end_matches(['\n', '\r'])
    }

    /// Number of lines.
    pub fn n_lines(&self) -> usize {
        self.line_starts.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_of_offsets() {
        let text = "ab\ncd\r\nef\rgh é x";
        let idx = LineIndex::new(text);
        assert_eq!(idx.line_col(0), LineCol { line: 1, col: 1 });
        assert_eq!(idx.line_col(3), LineCol { line: 2, col: 1 });
        assert_eq!(idx.line_col(4), LineCol { line: 2, col: 2 });
        assert_eq!(idx.line_col(7), LineCol { line: 3, col: 1 });
        assert_eq!(idx.line_col(10), LineCol { line: 4, col: 1 });
        // `x` follows a two-byte `é`: column counts characters.
        let x = text.find('x').unwrap() as u32;
        assert_eq!(idx.line_col(x), LineCol { line: 4, col: 6 });
        assert_eq!(idx.line_text(2), "cd");
        assert_eq!(idx.line_text(4), "gh é x");
        assert_eq!(idx.line_text(9), "");
        assert_eq!(idx.line_col(10_000).line, 4);
    }

    #[test]
    fn spans_compare_structurally() {
        assert_eq!(Span::new(1, 2), Span::new(5, 9));
        assert!(!Span::new(1, 2).same(Span::new(5, 9)));
        assert!(Span::new(1, 2).to(Span::new(5, 9)).same(Span::new(1, 9)));
    }
}
