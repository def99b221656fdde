//! Ground atoms and ground plan steps as text, `(name arg ...)`, and ground literals,
//! `(not (name arg ...))`: the one reader of these forms for the simulator, the learner and
//! the pipeline (which meet them in plans, demo annotations, model replies and symbolic
//! states). The lifted [`crate::plan::PlanStep`], with its spans, is the plan parser's.
//!
//! **Grammar.** Surrounding whitespace is ignored; the text is `(`, a name, any number of
//! arguments, `)`, the words separated by any whitespace. A word is any run of
//! non-whitespace characters without parentheses: the arguments of a ground atom are names,
//! never lists.
//!
//! **Case.** Names keep their spelling, as everywhere in this crate; PDDL compares names
//! case-insensitively, so [`GroundAtom::eq_ignore_ascii_case`] compares, and
//! [`GroundAtom::to_ascii_lowercase`] / [`GroundAtom::parse_lowercase`] give the lowercase
//! form that the simulator's steps and the pipeline's plans use.

use serde::{Deserialize, Serialize};

/// A ground atom `(on milk counter)`, or a ground step of a plan `(grasp milk)` (the same
/// shape: the name is the action's). Displayed as `(name a b)`: single spaces, no
/// whitespace inside the parentheses.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct GroundAtom {
    /// The predicate's (or action's) name.
    pub name: String,
    /// The arguments, in order.
    pub args: Vec<String>,
}

/// Why a text is not a ground atom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GroundAtomError {
    /// The text does not start with `(` (a bare `name arg ...` is read by
    /// [`GroundAtom::parse_bare`]).
    #[error("it does not start with `(`")]
    NotParenthesised,
    /// The text starts with `(` but does not end with `)`.
    #[error("it does not end with `)`")]
    Unclosed,
    /// There is no name: `()`, or only whitespace.
    #[error("it names nothing")]
    Empty,
    /// A `(` or `)` inside: a list where a name belongs, or a parenthesis too many.
    #[error("it holds a parenthesis inside: the arguments of a ground atom are names")]
    Nested,
}

impl GroundAtom {
    /// An atom from a name and arguments.
    pub fn new(name: &str, args: &[&str]) -> GroundAtom {
        GroundAtom { name: name.to_string(), args: args.iter().map(|a| a.to_string()).collect() }
    }

    /// Reads `(name arg ...)`, keeping the spelling.
    pub fn parse(text: &str) -> Result<GroundAtom, GroundAtomError> {
        let t = text.trim();
        let inner = t.strip_prefix('(').ok_or(GroundAtomError::NotParenthesised)?;
        let inner = inner.strip_suffix(')').ok_or(GroundAtomError::Unclosed)?;
        GroundAtom::parse_bare(inner)
    }

    /// Reads `(name arg ...)` with every word ASCII-lowercased: the form of the simulator's
    /// steps and of the pipeline's plans.
    pub fn parse_lowercase(text: &str) -> Result<GroundAtom, GroundAtomError> {
        let mut atom = GroundAtom::parse(text)?;
        atom.make_ascii_lowercase();
        Ok(atom)
    }

    /// Reads the words of an atom without its parentheses, `name arg ...`, keeping the
    /// spelling.
    pub fn parse_bare(words: &str) -> Result<GroundAtom, GroundAtomError> {
        if words.contains(['(', ')']) {
            return Err(GroundAtomError::Nested);
        }
        let mut words = words.split_whitespace().map(str::to_string);
        let name = words.next().ok_or(GroundAtomError::Empty)?;
        Ok(GroundAtom { name, args: words.collect() })
    }

    /// The atom with every word ASCII-lowercased.
    pub fn to_ascii_lowercase(&self) -> GroundAtom {
        let mut atom = self.clone();
        atom.make_ascii_lowercase();
        atom
    }

    /// Lowercases every word (ASCII) in place.
    pub fn make_ascii_lowercase(&mut self) {
        self.name.make_ascii_lowercase();
        self.args.iter_mut().for_each(|a| a.make_ascii_lowercase());
    }

    /// Whether two atoms are the same up to ASCII case (PDDL's comparison of names).
    pub fn eq_ignore_ascii_case(&self, other: &GroundAtom) -> bool {
        self.name.eq_ignore_ascii_case(&other.name)
            && self.args.len() == other.args.len()
            && self.args.iter().zip(&other.args).all(|(a, b)| a.eq_ignore_ascii_case(b))
    }

    /// The words: the name, then the arguments.
    pub fn words(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.name.as_str()).chain(self.args.iter().map(String::as_str))
    }
}

impl std::fmt::Display for GroundAtom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.name)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

impl std::str::FromStr for GroundAtom {
    type Err = GroundAtomError;

    fn from_str(text: &str) -> Result<GroundAtom, GroundAtomError> {
        GroundAtom::parse(text)
    }
}

/// A ground literal: an atom, or its negation `(not (name arg ...))`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Literal {
    /// The atom.
    pub atom: GroundAtom,
    /// `false` for `(not atom)`.
    pub positive: bool,
}

impl Literal {
    /// Reads `(name arg ...)` or `(not (name arg ...))` (`not` in any case, as PDDL's
    /// keywords), keeping the spelling of the atom.
    pub fn parse(text: &str) -> Result<Literal, GroundAtomError> {
        let t = text.trim();
        if let Some(body) = t.strip_prefix('(').map(str::trim_start)
            && let Some(keyword) = body.get(..3)
            && keyword.eq_ignore_ascii_case("not")
            && body[3..].starts_with(|c: char| c.is_whitespace() || c == '(')
        {
            let inner = body[3..].strip_suffix(')').ok_or(GroundAtomError::Unclosed)?;
            let atom = GroundAtom::parse(inner)?;
            return Ok(Literal { atom, positive: false });
        }
        Ok(Literal { atom: GroundAtom::parse(t)?, positive: true })
    }
}

impl std::fmt::Display for Literal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.positive { write!(f, "{}", self.atom) } else { write!(f, "(not {})", self.atom) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atom(name: &str, args: &[&str]) -> GroundAtom {
        GroundAtom::new(name, args)
    }

    #[test]
    fn atoms_are_read_with_any_whitespace_and_displayed_canonically() {
        for text in ["(on milk counter)", "  ( on\tmilk\n counter )  ", "(on  milk counter)"] {
            assert_eq!(GroundAtom::parse(text), Ok(atom("on", &["milk", "counter"])), "{text:?}");
        }
        let a = GroundAtom::parse("(hand_empty)").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a, atom("hand_empty", &[]));
        assert_eq!(a.to_string(), "(hand_empty)");
        let a = GroundAtom::parse(" ( grasp  milk ) ").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a.to_string(), "(grasp milk)");
        assert_eq!("(p a)".parse::<GroundAtom>(), Ok(atom("p", &["a"])));
    }

    #[test]
    fn spelling_is_kept_unless_lowercased() {
        let a = GroundAtom::parse("(Grasp Milk)").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a, atom("Grasp", &["Milk"]));
        assert_eq!(a.to_ascii_lowercase(), atom("grasp", &["milk"]));
        assert_eq!(GroundAtom::parse_lowercase("(Grasp Milk)"), Ok(atom("grasp", &["milk"])));
        assert!(a.eq_ignore_ascii_case(&atom("grasp", &["MILK"])));
        assert!(!a.eq_ignore_ascii_case(&atom("grasp", &["milk", "x"])));
        assert_eq!(a.words().collect::<Vec<_>>(), ["Grasp", "Milk"]);
    }

    #[test]
    fn malformed_atoms_say_what_is_wrong() {
        use GroundAtomError::*;
        let cases: &[(&str, GroundAtomError)] = &[
            ("", NotParenthesised),
            ("on milk counter", NotParenthesised),
            (")", NotParenthesised),
            ("(", Unclosed),
            ("(on milk", Unclosed),
            ("()", Empty),
            ("(  \t )", Empty),
            ("(not (on milk counter))", Nested),
            ("((on milk))", Nested),
            ("(on milk))", Nested),
            ("(on (milk) counter)", Nested),
        ];
        for (text, want) in cases {
            assert_eq!(GroundAtom::parse(text), Err(*want), "{text:?}");
        }
        assert!(Nested.to_string().contains("parenthesis"));
    }

    #[test]
    fn bare_words_are_an_atom_without_its_parentheses() {
        assert_eq!(
            GroundAtom::parse_bare(" inside milk  fridge"),
            Ok(atom("inside", &["milk", "fridge"]))
        );
        assert_eq!(GroundAtom::parse_bare("   "), Err(GroundAtomError::Empty));
        assert_eq!(GroundAtom::parse_bare("on (milk)"), Err(GroundAtomError::Nested));
    }

    #[test]
    fn literals_read_and_display_negations() {
        let on = atom("on", &["milk", "counter"]);
        let neg = Literal { atom: on.clone(), positive: false };
        for text in
            ["(not (on milk counter))", "(NOT(on milk counter))", " ( not  ( on milk counter ) ) "]
        {
            assert_eq!(Literal::parse(text), Ok(neg.clone()), "{text:?}");
        }
        assert_eq!(neg.to_string(), "(not (on milk counter))");
        let pos = Literal::parse("(on milk counter)").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(pos, Literal { atom: on, positive: true });
        assert_eq!(pos.to_string(), "(on milk counter)");
        // A predicate whose name starts with `not` is not a negation.
        assert_eq!(Literal::parse("(nothing a)").map(|l| l.positive), Ok(true));
        assert_eq!(Literal::parse("(not)").map(|l| l.atom.name), Ok("not".to_string()));
    }

    #[test]
    fn malformed_literals_say_what_is_wrong() {
        use GroundAtomError::*;
        assert_eq!(Literal::parse("(not (on milk)"), Err(Unclosed));
        assert_eq!(Literal::parse("(not on milk)"), Err(NotParenthesised));
        assert_eq!(Literal::parse("(not (on milk) (on bread))"), Err(Nested));
        assert_eq!(Literal::parse("(not ())"), Err(Empty));
        assert_eq!(Literal::parse("not (on milk)"), Err(NotParenthesised));
    }
}
