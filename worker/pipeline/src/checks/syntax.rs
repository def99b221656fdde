//! Stage 1, syntax check: our parser and checker (VAL's role in the paper). Errors block;
//! warnings are reported with them but do not.

use serde::{Deserialize, Serialize};

use crate::reply::PddlPair;

/// What the checker found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SyntaxReport {
    /// Whether there are no errors.
    pub ok: bool,
    /// Errors and warnings (the JSON the model is shown).
    pub diagnostics: Vec<pddl::Diagnostic>,
    /// The same, rendered (`domain.pddl:LINE:COL: error: ...` with the source line and a caret).
    pub rendered: String,
}

/// Checks a domain and problem.
pub fn check(files: &PddlPair) -> SyntaxReport {
    let analysis = pddl::analyze(pddl::Input {
        domain: &files.domain,
        problem: Some(&files.problem),
        plan: None,
    });
    let ok = !analysis.has_errors() && analysis.problem.is_some();
    let sources = pddl::Sources {
        domain: Some(pddl::SourceFile { name: "domain.pddl", text: &files.domain }),
        problem: Some(pddl::SourceFile { name: "problem.pddl", text: &files.problem }),
        plan: None,
    };
    let rendered = analysis
        .diagnostics
        .iter()
        .map(|d| pddl::render(d, &sources))
        .collect::<Vec<_>>()
        .join("\n");
    SyntaxReport { ok, diagnostics: analysis.diagnostics, rendered }
}
