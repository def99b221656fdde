//! The parser: tokens to AST, never failing. Every problem becomes a [`Diagnostic`] and the
//! parser recovers at the next list, section or keyword, so one run reports every error.
//!
//! Recovery follows the shape of PDDL: a `(:section` can only stand at the top of a
//! `(define ...)` and `:parameters`, `:precondition` and `:effect` only at the top of an
//! `(:action ...)`. Meeting one deeper means a `)` is missing before it; meeting `:effect` at
//! the top of the `define` means a `)` too many closed the action early.

mod cursor;
mod domain;
mod expr;
mod plan;
mod problem;

use crate::ast::{Domain, Problem};
use crate::diagnostic::{Diagnostic, FileRole, has_errors};
use crate::plan::Plan;

pub(crate) use cursor::Parser;

/// A parse result: the tree (always, even for broken input) and every diagnostic found.
#[derive(Clone, Debug)]
pub struct Parsed<T> {
    /// What could be read; parts that could not are left out or marked as errors.
    pub value: T,
    /// Everything that is wrong, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl<T> Parsed<T> {
    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        has_errors(&self.diagnostics)
    }

    /// The tree if there are no errors (warnings are dropped), else the diagnostics.
    pub fn ok(self) -> Result<T, Vec<Diagnostic>> {
        if self.has_errors() { Err(self.diagnostics) } else { Ok(self.value) }
    }
}

/// What a file holds: PDDL allows a domain and a problem in one file, and model output often
/// has both.
#[derive(Clone, Debug, Default)]
pub struct PddlFile {
    /// The domain, if there is one.
    pub domain: Option<Domain>,
    /// The problem, if there is one.
    pub problem: Option<Problem>,
}

/// Parses a domain. A problem in the same text is reported as trailing text.
pub fn parse_domain(text: &str) -> Parsed<Domain> {
    let mut p = Parser::new(text, FileRole::Domain);
    let domain = p.domain_file();
    Parsed { value: domain, diagnostics: p.finish() }
}

/// Parses a problem. A domain in the same text is reported as trailing text.
pub fn parse_problem(text: &str) -> Parsed<Problem> {
    let mut p = Parser::new(text, FileRole::Problem);
    let problem = p.problem_file();
    Parsed { value: problem, diagnostics: p.finish() }
}

/// One `(define ...)` form.
#[derive(Clone, Debug)]
pub enum Definition {
    /// A domain.
    Domain(Domain),
    /// A problem.
    Problem(Problem),
}

/// Parses every `(define ...)` form in a text, in order (for collections of problems).
pub fn parse_pddl_all(text: &str, role: FileRole) -> Parsed<Vec<Definition>> {
    let mut p = Parser::new(text, role);
    let defs = p.all_definitions();
    Parsed { value: defs, diagnostics: p.finish() }
}

/// Parses a text holding a domain, a problem, or both (in either order). Diagnostics point
/// into `role`'s file.
pub fn parse_pddl(text: &str, role: FileRole) -> Parsed<PddlFile> {
    let mut p = Parser::new(text, role);
    let file = p.any_file();
    Parsed { value: file, diagnostics: p.finish() }
}

/// Parses a plan in Fast Downward's format: `(action arg ...)` lines, `;` comments, an
/// optional `; cost = N` line. Also accepts `N: (action ...)` and `[duration]` suffixes.
pub fn parse_plan(text: &str) -> Parsed<Plan> {
    let mut p = Parser::new(text, FileRole::Plan);
    let plan = p.plan_file();
    Parsed { value: plan, diagnostics: p.finish() }
}
