//! Mistakes in the initial state: an atom replaced by a wrong one of the same predicate,
//! or left out.

use std::collections::BTreeSet;

use pddl::ast::{Atom, Term};

use super::FileKind;
use super::candidate::{Candidate, Change};
use super::parsed::{Parsed, key, span_range};

impl Parsed<'_> {
    /// The types of an object or constant (`object` when untyped or unknown).
    fn object_types(&self, name: &str) -> Vec<pddl::types::TypeId> {
        let typed =
            self.problem.objects.iter().chain(&self.domain.constants).find(|o| o.name.is(name));
        match typed {
            Some(t) => self.types.resolve(t.ty.as_ref()),
            None => vec![pddl::types::OBJECT],
        }
    }

    /// Whether `object` may stand at argument `k` of `pred`.
    fn fits(&self, pred: &pddl::Name, k: usize, object: &str) -> bool {
        let Some(decl) = self.domain.predicates.iter().find(|p| p.name == *pred) else {
            return true;
        };
        let Some(param) = decl.params.get(k) else { return false };
        let wanted = self.types.resolve(param.ty.as_ref());
        let have = self.object_types(object);
        have.iter().any(|&h| wanted.iter().any(|&w| self.types.is_subtype(h, w)))
    }

    pub(super) fn wrong_init_atom(&self) -> Vec<Candidate> {
        let init: Vec<&Atom> = self.problem.init_atoms().collect();
        let stated: BTreeSet<String> =
            init.iter().map(|a| a.to_string().to_ascii_lowercase()).collect();
        let objects: Vec<String> = self
            .problem
            .objects
            .iter()
            .chain(&self.domain.constants)
            .map(|o| o.name.to_string())
            .collect();
        // Another object of the same type first (`(inside milk cabinet)` for `(inside milk
        // fridge)`), any object that fits the predicate if there is none.
        let mut same = Vec::new();
        let mut fitting = Vec::new();
        for atom in &init {
            for (k, arg) in atom.args.iter().enumerate() {
                let arg_types = self.object_types(arg.name().as_str());
                for o in &objects {
                    // Not an object the atom already names: `(inside fridge fridge)` is no
                    // plausible reading of a scene.
                    if atom.args.iter().any(|a| a.name().is(o)) || !self.fits(&atom.pred, k, o) {
                        continue;
                    }
                    let out =
                        if self.object_types(o) == arg_types { &mut same } else { &mut fitting };
                    let mut args = atom.args.to_vec();
                    args[k] = Term::Const(pddl::Name::new(o.as_str(), pddl::Span::default()));
                    let wrong =
                        Atom { pred: atom.pred.clone(), args: args.into(), span: atom.span };
                    let wrong_text = wrong.to_string();
                    if stated.contains(&wrong_text.to_ascii_lowercase()) {
                        continue;
                    }
                    let original = atom.to_string();
                    out.push(Candidate {
                        changes: vec![Change {
                            file: FileKind::Problem,
                            range: span_range(atom.span),
                            text: wrong_text.clone(),
                        }],
                        description: format!(
                            "replaced the initial-state atom `{original}` by `{wrong_text}`"
                        ),
                        predicates: vec![key(&atom.pred)],
                        atoms: vec![original],
                        introduced: Some(wrong_text),
                        ..Candidate::default()
                    });
                }
            }
        }
        if same.is_empty() { fitting } else { same }
    }

    pub(super) fn missing_init_atom(&self) -> Vec<Candidate> {
        self.problem
            .init_atoms()
            .map(|atom| {
                let text = atom.to_string();
                Candidate {
                    changes: vec![self.removal(FileKind::Problem, span_range(atom.span))],
                    description: format!("left the initial-state atom `{text}` out"),
                    predicates: vec![key(&atom.pred)],
                    atoms: vec![text],
                    ..Candidate::default()
                }
            })
            .collect()
    }
}
