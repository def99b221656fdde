//! VLM-typical mistakes as pure, seeded operators on a domain and problem: a dropped
//! precondition or effect, a wrong or missing initial-state atom, a trivial goal, a missing
//! memory predicate, an undeclared (misspelt) predicate, a wrong arity, a wrong parameter
//! type, a missing `)`, two arguments swapped. They drive the mutation study and the built-in provider's
//! simulated-mistakes mode.
//!
//! Every operator finds its target on the tree (`pddl::parse_domain`/`parse_problem`, whose
//! nodes carry byte spans) and edits the text at that node's span, writing new fragments with
//! pddl's printer (`print_condition`, atoms' `Display`). The rest of each file, comments and
//! layout included, is untouched, so a version diff shows exactly the mistake, and the
//! [`Mutation`] record (each edit's offset, removed and inserted text) undoes it exactly.
//!
//! The operators are grouped by what they mutate: `actions` (a dropped precondition or
//! effect conjunct), `init` (the initial state), `goal` (a trivial goal, a memory predicate
//! left out), `declarations` (uses that disagree with the declarations: an undeclared
//! predicate, a wrong arity, swapped arguments, a wrong parameter type) and `syntax` (a missing `)`). They
//! find their targets through `parsed` (the parsed files and lookups on them) and return
//! `candidate`s, of which [`apply`] realises the seeded one.

mod actions;
mod candidate;
mod declarations;
mod goal;
mod init;
mod parsed;
mod syntax;
#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

use crate::reply::PddlPair;
use parsed::Parsed;

/// A kind of mistake.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Operator {
    /// One conjunct of one action's precondition is left out.
    DropPrecondition,
    /// One conjunct of one action's effect is left out.
    DropEffect,
    /// One initial-state atom is replaced by a wrong one of the same predicate.
    WrongInitAtom,
    /// One initial-state atom is left out.
    MissingInitAtom,
    /// The goal is replaced by atoms that already hold initially.
    TrivialGoal,
    /// A goal conjunct on a memory predicate (one no action deletes and that is not true
    /// initially, like `done_inspect`) is left out, and where nothing needs it, its effect.
    MissingMemoryPredicate,
    /// One predicate use in an action is misspelt.
    UndeclaredPredicate,
    /// One atom use in an action has an argument too many or too few.
    WrongArity,
    /// One action parameter has another declared type.
    WrongType,
    /// One closing parenthesis is missing.
    SyntaxSlip,
    /// Two arguments of one atom use in an action are swapped.
    SwappedArguments,
}

impl Operator {
    /// Every operator, in the study's order.
    pub const ALL: [Operator; 11] = [
        Operator::DropPrecondition,
        Operator::DropEffect,
        Operator::WrongInitAtom,
        Operator::MissingInitAtom,
        Operator::TrivialGoal,
        Operator::MissingMemoryPredicate,
        Operator::UndeclaredPredicate,
        Operator::WrongArity,
        Operator::WrongType,
        Operator::SyntaxSlip,
        Operator::SwappedArguments,
    ];

    /// The operator's name (`drop_precondition`), as records and command lines spell it.
    pub fn name(self) -> &'static str {
        match self {
            Operator::DropPrecondition => "drop_precondition",
            Operator::DropEffect => "drop_effect",
            Operator::WrongInitAtom => "wrong_init_atom",
            Operator::MissingInitAtom => "missing_init_atom",
            Operator::TrivialGoal => "trivial_goal",
            Operator::MissingMemoryPredicate => "missing_memory_predicate",
            Operator::UndeclaredPredicate => "undeclared_predicate",
            Operator::WrongArity => "wrong_arity",
            Operator::WrongType => "wrong_type",
            Operator::SyntaxSlip => "syntax_slip",
            Operator::SwappedArguments => "swapped_arguments",
        }
    }

    /// The operator called `name` (as [`Operator::name`] spells it, `-` or `_`).
    pub fn from_name(name: &str) -> Option<Operator> {
        let name = name.trim().replace('-', "_").to_ascii_lowercase();
        Operator::ALL.into_iter().find(|op| op.name() == name)
    }
}

impl std::fmt::Display for Operator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which file an edit changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FileKind {
    /// The domain.
    Domain,
    /// The problem.
    Problem,
}

impl FileKind {
    /// The file's name in diagnostics (`domain.pddl`, `problem.pddl`).
    pub fn file_name(self) -> &'static str {
        match self {
            FileKind::Domain => "domain.pddl",
            FileKind::Problem => "problem.pddl",
        }
    }
}

/// One text edit: at byte `at` of the file as it was when the edit was made, `removed` was
/// replaced by `inserted`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Edit {
    /// The file.
    pub file: FileKind,
    /// The byte offset of the edit.
    pub at: usize,
    /// The text that was there.
    pub removed: String,
    /// The text written instead.
    pub inserted: String,
}

/// What a mutation did: in words, the names involved (for recognising feedback that points
/// at it), and the edits that undo it exactly.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mutation {
    /// The operator.
    pub operator: Operator,
    /// What was changed, in words.
    pub description: String,
    /// The action changed, if the mistake is in one.
    pub action: Option<String>,
    /// The predicates whose uses were changed (lower case).
    pub predicates: Vec<String>,
    /// The atoms (or conjuncts) removed or replaced, as written.
    pub atoms: Vec<String>,
    /// What the mistake wrote instead (a misspelt name, a wrong atom, a type), if anything.
    pub introduced: Option<String>,
    /// Actions related to the mistake: those that change a dropped precondition's predicate,
    /// need a dropped effect's predicate, or set a memory predicate.
    pub related_actions: Vec<String>,
    /// The edits, in the order they were applied.
    pub edits: Vec<Edit>,
}

impl Mutation {
    /// The files with this mutation undone, or `None` if they no longer hold the mutated text
    /// where it was written (they were changed since).
    pub fn undo(&self, files: &PddlPair) -> Option<PddlPair> {
        let mut out = files.clone();
        for e in self.edits.iter().rev() {
            let text = match e.file {
                FileKind::Domain => &mut out.domain,
                FileKind::Problem => &mut out.problem,
            };
            let end = e.at.checked_add(e.inserted.len())?;
            if text.get(e.at..end)? != e.inserted {
                return None;
            }
            text.replace_range(e.at..end, &e.removed);
        }
        Some(out)
    }

    /// The files this mutation changed.
    pub fn files(&self) -> Vec<FileKind> {
        let mut out = Vec::new();
        for e in &self.edits {
            if !out.contains(&e.file) {
                out.push(e.file);
            }
        }
        out
    }
}

/// Applies `op` to `files`, choosing among its possible targets by `seed` (the same seed
/// gives the same mutation). `None` when the operator does not apply to these files.
pub fn apply(op: Operator, files: &PddlPair, seed: u64) -> Option<(PddlPair, Mutation)> {
    let parsed = Parsed::new(files);
    let candidates = match op {
        Operator::DropPrecondition => parsed.drop_precondition(),
        Operator::DropEffect => parsed.drop_effect(),
        Operator::WrongInitAtom => parsed.wrong_init_atom(),
        Operator::MissingInitAtom => parsed.missing_init_atom(),
        Operator::TrivialGoal => parsed.trivial_goal(),
        Operator::MissingMemoryPredicate => parsed.missing_memory_predicate(),
        Operator::UndeclaredPredicate => parsed.undeclared_predicate(),
        Operator::WrongArity => parsed.wrong_arity(),
        Operator::WrongType => parsed.wrong_type(),
        Operator::SyntaxSlip => parsed.syntax_slip(),
        Operator::SwappedArguments => parsed.swapped_arguments(),
    };
    // Only candidates whose edits apply and change something can be chosen.
    let mut usable: Vec<(PddlPair, Mutation)> =
        candidates.into_iter().filter_map(|c| c.realise(op, files)).collect();
    if usable.is_empty() {
        return None;
    }
    let k = pick(seed, op, usable.len());
    Some(usable.swap_remove(k))
}

/// The operators that apply to `files`.
pub fn applicable(files: &PddlPair) -> Vec<Operator> {
    Operator::ALL.into_iter().filter(|&op| apply(op, files, 0).is_some()).collect()
}

/// A seeded index below `n` for `op`.
fn pick(seed: u64, op: Operator, n: usize) -> usize {
    scene::seeded_index(seed, op as u64 + 1, n)
}
