//! A mutation before it is applied (the [`Candidate`]: its text changes and its record's
//! words), and its realisation as exact, undoable edits.

use std::ops::Range;

use super::{Edit, FileKind, Mutation, Operator};
use crate::reply::PddlPair;

/// A change to make: replace `range` of `file` by `text`.
pub(super) struct Change {
    pub(super) file: FileKind,
    pub(super) range: Range<usize>,
    pub(super) text: String,
}

/// One possible mutation, before it is applied.
#[derive(Default)]
pub(super) struct Candidate {
    pub(super) changes: Vec<Change>,
    pub(super) description: String,
    pub(super) action: Option<String>,
    pub(super) predicates: Vec<String>,
    pub(super) atoms: Vec<String>,
    pub(super) introduced: Option<String>,
    pub(super) related_actions: Vec<String>,
}

impl Candidate {
    /// Applies the changes (per file from the last to the first, so that offsets stay
    /// valid) and records them; `None` if a change does not fit the text or nothing changes.
    pub(super) fn realise(
        self,
        operator: Operator,
        files: &PddlPair,
    ) -> Option<(PddlPair, Mutation)> {
        let mut out = files.clone();
        let mut changes = self.changes;
        changes.sort_by(|a, b| (a.file as u8, b.range.start).cmp(&(b.file as u8, a.range.start)));
        let mut edits = Vec::with_capacity(changes.len());
        let mut last: Option<(FileKind, usize)> = None;
        for c in changes {
            if let Some((file, start)) = last
                && file == c.file
                && c.range.end > start
            {
                return None; // Overlapping changes.
            }
            last = Some((c.file, c.range.start));
            let text = match c.file {
                FileKind::Domain => &mut out.domain,
                FileKind::Problem => &mut out.problem,
            };
            let removed = text.get(c.range.clone())?.to_string();
            text.replace_range(c.range.clone(), &c.text);
            edits.push(Edit { file: c.file, at: c.range.start, removed, inserted: c.text });
        }
        if out == *files {
            return None;
        }
        let mutation = Mutation {
            operator,
            description: self.description,
            action: self.action,
            predicates: self.predicates,
            atoms: self.atoms,
            introduced: self.introduced,
            related_actions: self.related_actions,
            edits,
        };
        Some((out, mutation))
    }
}
