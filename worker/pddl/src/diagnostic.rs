//! Diagnostics: what is wrong, where, and what might fix it. Values, never panics or `Err`s.

use serde::{Deserialize, Serialize};

use crate::span::{LineCol, LineIndex, Span};

/// Which input a location points into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FileRole {
    /// The domain file.
    Domain,
    /// The problem file.
    Problem,
    /// The plan file.
    Plan,
}

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// The input is wrong: planning on it is refused.
    Error,
    /// The input is accepted, but probably not what was meant.
    Warning,
}

/// What kind of problem a diagnostic reports. Serialised as a stable `snake_case` code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DiagnosticKind {
    // Syntax.
    /// The input holds no definition at all.
    EmptyInput,
    /// A token that does not fit where it stands.
    UnexpectedToken,
    /// A `(` whose `)` is missing.
    UnclosedParen,
    /// A `)` that closes more than was opened.
    ExtraCloseParen,
    /// The input ends in the middle of a construct.
    UnexpectedEof,
    /// A name was expected (an identifier that is not a keyword, variable or number).
    ExpectedName,
    /// A variable (`?x`) was expected.
    ExpectedVariable,
    /// A malformed number.
    InvalidNumber,
    /// A character no PDDL text may hold (a control character, U+FFFD where the file had
    /// bytes that are not UTF-8, a byte-order mark past the start).
    InvalidCharacter,
    /// Nesting deeper than the parser accepts.
    TooDeep,
    /// A `(:section` the language does not have.
    UnknownSection,
    /// A `:keyword` the construct does not have.
    UnknownKeyword,
    /// A section or keyword given twice.
    DuplicateSection,
    /// A `:requirement` the language does not have.
    UnknownRequirement,
    /// Text after the end of the definition.
    TrailingText,
    /// A construct the parser reads but that is not supported here (e.g. durative actions).
    UnsupportedConstruct,
    // Semantics.
    /// A predicate that is not in `(:predicates ...)`.
    UndeclaredPredicate,
    /// A type that is not in `(:types ...)`.
    UndeclaredType,
    /// An object that is neither in `(:objects ...)` nor in `(:constants ...)`.
    UndeclaredObject,
    /// A constant in the domain that is not in `(:constants ...)`.
    UndeclaredConstant,
    /// A variable that no parameter or quantifier binds.
    UndeclaredVariable,
    /// A function that is not in `(:functions ...)`.
    UndeclaredFunction,
    /// A predicate or function used with the wrong number of arguments.
    ArityMismatch,
    /// An argument whose type does not fit the declared parameter type.
    TypeMismatch,
    /// A name declared twice.
    DuplicateDeclaration,
    /// A type that is, through its parents, its own ancestor.
    CyclicType,
    /// A feature used without the requirement that enables it.
    UndeclaredRequirement,
    /// The problem names another domain.
    DomainNameMismatch,
    /// A variable in the initial state.
    NonGroundInit,
    /// A legal but suspicious construct (e.g. an action without effects).
    Suspicious,
    // Plans.
    /// A plan step naming an action the domain does not have.
    UnknownAction,
    /// A plan step with the wrong number of arguments.
    PlanArity,
    /// A plan step whose argument has the wrong type.
    PlanTypeMismatch,
    // Validation.
    /// A plan step whose precondition is false in the state it is applied in.
    PreconditionFalse,
    /// A goal condition that is false at the end of the plan.
    GoalUnmet,
    /// A plan step whose effects contradict each other or cannot be evaluated.
    InvalidEffect,
}

impl DiagnosticKind {
    /// The stable code, as in JSON.
    pub fn code(self) -> &'static str {
        use DiagnosticKind::*;
        match self {
            EmptyInput => "empty_input",
            UnexpectedToken => "unexpected_token",
            UnclosedParen => "unclosed_paren",
            ExtraCloseParen => "extra_close_paren",
            UnexpectedEof => "unexpected_eof",
            ExpectedName => "expected_name",
            ExpectedVariable => "expected_variable",
            InvalidNumber => "invalid_number",
            InvalidCharacter => "invalid_character",
            TooDeep => "too_deep",
            UnknownSection => "unknown_section",
            UnknownKeyword => "unknown_keyword",
            DuplicateSection => "duplicate_section",
            UnknownRequirement => "unknown_requirement",
            TrailingText => "trailing_text",
            UnsupportedConstruct => "unsupported_construct",
            UndeclaredPredicate => "undeclared_predicate",
            UndeclaredType => "undeclared_type",
            UndeclaredObject => "undeclared_object",
            UndeclaredConstant => "undeclared_constant",
            UndeclaredVariable => "undeclared_variable",
            UndeclaredFunction => "undeclared_function",
            ArityMismatch => "arity_mismatch",
            TypeMismatch => "type_mismatch",
            DuplicateDeclaration => "duplicate_declaration",
            CyclicType => "cyclic_type",
            UndeclaredRequirement => "undeclared_requirement",
            DomainNameMismatch => "domain_name_mismatch",
            NonGroundInit => "non_ground_init",
            Suspicious => "suspicious",
            UnknownAction => "unknown_action",
            PlanArity => "plan_arity",
            PlanTypeMismatch => "plan_type_mismatch",
            PreconditionFalse => "precondition_false",
            GoalUnmet => "goal_unmet",
            InvalidEffect => "invalid_effect",
        }
    }
}

/// A place in one of the inputs: file, byte range and its line:column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Location {
    /// Which input.
    pub file: FileRole,
    /// The byte range.
    pub span: Span,
    /// Where the range starts.
    pub start: LineCol,
    /// Where the range ends.
    pub end: LineCol,
}

impl Location {
    /// Locates `span` in the text indexed by `lines`.
    pub fn new(file: FileRole, lines: &LineIndex<'_>, span: Span) -> Location {
        Location { file, span, start: lines.line_col(span.start), end: lines.line_col(span.end) }
    }
}

/// A secondary message at another place, e.g. "declared here".
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Note {
    /// Where.
    pub location: Location,
    /// What.
    pub message: String,
}

/// One problem found in the input.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// What kind of problem (a stable code).
    #[serde(rename = "code")]
    pub kind: DiagnosticKind,
    /// One sentence saying what is wrong.
    pub message: String,
    /// Where.
    pub location: Location,
    /// A short text shown under the caret (what the marked text is).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub label: Option<String>,
    /// What might fix it ("did you mean `holding`?", the declared alternatives).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub hints: Vec<String>,
    /// Related places.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub notes: Vec<Note>,
}

impl Diagnostic {
    /// An error at `location`.
    pub fn error(kind: DiagnosticKind, location: Location, message: impl Into<String>) -> Self {
        Diagnostic::new(Severity::Error, kind, location, message)
    }

    /// A warning at `location`.
    pub fn warning(kind: DiagnosticKind, location: Location, message: impl Into<String>) -> Self {
        Diagnostic::new(Severity::Warning, kind, location, message)
    }

    fn new(
        severity: Severity,
        kind: DiagnosticKind,
        location: Location,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity,
            kind,
            message: message.into(),
            location,
            label: None,
            hints: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Adds the text shown under the caret.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    /// Adds a hint if there is one.
    pub fn with_hint_opt(self, hint: Option<String>) -> Self {
        match hint {
            Some(h) => self.with_hint(h),
            None => self,
        }
    }

    /// Adds a note at another place.
    pub fn with_note(mut self, location: Location, message: impl Into<String>) -> Self {
        self.notes.push(Note { location, message: message.into() });
        self
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Whether any of `diagnostics` is an error.
pub fn has_errors(diagnostics: &[Diagnostic]) -> bool {
    diagnostics.iter().any(Diagnostic::is_error)
}

/// Sorts diagnostics by file and position, errors before warnings at the same place, keeping
/// the order they were found in otherwise.
pub fn sort_diagnostics(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by_key(|d| (d.location.file, d.location.span.start, d.severity));
}
