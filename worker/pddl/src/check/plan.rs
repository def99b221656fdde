//! Checks of a plan's steps against the domain's actions and the problem's objects.

use super::Checker;
use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Note};
use crate::plan::Plan;
use crate::suggest::did_you_mean;

impl Checker<'_> {
    pub(crate) fn check_plan(&mut self, plan: &Plan) {
        self.file = FileRole::Plan;
        let d = self.domain;
        for (step_idx, step) in plan.steps.iter().enumerate() {
            let n = step_idx + 1;
            let Some(&ai) = self.actions.get(&step.action.key()) else {
                let hint =
                    did_you_mean(&step.action.text, d.actions.iter().map(|a| a.name.as_str()));
                let names: Vec<&str> = d.actions.iter().map(|a| a.name.as_str()).collect();
                let e = self.error(
                    DiagnosticKind::UnknownAction,
                    step.action.span,
                    format!("step {n}: the domain has no action `{}`", step.action),
                );
                e.hints.extend(hint);
                e.hints.push(format!("actions: {}", names.join(" ")));
                continue;
            };
            let action = &d.actions[ai];
            let decl_loc = self.loc_in(FileRole::Domain, action.name.span);
            let sig = super::expr::signature_of(&action.name.text, &action.params);
            if step.args.len() != action.params.len() {
                let d2 = Diagnostic::error(
                    DiagnosticKind::PlanArity,
                    self.loc(step.span),
                    format!(
                        "step {n}: `{}` takes {} argument{}, but {} {} given",
                        action.name,
                        action.params.len(),
                        if action.params.len() == 1 { "" } else { "s" },
                        step.args.len(),
                        if step.args.len() == 1 { "is" } else { "are" }
                    ),
                )
                .with_hint(format!("declared as `{sig}`"))
                .with_note(decl_loc, "the action is declared here");
                self.diags.push(d2);
                continue;
            }
            for (i, (arg, param)) in step.args.iter().zip(&action.params).enumerate() {
                let Some(info) = self.objects.get(&arg.key()) else {
                    let all: Vec<String> = self.objects.keys().map(|k| k.to_string()).collect();
                    let hint = did_you_mean(&arg.text, all.iter().map(String::as_str));
                    let e = self.error(
                        DiagnosticKind::UndeclaredObject,
                        arg.span,
                        format!("step {n}: undeclared object `{arg}`"),
                    );
                    e.hints.extend(hint);
                    continue;
                };
                let want = self.types.resolve(param.ty.as_ref());
                if !self.types.object_fits(&info.types, &want) {
                    let want_s = self.types.show(&want);
                    let have_s = self.types.show(&info.types);
                    let e = self.error(
                        DiagnosticKind::PlanTypeMismatch,
                        arg.span,
                        format!(
                            "step {n}: argument {} of `{}` (`?{}`) must be of type `{want_s}`, but `{arg}` is of type `{have_s}`",
                            i + 1,
                            action.name,
                            param.name
                        ),
                    );
                    e.hints.push(format!("declared as `{sig}`"));
                    e.notes.push(Note {
                        location: decl_loc,
                        message: "the action is declared here".into(),
                    });
                }
            }
        }
    }
}
