//! PDDL highlighting for the PDDL view: a line cut into classed pieces (comments,
//! `:keywords`, `?variables`, the logical words, parentheses). Lexical only, so it never
//! fails on broken text; the pieces put together are the line exactly.

/// What a piece of a line is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Anything else (names, whitespace).
    Plain,
    /// `; ...` to the end of the line.
    Comment,
    /// `:action`, `:precondition`, ...
    Keyword,
    /// `?x`.
    Variable,
    /// `define`, `and`, `not`, `forall`, ...
    Logic,
    /// `(` or `)`.
    Paren,
}

impl Class {
    /// The CSS class (`None` for plain text).
    pub fn css(self) -> Option<&'static str> {
        match self {
            Class::Plain => None,
            Class::Comment => Some("hl-comment"),
            Class::Keyword => Some("hl-keyword"),
            Class::Variable => Some("hl-variable"),
            Class::Logic => Some("hl-logic"),
            Class::Paren => Some("hl-paren"),
        }
    }
}

const LOGIC: [&str; 13] = [
    "define", "domain", "problem", "and", "or", "not", "imply", "forall", "exists", "when",
    "either", "increase", "decrease",
];

fn is_delimiter(c: char) -> bool {
    c.is_whitespace() || c == '(' || c == ')' || c == ';'
}

/// `line` cut into pieces; adjacent plain pieces are merged.
pub fn line(line: &str) -> Vec<(Class, &str)> {
    // (class, start, end) byte ranges; plain runs merged as they come.
    let mut pieces: Vec<(Class, usize, usize)> = Vec::new();
    let mut at = 0;
    while let Some(c) = line[at..].chars().next() {
        let rest = &line[at..];
        let (class, len) = if c == ';' {
            (Class::Comment, rest.len())
        } else if c == '(' || c == ')' {
            (Class::Paren, 1)
        } else if c.is_whitespace() {
            (Class::Plain, rest.find(|c: char| !c.is_whitespace()).unwrap_or(rest.len()))
        } else {
            let len = rest.find(is_delimiter).unwrap_or(rest.len()).max(c.len_utf8());
            let word = &rest[..len];
            let class = if word.starts_with(':') {
                Class::Keyword
            } else if word.starts_with('?') {
                Class::Variable
            } else if LOGIC.iter().any(|l| l.eq_ignore_ascii_case(word)) {
                Class::Logic
            } else {
                Class::Plain
            };
            (class, len)
        };
        match pieces.last_mut() {
            Some((Class::Plain, _, end)) if class == Class::Plain => *end = at + len,
            _ => pieces.push((class, at, at + len)),
        }
        at += len;
    }
    pieces.into_iter().map(|(class, start, end)| (class, &line[start..end])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_cut_into_its_classes_and_put_back_exactly() {
        let text = "  (:action grasp :parameters (?o - obj) ; pick it up";
        let pieces = line(text);
        assert_eq!(pieces.iter().map(|(_, p)| *p).collect::<String>(), text);
        let of = |class: Class| -> Vec<&str> {
            pieces.iter().filter(|(c, _)| *c == class).map(|(_, p)| *p).collect()
        };
        assert_eq!(of(Class::Keyword), [":action", ":parameters"]);
        assert_eq!(of(Class::Variable), ["?o"]);
        assert_eq!(of(Class::Comment), ["; pick it up"]);
        assert_eq!(of(Class::Paren), ["(", "(", ")"]);
        assert_eq!(of(Class::Plain), ["  ", " grasp ", " ", " - obj", " "]);
        let logic = line("(AND (not (p)))");
        assert_eq!(logic[1], (Class::Logic, "AND"));
    }

    #[test]
    fn broken_and_unusual_text_never_fails() {
        for text in ["", ")))", ";", "?", ":", "(é ?ü)", "\t(x\u{0}y)"] {
            let pieces = line(text);
            assert_eq!(pieces.iter().map(|(_, p)| *p).collect::<String>(), text);
        }
    }
}
