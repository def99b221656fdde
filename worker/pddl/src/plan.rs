//! Plans: a sequence of ground action steps, read and written in Fast Downward's format.

use std::fmt::Write as _;

use crate::ast::Name;
use crate::span::Span;

/// One step `(action arg ...)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanStep {
    /// The action.
    pub action: Name,
    /// The objects it is applied to.
    pub args: Vec<Name>,
    /// The whole `( ... )`.
    pub span: Span,
}

impl std::fmt::Display for PlanStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.action)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// A sequential plan.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Plan {
    /// The steps, in order.
    pub steps: Vec<PlanStep>,
    /// The cost stated in a `; cost = N` comment, if any.
    pub stated_cost: Option<f64>,
}

/// How a plan's cost is counted, for the `; cost = N (...)` line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostKind {
    /// Every action costs 1.
    Unit,
    /// Costs come from `(increase (total-cost) ...)`.
    General,
}

impl Plan {
    /// Writes the plan as Fast Downward does: one `(action args)` line per step, lowercase,
    /// then `; cost = N (unit cost)` or `(general cost)`.
    pub fn to_fd_format(&self, cost: f64, kind: CostKind) -> String {
        let mut out = String::new();
        for step in &self.steps {
            let _ = writeln!(out, "{}", step_text(step));
        }
        let kind = match kind {
            CostKind::Unit => "unit cost",
            CostKind::General => "general cost",
        };
        let _ = writeln!(out, "; cost = {} ({kind})", format_number(cost));
        out
    }
}

/// A step as Fast Downward prints it: lowercase, single spaces.
pub fn step_text(step: &PlanStep) -> String {
    let mut s = String::with_capacity(32);
    s.push('(');
    s.push_str(&step.action.key());
    for a in &step.args {
        s.push(' ');
        s.push_str(&a.key());
    }
    s.push(')');
    s
}

/// Formats a number without a needless fraction: `3`, `2.5`.
pub fn format_number(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 { format!("{}", x as i64) } else { format!("{x}") }
}
