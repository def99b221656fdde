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

/// Byte classes: 0 word, 1 whitespace, 2 `(`, 3 `)`, 4 `;`.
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
    t
};

/// Splits `text` into tokens.
pub fn tokenize(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::with_capacity(bytes.len() / 5 + 16);
    let mut i = 0;
    let n = bytes.len();
    while i < n {
        match CLASS[bytes[i] as usize] {
            1 => i += 1,
            2 => {
                tokens.push(Token { kind: TokenKind::Open, span: Span::new(i, i + 1) });
                i += 1;
            }
            3 => {
                tokens.push(Token { kind: TokenKind::Close, span: Span::new(i, i + 1) });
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
                while i < n && CLASS[bytes[i] as usize] == 0 && bytes[i] != b'?' {
                    i += 1;
                }
                tokens.push(Token { kind: TokenKind::Word, span: Span::new(start, i) });
            }
        }
    }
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
