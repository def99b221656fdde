//! The PDDL abstract syntax tree: domains, problems, conditions, effects and numeric
//! expressions, with the span of every node. Names keep their original spelling and compare
//! case-insensitively, as PDDL (and Fast Downward) treat them. The walks that many readers
//! share (conjuncts, atoms with their polarity or effect use, empty effects, initial atoms)
//! are methods of the nodes, in `visit`.

mod visit;

use smol_str::SmolStr;

pub use visit::{EffectUse, Polarity};

use crate::span::Span;

/// An identifier as written, compared case-insensitively (ASCII).
///
/// For variables the text excludes the leading `?` and the span includes it (a diagnostic on
/// a variable points at its `?` and underlines the whole `?name`); for requirements the text
/// excludes the leading `:`.
#[derive(Clone, Debug)]
pub struct Name {
    /// The original spelling.
    pub text: SmolStr,
    /// Where it is written.
    pub span: Span,
}

impl Name {
    /// A name written at `span`.
    pub fn new(text: impl Into<SmolStr>, span: Span) -> Name {
        Name { text: text.into(), span }
    }

    /// A name from a slice of the source (the parser's fast path: short names are copied
    /// inline without further inspection).
    pub fn from_source(text: &str, span: Span) -> Name {
        let text = if text.len() <= 23 { SmolStr::new_inline(text) } else { SmolStr::new(text) };
        Name { text, span }
    }

    /// The case-folded form under which the name is declared and looked up.
    pub fn key(&self) -> SmolStr {
        fold(&self.text)
    }

    /// Whether the name is `other`, ignoring ASCII case.
    pub fn is(&self, other: &str) -> bool {
        self.text.eq_ignore_ascii_case(other)
    }

    /// The original spelling.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// The case-folded form of a name: ASCII lowercase.
pub fn fold(text: &str) -> SmolStr {
    if text.bytes().any(|b| b.is_ascii_uppercase()) {
        SmolStr::new(text.to_ascii_lowercase())
    } else {
        SmolStr::new(text)
    }
}

impl PartialEq for Name {
    fn eq(&self, other: &Self) -> bool {
        self.text.eq_ignore_ascii_case(&other.text)
    }
}

impl Eq for Name {}

impl std::hash::Hash for Name {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        for b in self.text.bytes() {
            state.write_u8(b.to_ascii_lowercase());
        }
        state.write_u8(0xff);
    }
}

impl std::fmt::Display for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// A type in a typed list: a single type or `(either t1 t2 ...)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TypeRef {
    /// One named type.
    Name(Name),
    /// A union of types.
    Either(Vec<Name>, Span),
}

impl TypeRef {
    /// The named types (one, or the members of the union).
    pub fn names(&self) -> &[Name] {
        match self {
            TypeRef::Name(n) => std::slice::from_ref(n),
            TypeRef::Either(ns, _) => ns,
        }
    }

    /// Where it is written.
    pub fn span(&self) -> Span {
        match self {
            TypeRef::Name(n) => n.span,
            TypeRef::Either(_, s) => *s,
        }
    }
}

impl std::fmt::Display for TypeRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TypeRef::Name(n) => write!(f, "{n}"),
            TypeRef::Either(ns, _) => {
                f.write_str("(either")?;
                for n in ns {
                    write!(f, " {n}")?;
                }
                f.write_str(")")
            }
        }
    }
}

/// A name with an optional type, as in `?x - block` or `a b - truck`. No type means `object`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Typed {
    /// The declared name (for variables, without `?`).
    pub name: Name,
    /// Its type; `None` when the list gives none (then `object`).
    pub ty: Option<TypeRef>,
}

/// A term: a variable or a constant (object) name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Term {
    /// `?x` (the name holds `x`).
    Var(Name),
    /// An object or constant.
    Const(Name),
}

impl Term {
    /// The name, without `?` for variables.
    pub fn name(&self) -> &Name {
        match self {
            Term::Var(n) | Term::Const(n) => n,
        }
    }

    /// Where it is written.
    pub fn span(&self) -> Span {
        self.name().span
    }
}

impl std::fmt::Display for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Term::Var(n) => write!(f, "?{n}"),
            Term::Const(n) => write!(f, "{n}"),
        }
    }
}

/// A predicate or function applied to terms: `(on ?x b)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Atom {
    /// The predicate (or function) name.
    pub pred: Name,
    /// The arguments (a boxed slice: atoms are the bulk of large problems).
    pub args: Box<[Term]>,
    /// The whole `( ... )`.
    pub span: Span,
}

impl std::fmt::Display for Atom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.pred)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// A goal description (precondition, goal, effect condition, derived-predicate body).
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// What it is.
    pub kind: ConditionKind,
    /// Where it is written.
    pub span: Span,
}

/// The forms of a goal description.
#[derive(Clone, Debug, PartialEq)]
pub enum ConditionKind {
    /// An atom.
    Atom(Atom),
    /// `(= t1 t2)`: the terms denote the same object.
    Equal(Term, Term),
    /// `(not c)`.
    Not(Box<Condition>),
    /// `(and c...)`; `(and)` and `()` are true.
    And(Vec<Condition>),
    /// `(or c...)`; `(or)` is false.
    Or(Vec<Condition>),
    /// `(imply a b)`.
    Imply(Box<Condition>, Box<Condition>),
    /// `(exists (?x - t) c)`.
    Exists(Vec<Typed>, Box<Condition>),
    /// `(forall (?x - t) c)`.
    Forall(Vec<Typed>, Box<Condition>),
    /// A numeric comparison `(< a b)`, `(= (f) 3)`, ...
    Compare(CompareOp, NumExpr, NumExpr),
    /// Text that could not be read as a condition (a diagnostic says why).
    Error,
}

/// A numeric comparison operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CompareOp {
    /// `<`
    Less,
    /// `<=`
    LessEq,
    /// `=`
    Eq,
    /// `>=`
    GreaterEq,
    /// `>`
    Greater,
}

impl CompareOp {
    /// The PDDL spelling.
    pub fn symbol(self) -> &'static str {
        match self {
            CompareOp::Less => "<",
            CompareOp::LessEq => "<=",
            CompareOp::Eq => "=",
            CompareOp::GreaterEq => ">=",
            CompareOp::Greater => ">",
        }
    }
}

/// A numeric expression.
#[derive(Clone, Debug, PartialEq)]
pub enum NumExpr {
    /// A literal.
    Number(f64, Span),
    /// A function term `(f a b)` or `(total-cost)` (boxed: rare, and atoms are large).
    Fluent(Box<Atom>),
    /// `(op a b)`.
    Binary(BinaryOp, Box<NumExpr>, Box<NumExpr>, Span),
    /// `(- a)`.
    Neg(Box<NumExpr>, Span),
    /// Text that could not be read as an expression.
    Error(Span),
}

impl NumExpr {
    /// Where it is written.
    pub fn span(&self) -> Span {
        match self {
            NumExpr::Number(_, s) | NumExpr::Binary(_, _, _, s) | NumExpr::Neg(_, s) => *s,
            NumExpr::Error(s) => *s,
            NumExpr::Fluent(a) => a.span,
        }
    }
}

/// A binary arithmetic operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl BinaryOp {
    /// The PDDL spelling.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
        }
    }
}

/// An action effect.
#[derive(Clone, Debug, PartialEq)]
pub struct Effect {
    /// What it is.
    pub kind: EffectKind,
    /// Where it is written.
    pub span: Span,
}

/// The forms of an effect.
#[derive(Clone, Debug, PartialEq)]
pub enum EffectKind {
    /// `(and e...)`; `(and)` and `()` do nothing.
    And(Vec<Effect>),
    /// The atom becomes true.
    Add(Atom),
    /// `(not atom)`: the atom becomes false.
    Delete(Atom),
    /// `(forall (?x - t) e)`.
    Forall(Vec<Typed>, Box<Effect>),
    /// `(when c e)`.
    When(Condition, Box<Effect>),
    /// `(increase (total-cost) 1)` and the other numeric updates.
    Numeric(NumericOp, Atom, NumExpr),
    /// Text that could not be read as an effect.
    Error,
}

/// A numeric effect operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumericOp {
    /// `increase`
    Increase,
    /// `decrease`
    Decrease,
    /// `assign`
    Assign,
    /// `scale-up`
    ScaleUp,
    /// `scale-down`
    ScaleDown,
}

impl NumericOp {
    /// The PDDL spelling.
    pub fn keyword(self) -> &'static str {
        match self {
            NumericOp::Increase => "increase",
            NumericOp::Decrease => "decrease",
            NumericOp::Assign => "assign",
            NumericOp::ScaleUp => "scale-up",
            NumericOp::ScaleDown => "scale-down",
        }
    }
}

/// A `(:types ...)` entry: a type and its parent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TypeDecl {
    /// The declared type.
    pub name: Name,
    /// Its parent; `None` means `object`.
    pub parent: Option<TypeRef>,
}

/// A predicate declaration `(on ?x ?y - block)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PredicateDecl {
    /// The predicate.
    pub name: Name,
    /// Its typed parameters (names without `?`).
    pub params: Vec<Typed>,
    /// The whole declaration.
    pub span: Span,
}

/// A function declaration `(road-length ?a ?b - location) - number`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FunctionDecl {
    /// The function.
    pub name: Name,
    /// Its typed parameters.
    pub params: Vec<Typed>,
    /// Its value type (`number` when `None`).
    pub ty: Option<TypeRef>,
    /// The whole declaration.
    pub span: Span,
}

/// An action schema.
#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    /// The action.
    pub name: Name,
    /// Its typed parameters.
    pub params: Vec<Typed>,
    /// `:precondition`, if given.
    pub precondition: Option<Condition>,
    /// `:effect`, if given.
    pub effect: Option<Effect>,
    /// The whole `(:action ...)`.
    pub span: Span,
}

/// A derived predicate `(:derived (p ?x) body)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// The derived predicate.
    pub name: Name,
    /// Its parameters.
    pub params: Vec<Typed>,
    /// When it holds.
    pub body: Condition,
    /// The whole `(:derived ...)`.
    pub span: Span,
}

/// A `:requirement` (the name excludes the `:`).
pub type Requirement = Name;

/// A PDDL domain.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Domain {
    /// `(domain NAME)`.
    pub name: Name,
    /// `(:requirements ...)`, as written.
    pub requirements: Vec<Requirement>,
    /// `(:types ...)`.
    pub types: Vec<TypeDecl>,
    /// `(:constants ...)`.
    pub constants: Vec<Typed>,
    /// `(:predicates ...)`.
    pub predicates: Vec<PredicateDecl>,
    /// `(:functions ...)`.
    pub functions: Vec<FunctionDecl>,
    /// `(:action ...)`s, in order.
    pub actions: Vec<Action>,
    /// `(:derived ...)`s, in order.
    pub derived: Vec<Derived>,
    /// The whole `(define ...)`.
    pub span: Span,
}

impl Default for Name {
    fn default() -> Name {
        Name::new("", Span::default())
    }
}

/// An entry of `(:init ...)`.
#[derive(Clone, Debug, PartialEq)]
pub enum InitEntry {
    /// A true ground atom.
    Atom(Atom),
    /// `(not atom)`: allowed by some planners, meaningless under the closed-world assumption.
    Not(Atom, Span),
    /// `(= (f a b) 3)`: a numeric fluent's initial value.
    Assign(Atom, NumExpr, Span),
    /// Text that could not be read.
    Error(Span),
}

/// `minimize` or `maximize`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Optimization {
    /// `minimize`
    Minimize,
    /// `maximize`
    Maximize,
}

/// `(:metric minimize (total-cost))`.
#[derive(Clone, Debug, PartialEq)]
pub struct Metric {
    /// The direction.
    pub direction: Optimization,
    /// What is optimised.
    pub expr: NumExpr,
    /// The whole `(:metric ...)`.
    pub span: Span,
}

/// A PDDL problem.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Problem {
    /// `(problem NAME)`.
    pub name: Name,
    /// `(:domain NAME)`.
    pub domain: Name,
    /// `(:requirements ...)`.
    pub requirements: Vec<Requirement>,
    /// `(:objects ...)`.
    pub objects: Vec<Typed>,
    /// `(:init ...)`.
    pub init: Vec<InitEntry>,
    /// `(:goal ...)`; `None` if missing (a diagnostic says so).
    pub goal: Option<Condition>,
    /// `(:metric ...)`.
    pub metric: Option<Metric>,
    /// The whole `(define ...)`.
    pub span: Span,
}
