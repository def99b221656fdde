//! The parsed files and what the operators look up in them: the atoms used in actions and
//! where, the actions that change or need a predicate, and text helpers (a node's text, the
//! range that removes it with its line, one-line descriptions).

use std::ops::Range;

use pddl::ast::{Action, Atom, Domain, EffectUse, Problem};
use pddl::types::TypeTable;

use super::FileKind;
use super::candidate::Change;
use crate::reply::PddlPair;

/// Where an atom is used in an action.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Place {
    Precondition,
    Effect,
}

impl Place {
    pub(super) fn words(self) -> &'static str {
        match self {
            Place::Precondition => "precondition",
            Place::Effect => "effect",
        }
    }
}

/// An atom used in an action.
pub(super) struct AtomUse<'a> {
    pub(super) action: &'a Action,
    pub(super) place: Place,
    pub(super) atom: &'a Atom,
}

/// The parsed files and what the operators look up in them.
pub(super) struct Parsed<'a> {
    pub(super) files: &'a PddlPair,
    pub(super) domain: Domain,
    pub(super) problem: Problem,
    pub(super) types: TypeTable,
}

pub(super) fn span_range(span: pddl::Span) -> Range<usize> {
    span.range()
}

/// One line of text for descriptions.
pub(super) fn squash(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for w in text.split_whitespace() {
        if !out.is_empty() && !out.ends_with('(') && !w.starts_with(')') {
            out.push(' ');
        }
        out.push_str(w);
    }
    out
}

/// The range to remove for the node at `r`: its whole line when nothing else is on it (but
/// a comment), else the node and the blanks before it.
fn removal_range(text: &str, r: Range<usize>) -> Range<usize> {
    let (Some(before), Some(after)) = (text.get(..r.start), text.get(r.end..)) else { return r };
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_end = after.find('\n').map_or(text.len(), |i| r.end + i);
    let head_blank = before.get(line_start..).is_some_and(|s| s.trim().is_empty());
    let tail = text.get(r.end..line_end).unwrap_or("").trim();
    if head_blank && (tail.is_empty() || tail.starts_with(';')) && line_end < text.len() {
        return line_start..line_end + 1;
    }
    let blanks = before.len() - before.trim_end_matches([' ', '\t']).len();
    r.start - blanks..r.end
}

/// A predicate's name as the record lists it (lower case).
pub(super) fn key(name: &pddl::Name) -> String {
    name.as_str().to_ascii_lowercase()
}

impl<'a> Parsed<'a> {
    pub(super) fn new(files: &'a PddlPair) -> Parsed<'a> {
        let domain = pddl::parse_domain(&files.domain).value;
        let problem = pddl::parse_problem(&files.problem).value;
        let types = TypeTable::new(&domain);
        Parsed { files, domain, problem, types }
    }

    pub(super) fn text(&self, file: FileKind, r: Range<usize>) -> String {
        let t = match file {
            FileKind::Domain => &self.files.domain,
            FileKind::Problem => &self.files.problem,
        };
        t.get(r).unwrap_or("").to_string()
    }

    pub(super) fn removal(&self, file: FileKind, r: Range<usize>) -> Change {
        let t = match file {
            FileKind::Domain => &self.files.domain,
            FileKind::Problem => &self.files.problem,
        };
        Change { file, range: removal_range(t, r), text: String::new() }
    }

    /// Every atom used in the actions, with where (an effect's `when` conditions count as
    /// the effect).
    pub(super) fn atom_uses(&self) -> Vec<AtomUse<'_>> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            if let Some(p) = &action.precondition {
                p.for_each_atom(|atom, _| {
                    out.push(AtomUse { action, place: Place::Precondition, atom });
                });
            }
            if let Some(e) = &action.effect {
                e.for_each_atom(|atom, _| out.push(AtomUse { action, place: Place::Effect, atom }));
            }
        }
        out
    }

    /// Actions whose effects add (`Some(EffectUse::Add)`), delete (`Some(EffectUse::Delete)`)
    /// or either (`None`) `pred`.
    pub(super) fn actions_changing(&self, pred: &str, change: Option<EffectUse>) -> Vec<String> {
        self.domain
            .actions
            .iter()
            .filter(|a| {
                let mut changes = false;
                if let Some(e) = &a.effect {
                    e.for_each_atom(|atom, u| {
                        changes |=
                            atom.pred.is(pred) && u.is_change() && change.is_none_or(|c| c == u);
                    });
                }
                changes
            })
            .map(|a| a.name.to_string())
            .collect()
    }

    /// Actions whose preconditions mention `pred`.
    pub(super) fn actions_needing(&self, pred: &str) -> Vec<String> {
        self.domain
            .actions
            .iter()
            .filter(|a| {
                a.precondition
                    .as_ref()
                    .is_some_and(|p| p.atoms().iter().any(|atom| atom.pred.is(pred)))
            })
            .map(|a| a.name.to_string())
            .collect()
    }

    /// Whether some action's precondition requires `pred` to be false somewhere.
    pub(super) fn needed_false(&self, pred: &str) -> bool {
        self.domain.actions.iter().any(|a| {
            let mut needed = false;
            if let Some(p) = &a.precondition {
                p.for_each_atom(|atom, polarity| {
                    needed |= !polarity.is_positive() && atom.pred.is(pred);
                });
            }
            needed
        })
    }
}
