//! The lexer: parentheses and words, comments and whitespace skipped. It never fails: every
//! byte is part of a token, a comment or whitespace.

use crate::span::Span;

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// `(`
    Open,
    /// `)`
    Close,
    /// A maximal run of bytes that are neither whitespace, parentheses nor `;`: a name,
    /// `?variable`, `:keyword`, number or `-`. A `?` always starts a new word, as in Fast
    /// Downward (`(aircraft?a)` is `aircraft` and `?a`).
    Word,
}

/// A token and where it is.
#[derive(Clone, Copy, Debug)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Where it is.
    pub span: Span,
}

/// Byte classes: 0 word, 1 whitespace, 2 `(`, 3 `)`, 4 `;`, 5 `?` (starts a word, ends
/// the one before).
const CLASS: [u8; 256] = {
    let mut t = [0u8; 256];
    t[b' ' as usize] = 1;
    t[b'\t' as usize] = 1;
    t[b'\n' as usize] = 1;
    t[b'\r' as usize] = 1;
    t[0x0b] = 1;
    t[0x0c] = 1;
    t[b'(' as usize] = 2;
    t[b')' as usize] = 3;
    t[b';' as usize] = 4;
    t[b'?' as usize] = 5;
    t
};

/// An incremental lexer: tokens on demand, so the parser keeps only a small window of them.
#[derive(Clone, Debug)]
pub struct Lexer<'s> {
    bytes: &'s [u8],
    pos: usize,
}

impl<'s> Lexer<'s> {
    /// A lexer at the start of `text`. Texts of 4 GiB and more are cut there (spans are
    /// 32-bit; the parser reports such a text).
    pub fn new(text: &'s str) -> Lexer<'s> {
        let bytes = text.as_bytes();
        let bytes = &bytes[..bytes.len().min(u32::MAX as usize)];
        // A UTF-8 byte-order mark at the start is not part of the text.
        let pos = if bytes.starts_with(&[0xef, 0xbb, 0xbf]) { 3 } else { 0 };
        Lexer { bytes, pos }
    }

    /// Appends up to `max` further tokens to `out`; returns how many (0 at the end).
    pub fn fill(&mut self, out: &mut Vec<Token>, max: usize) -> usize {
        let bytes = self.bytes;
        let n = bytes.len();
        let mut i = self.pos;
        let mut count = 0;
        while i < n && count < max {
            match CLASS[bytes[i] as usize] {
                1 => i += 1,
                2 => {
                    out.push(Token {
                        kind: TokenKind::Open,
                        span: Span::from_u32(i as u32, i as u32 + 1),
                    });
                    count += 1;
                    i += 1;
                }
                3 => {
                    out.push(Token {
                        kind: TokenKind::Close,
                        span: Span::from_u32(i as u32, i as u32 + 1),
                    });
                    count += 1;
                    i += 1;
                }
                4 => {
                    while i < n && bytes[i] != b'\n' && bytes[i] != b'\r' {
                        i += 1;
                    }
                }
                _ => {
                    let start = i;
                    i += 1;
                    while i < n && CLASS[bytes[i] as usize] == 0 {
                        i += 1;
                    }
                    out.push(Token {
                        kind: TokenKind::Word,
                        span: Span::from_u32(start as u32, i as u32),
                    });
                    count += 1;
                }
            }
        }
        self.pos = i;
        count
    }
}

/// Splits `text` into tokens.
pub fn tokenize(text: &str) -> Vec<Token> {
    let mut tokens = Vec::with_capacity(text.len() / 3 + 16);
    let mut lexer = Lexer::new(text);
    while lexer.fill(&mut tokens, usize::MAX) > 0 {}
    tokens
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str, expected: &[&str]) {
        let got: Vec<&str> = tokenize(text).iter().map(|t| &text[t.span.range()]).collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn splits_words_parens_and_comments() {
        check("(define)(x ?y - t)", &["(", "define", ")", "(", "x", "?y", "-", "t", ")"]);
        check("a;comment ( )\n b ; c\r d", &["a", "b", "d"]);
        check(":init\t(= (total-cost) 0)", &[":init", "(", "=", "(", "total-cost", ")", "0", ")"]);
        check("ünï ( ö", &["ünï", "(", "ö"]);
        check("(aircraft?a ?b?c)", &["(", "aircraft", "?a", "?b", "?c", ")"]);
        check("", &[]);
    }
}
