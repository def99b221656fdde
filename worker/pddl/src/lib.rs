//! PDDL for pddl-art: lexer, parser, AST, semantic checks, canonical printer and plans.
//!
//! **API boundary.** Everything here takes text or trees and returns values: no I/O, no
//! clock, no threads, so it runs the same natively and in a browser's Web Worker. The parser
//! never fails: it returns a tree and every [`Diagnostic`] it found, each with a stable code,
//! a byte range, line:column, and hints; [`render`] shows them with the source line and a
//! caret, and they serialise to JSON for a language model to read.
//!
//! ```
//! let text = "(define (domain d) (:predicates (p)) (:action a :effect (q)))";
//! let analysis = pddl::analyze(pddl::Input { domain: text, ..Default::default() });
//! assert_eq!(analysis.diagnostics[0].kind, pddl::DiagnosticKind::UndeclaredPredicate);
//! assert_eq!(analysis.diagnostics[0].location.start.col, 58);
//! ```

pub mod ast;
pub mod characters;
pub mod check;
pub mod diagnostic;
pub mod ground_atom;
pub mod lexer;
pub mod parser;
pub mod plan;
pub mod printer;
pub mod render;
pub mod span;
pub mod suggest;
pub mod types;

pub use ast::{Domain, Name, Problem};
pub use check::{Texts, check_domain, check_plan, check_problem};
pub use diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location, Severity, has_errors};
pub use ground_atom::{GroundAtom, GroundAtomError, Literal};
pub use parser::{
    Definition, Parsed, PddlFile, parse_domain, parse_pddl, parse_pddl_all, parse_plan,
    parse_problem,
};
pub use plan::{CostKind, Plan, PlanStep};
pub use printer::{print_domain, print_problem};
pub use render::{SourceFile, Sources, render, render_all};
pub use span::{LineCol, Span};

/// The texts to analyse. The domain text may also hold the problem (then `problem` is
/// `None`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Input<'a> {
    /// The domain file's text.
    pub domain: &'a str,
    /// The problem file's text, if separate.
    pub problem: Option<&'a str>,
    /// A plan to check against them.
    pub plan: Option<&'a str>,
}

/// Everything read from an [`Input`], and everything wrong with it.
#[derive(Clone, Debug, Default)]
pub struct Analysis {
    /// The domain (empty if none could be read).
    pub domain: Domain,
    /// The problem, if one was given or found in the domain's text.
    pub problem: Option<Problem>,
    /// Whether the problem came from the domain's text (then its diagnostics point there).
    pub problem_in_domain_file: bool,
    /// The plan, if one was given.
    pub plan: Option<Plan>,
    /// All diagnostics: syntax, then semantics, sorted by file and position.
    pub diagnostics: Vec<Diagnostic>,
}

impl Analysis {
    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        has_errors(&self.diagnostics)
    }
}

/// Parses and checks domain, problem and plan together.
///
/// Semantic checks run on whatever could be parsed, so a syntax error in one action does not
/// hide an undeclared predicate in another.
pub fn analyze(input: Input<'_>) -> Analysis {
    // The same file given as domain and problem holds both.
    let input = match input.problem {
        Some(p) if p == input.domain => Input { problem: None, ..input },
        _ => input,
    };
    let mut diagnostics = characters::character_defects(input.domain, FileRole::Domain);
    let mut parsed = parse_pddl(input.domain, FileRole::Domain);
    diagnostics.append(&mut parsed.diagnostics);
    let domain_text_has_problem = parsed.value.problem.is_some();
    let domain = parsed.value.domain.take();
    if domain.is_none() && !diagnostics.iter().any(|d| d.kind == DiagnosticKind::EmptyInput) {
        let loc = Location::new(FileRole::Domain, &span::LineIndex::new(input.domain), Span::at(0));
        diagnostics.push(Diagnostic::error(
            DiagnosticKind::EmptyInput,
            loc,
            "the domain file holds no `(define (domain ...))`",
        ));
    }
    let (problem, problem_text, in_domain_file) = match input.problem {
        Some(text) => {
            diagnostics.extend(characters::character_defects(text, FileRole::Problem));
            let mut p = parse_problem(text);
            diagnostics.append(&mut p.diagnostics);
            if domain_text_has_problem {
                let loc = Location::new(
                    FileRole::Domain,
                    &span::LineIndex::new(input.domain),
                    Span::at(0),
                );
                diagnostics.push(Diagnostic::warning(
                    DiagnosticKind::TrailingText,
                    loc,
                    "the domain file also holds a problem; the separate problem file is used",
                ));
            }
            (Some(p.value), text, false)
        }
        None => (parsed.value.problem.take(), input.domain, domain_text_has_problem),
    };
    let texts =
        Texts { domain: input.domain, problem: problem_text, plan: input.plan.unwrap_or("") };
    let mut plan = None;
    if let Some(d) = &domain {
        let mut checker = check::Checker::new(d, texts);
        checker.check_domain();
        if let Some(p) = &problem {
            checker.check_problem(p);
            if in_domain_file {
                checker.relocate_problem_to_domain();
            }
        }
        if let Some(text) = input.plan {
            diagnostics.extend(characters::character_defects(text, FileRole::Plan));
            let mut pp = parse_plan(text);
            diagnostics.append(&mut pp.diagnostics);
            if problem.is_some() {
                checker.check_plan(&pp.value);
            }
            plan = Some(pp.value);
        }
        diagnostics.extend(checker.finish());
    }
    diagnostic::sort_diagnostics(&mut diagnostics);
    Analysis {
        domain: domain.unwrap_or_default(),
        problem,
        problem_in_domain_file: in_domain_file,
        plan,
        diagnostics,
    }
}
