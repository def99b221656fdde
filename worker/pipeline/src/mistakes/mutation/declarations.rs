//! Atom uses that depart from the declarations: a predicate use misspelt (undeclared), an
//! atom with an argument too many or too few, or with two arguments swapped, an action
//! parameter of another declared type.

use pddl::ast::{Atom, Term};

use super::FileKind;
use super::candidate::{Candidate, Change};
use super::parsed::{AtomUse, Parsed, key, span_range};

impl Parsed<'_> {
    /// Misspellings of `name` that are not declared predicates, as models make them:
    /// `hand-empty` or `handempty` for `hand_empty`, `inspectd` for `inspected`, `is_at` for
    /// `at`.
    fn misspellings(&self, name: &str) -> Vec<String> {
        let mut out = Vec::new();
        for (sep, other) in [('_', "-"), ('-', "_")] {
            if name.contains(sep) {
                out.push(name.replace(sep, other));
                out.push(name.replace(sep, ""));
            }
        }
        let chars: Vec<char> = name.chars().collect();
        if chars.len() >= 5 {
            // A letter dropped near the end (not a doubled one).
            for k in (1..chars.len()).rev() {
                if chars[k].is_ascii_alphabetic() && chars[k - 1] != chars[k] {
                    out.push(
                        chars
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != k)
                            .map(|(_, c)| *c)
                            .collect(),
                    );
                    break;
                }
            }
        } else {
            out.push(format!("is_{name}"));
        }
        out.retain(|m| {
            !m.is_empty()
                && !m.eq_ignore_ascii_case(name)
                && !self.domain.predicates.iter().any(|p| p.name.is(m))
        });
        out.dedup();
        out
    }

    pub(super) fn undeclared_predicate(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for u in self.atom_uses() {
            let name = u.atom.pred.as_str();
            for wrong in self.misspellings(name) {
                out.push(Candidate {
                    changes: vec![Change {
                        file: FileKind::Domain,
                        range: span_range(u.atom.pred.span),
                        text: wrong.clone(),
                    }],
                    description: format!(
                        "misspelt `{name}` as `{wrong}` in the {} of `{}`",
                        u.place.words(),
                        u.action.name
                    ),
                    action: Some(u.action.name.to_string()),
                    predicates: vec![key(&u.atom.pred)],
                    atoms: vec![u.atom.to_string()],
                    introduced: Some(wrong),
                    ..Candidate::default()
                });
            }
        }
        out
    }

    pub(super) fn wrong_arity(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for u in self.atom_uses() {
            let mut variants = Vec::new();
            if !u.atom.args.is_empty() {
                variants.push(u.atom.args[..u.atom.args.len() - 1].to_vec());
            }
            if let Some(p) = u.action.params.first() {
                let mut args = u.atom.args.to_vec();
                args.push(Term::Var(p.name.clone()));
                variants.push(args);
            }
            for args in variants {
                out.push(rewritten(&u, args));
            }
        }
        out
    }

    /// `(in ?t ?r)` for `(in ?r ?t)`: the first two arguments that differ, swapped. Where
    /// their types differ the validator says so; where they agree only the plan shows it.
    pub(super) fn swapped_arguments(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for u in self.atom_uses() {
            let args = &u.atom.args;
            let Some((i, j)) = (0..args.len())
                .flat_map(|i| (i + 1..args.len()).map(move |j| (i, j)))
                .find(|&(i, j)| !args[i].to_string().eq_ignore_ascii_case(&args[j].to_string()))
            else {
                continue;
            };
            let mut swapped = args.to_vec();
            swapped.swap(i, j);
            out.push(rewritten(&u, swapped));
        }
        out
    }

    pub(super) fn wrong_type(&self) -> Vec<Candidate> {
        let declared: Vec<String> =
            self.types.names().filter(|n| *n != "object").map(str::to_string).collect();
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let mut seen: Vec<usize> = Vec::new();
            for p in &action.params {
                let Some(pddl::ast::TypeRef::Name(ty)) = &p.ty else { continue };
                let start = ty.span.start as usize;
                if seen.contains(&start) {
                    continue;
                }
                seen.push(start);
                let sharing: Vec<String> = action
                    .params
                    .iter()
                    .filter(|q| q.ty.as_ref().is_some_and(|t| t.span().start as usize == start))
                    .map(|q| format!("?{}", q.name))
                    .collect();
                for other in declared.iter().filter(|t| !ty.is(t)) {
                    out.push(Candidate {
                        changes: vec![Change {
                            file: FileKind::Domain,
                            range: span_range(ty.span),
                            text: other.clone(),
                        }],
                        description: format!(
                            "changed the type of `{}` in `{}` from `{ty}` to `{other}`",
                            sharing.join(" "),
                            action.name
                        ),
                        action: Some(action.name.to_string()),
                        atoms: sharing.clone(),
                        introduced: Some(other.clone()),
                        ..Candidate::default()
                    });
                }
            }
        }
        out
    }
}

/// The atom use `u` written with the arguments `args` instead.
fn rewritten(u: &AtomUse<'_>, args: Vec<Term>) -> Candidate {
    let wrong = Atom { pred: u.atom.pred.clone(), args: args.into(), span: u.atom.span };
    let (was, now) = (u.atom.to_string(), wrong.to_string());
    Candidate {
        changes: vec![Change {
            file: FileKind::Domain,
            range: span_range(u.atom.span),
            text: now.clone(),
        }],
        description: format!(
            "wrote `{now}` for `{was}` in the {} of `{}`",
            u.place.words(),
            u.action.name
        ),
        action: Some(u.action.name.to_string()),
        predicates: vec![key(&u.atom.pred)],
        atoms: vec![was],
        introduced: Some(now),
        ..Candidate::default()
    }
}
