//! Parsing plans: `(action arg ...)` steps, optionally numbered (`3: (...)`) or with a
//! duration (`[1]`), comments, and the `; cost = N` line.

use super::cursor::{Frame, Parser, abbreviate};
use crate::ast::Name;
use crate::diagnostic::DiagnosticKind;
use crate::plan::{Plan, PlanStep};

impl<'s> Parser<'s> {
    pub(crate) fn plan_file(&mut self) -> Plan {
        let mut plan = Plan { steps: Vec::new(), stated_cost: stated_cost(self.text) };
        while !self.at_eof() {
            if let Some(w) = self.peek_word() {
                let span = self.here();
                self.bump();
                let is_step_number = w.ends_with(':') && w[..w.len() - 1].parse::<f64>().is_ok();
                let is_duration = w.starts_with('[') && w.ends_with(']');
                if !is_step_number && !is_duration {
                    self.error(
                        DiagnosticKind::UnexpectedToken,
                        span,
                        format!(
                            "expected a plan step like `(pick-up a)`, found `{}`",
                            abbreviate(w)
                        ),
                    );
                }
                continue;
            }
            if self.at_close_token() {
                let span = self.here();
                self.bump();
                self.error(DiagnosticKind::ExtraCloseParen, span, "`)` with no matching `(`");
                continue;
            }
            let Some(open) = self.open(Frame::List) else { break };
            if self.too_deep() {
                continue;
            }
            let action = self.name("an action name");
            let mut args = Vec::new();
            let mut ok = action.is_some();
            while !self.at_end() {
                if self.at_open() {
                    let span = self.here();
                    self.error(
                        DiagnosticKind::UnexpectedToken,
                        span,
                        "plan steps take object names, not lists",
                    );
                    self.skip_item();
                    ok = false;
                    continue;
                }
                if let Some((w, span)) = self.word() {
                    if w.starts_with('?') {
                        self.error(
                            DiagnosticKind::UnexpectedToken,
                            span,
                            format!("plan steps are ground: `{w}` is a variable"),
                        );
                        ok = false;
                    } else {
                        args.push(Name::from_source(w, span));
                    }
                }
            }
            let end = self.close();
            if let (true, Some(action)) = (ok, action) {
                plan.steps.push(PlanStep { action, args, span: open.to(end) });
            }
        }
        plan
    }
}

/// The `N` of a `; cost = N ...` comment line.
fn stated_cost(text: &str) -> Option<f64> {
    text.lines().find_map(|line| {
        let rest = line.trim_start().strip_prefix(';')?.trim_start();
        let rest = rest.strip_prefix("cost")?.trim_start().strip_prefix('=')?;
        rest.split_whitespace().next()?.parse::<f64>().ok()
    })
}
