//! A syntax slip: the `)` closing one atom (of an action, the initial state or the goal)
//! left out.

use pddl::ast::Atom;

use super::FileKind;
use super::candidate::{Candidate, Change};
use super::parsed::{Parsed, key, span_range};

impl Parsed<'_> {
    pub(super) fn syntax_slip(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        let mut slip =
            |file: FileKind, atom: &Atom, whereabouts: String, action: Option<String>| {
                let r = span_range(atom.span);
                if r.end == 0 || self.text(file, r.end - 1..r.end) != ")" {
                    return;
                }
                out.push(Candidate {
                    changes: vec![Change { file, range: r.end - 1..r.end, text: String::new() }],
                    description: format!(
                        "dropped the `)` closing `{atom}` in {whereabouts} ({})",
                        file.file_name()
                    ),
                    action,
                    predicates: vec![key(&atom.pred)],
                    atoms: vec![atom.to_string()],
                    ..Candidate::default()
                });
            };
        for u in self.atom_uses() {
            slip(
                FileKind::Domain,
                u.atom,
                format!("the {} of `{}`", u.place.words(), u.action.name),
                Some(u.action.name.to_string()),
            );
        }
        for a in self.problem.init_atoms() {
            slip(FileKind::Problem, a, "the initial state".into(), None);
        }
        if let Some(goal) = &self.problem.goal {
            goal.for_each_atom(|a, _| slip(FileKind::Problem, a, "the goal".into(), None));
        }
        out
    }
}
