//! VLM-typical mistakes as pure, seeded operators on a domain and problem: a dropped
//! precondition or effect, a wrong or missing initial-state atom, a trivial goal, a missing
//! memory predicate, an undeclared (misspelt) predicate, a wrong arity, a wrong parameter
//! type, a missing `)`. They drive the mutation study and the built-in provider's
//! simulated-mistakes mode.
//!
//! Every operator finds its target on the tree (`pddl::parse_domain`/`parse_problem`, whose
//! nodes carry byte spans) and edits the text at that node's span, writing new fragments with
//! pddl's printer (`print_condition`, atoms' `Display`). The rest of each file, comments and
//! layout included, is untouched, so a version diff shows exactly the mistake, and the
//! [`Mutation`] record (each edit's offset, removed and inserted text) undoes it exactly.

use std::collections::BTreeSet;
use std::ops::Range;

use pddl::ast::{
    Action, Atom, Condition, ConditionKind, Domain, Effect, EffectKind, InitEntry, Problem, Term,
};
use pddl::types::TypeTable;
use serde::{Deserialize, Serialize};

use crate::reply::PddlPair;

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
}

impl Operator {
    /// Every operator, in the study's order.
    pub const ALL: [Operator; 10] = [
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
    seeded_index(seed, op as u64 + 1, n)
}

/// A seeded index below `n` (splitmix64 of the seed and a salt).
pub(crate) fn seeded_index(seed: u64, salt: u64, n: usize) -> usize {
    let mut z = seed ^ salt.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z % n.max(1) as u64) as usize
}

/// A change to make: replace `range` of `file` by `text`.
struct Change {
    file: FileKind,
    range: Range<usize>,
    text: String,
}

/// One possible mutation, before it is applied.
#[derive(Default)]
struct Candidate {
    changes: Vec<Change>,
    description: String,
    action: Option<String>,
    predicates: Vec<String>,
    atoms: Vec<String>,
    introduced: Option<String>,
    related_actions: Vec<String>,
}

impl Candidate {
    /// Applies the changes (per file from the last to the first, so that offsets stay
    /// valid) and records them; `None` if a change does not fit the text or nothing changes.
    fn realise(self, operator: Operator, files: &PddlPair) -> Option<(PddlPair, Mutation)> {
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

/// Where an atom is used in an action.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Place {
    Precondition,
    Effect,
}

impl Place {
    fn words(self) -> &'static str {
        match self {
            Place::Precondition => "precondition",
            Place::Effect => "effect",
        }
    }
}

/// An atom used in an action.
struct AtomUse<'a> {
    action: &'a Action,
    place: Place,
    atom: &'a Atom,
}

/// The parsed files and what the operators look up in them.
struct Parsed<'a> {
    files: &'a PddlPair,
    domain: Domain,
    problem: Problem,
    types: TypeTable,
}

fn span_range(span: pddl::Span) -> Range<usize> {
    span.range()
}

/// One line of text for descriptions.
fn squash(text: &str) -> String {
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

/// The top-level conjuncts of a condition.
fn conjuncts(c: &Condition) -> Vec<&Condition> {
    match &c.kind {
        ConditionKind::And(cs) => cs.iter().collect(),
        _ => vec![c],
    }
}

/// The top-level conjuncts of an effect.
fn effect_conjuncts(e: &Effect) -> Vec<&Effect> {
    match &e.kind {
        EffectKind::And(es) => es.iter().collect(),
        _ => vec![e],
    }
}

/// Every atom of a condition, in order.
fn condition_atoms<'a>(c: &'a Condition, out: &mut Vec<&'a Atom>) {
    match &c.kind {
        ConditionKind::Atom(a) => out.push(a),
        ConditionKind::Not(c) => condition_atoms(c, out),
        ConditionKind::And(cs) | ConditionKind::Or(cs) => {
            cs.iter().for_each(|c| condition_atoms(c, out));
        }
        ConditionKind::Imply(a, b) => {
            condition_atoms(a, out);
            condition_atoms(b, out);
        }
        ConditionKind::Exists(_, c) | ConditionKind::Forall(_, c) => condition_atoms(c, out),
        ConditionKind::Equal(..) | ConditionKind::Compare(..) | ConditionKind::Error => {}
    }
}

/// Every atom of a condition with its polarity (`false` under an odd number of negations,
/// counting an `imply`'s antecedent as negated).
fn condition_literals<'a>(c: &'a Condition, positive: bool, out: &mut Vec<(&'a Atom, bool)>) {
    match &c.kind {
        ConditionKind::Atom(a) => out.push((a, positive)),
        ConditionKind::Not(c) => condition_literals(c, !positive, out),
        ConditionKind::And(cs) | ConditionKind::Or(cs) => {
            cs.iter().for_each(|c| condition_literals(c, positive, out));
        }
        ConditionKind::Imply(a, b) => {
            condition_literals(a, !positive, out);
            condition_literals(b, positive, out);
        }
        ConditionKind::Exists(_, c) | ConditionKind::Forall(_, c) => {
            condition_literals(c, positive, out);
        }
        ConditionKind::Equal(..) | ConditionKind::Compare(..) | ConditionKind::Error => {}
    }
}

/// Every atom of an effect with whether it is added (`true`) or deleted; atoms of `when`
/// conditions count as deleted-or-added `None`.
fn effect_atoms<'a>(e: &'a Effect, out: &mut Vec<(&'a Atom, Option<bool>)>) {
    match &e.kind {
        EffectKind::And(es) => es.iter().for_each(|e| effect_atoms(e, out)),
        EffectKind::Add(a) => out.push((a, Some(true))),
        EffectKind::Delete(a) => out.push((a, Some(false))),
        EffectKind::Forall(_, e) => effect_atoms(e, out),
        EffectKind::When(c, e) => {
            let mut atoms = Vec::new();
            condition_atoms(c, &mut atoms);
            out.extend(atoms.into_iter().map(|a| (a, None)));
            effect_atoms(e, out);
        }
        EffectKind::Numeric(..) | EffectKind::Error => {}
    }
}

fn key(name: &pddl::Name) -> String {
    name.as_str().to_ascii_lowercase()
}

impl<'a> Parsed<'a> {
    fn new(files: &'a PddlPair) -> Parsed<'a> {
        let domain = pddl::parse_domain(&files.domain).value;
        let problem = pddl::parse_problem(&files.problem).value;
        let types = TypeTable::new(&domain);
        Parsed { files, domain, problem, types }
    }

    fn text(&self, file: FileKind, r: Range<usize>) -> String {
        let t = match file {
            FileKind::Domain => &self.files.domain,
            FileKind::Problem => &self.files.problem,
        };
        t.get(r).unwrap_or("").to_string()
    }

    fn removal(&self, file: FileKind, r: Range<usize>) -> Change {
        let t = match file {
            FileKind::Domain => &self.files.domain,
            FileKind::Problem => &self.files.problem,
        };
        Change { file, range: removal_range(t, r), text: String::new() }
    }

    /// Every atom used in the actions, with where.
    fn atom_uses(&self) -> Vec<AtomUse<'_>> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let mut atoms = Vec::new();
            if let Some(p) = &action.precondition {
                condition_atoms(p, &mut atoms);
            }
            out.extend(atoms.drain(..).map(|atom| AtomUse {
                action,
                place: Place::Precondition,
                atom,
            }));
            let mut eff = Vec::new();
            if let Some(e) = &action.effect {
                effect_atoms(e, &mut eff);
            }
            out.extend(eff.into_iter().map(|(atom, _)| AtomUse {
                action,
                place: Place::Effect,
                atom,
            }));
        }
        out
    }

    /// Actions whose effects add (`Some(true)`), delete (`Some(false)`) or either (`None`)
    /// `pred`.
    fn actions_changing(&self, pred: &str, polarity: Option<bool>) -> Vec<String> {
        self.domain
            .actions
            .iter()
            .filter(|a| {
                let mut eff = Vec::new();
                if let Some(e) = &a.effect {
                    effect_atoms(e, &mut eff);
                }
                eff.iter().any(|(atom, p)| {
                    atom.pred.is(pred) && p.is_some() && (polarity.is_none() || *p == polarity)
                })
            })
            .map(|a| a.name.to_string())
            .collect()
    }

    /// Actions whose preconditions mention `pred`.
    fn actions_needing(&self, pred: &str) -> Vec<String> {
        self.domain
            .actions
            .iter()
            .filter(|a| {
                let mut atoms = Vec::new();
                if let Some(p) = &a.precondition {
                    condition_atoms(p, &mut atoms);
                }
                atoms.iter().any(|atom| atom.pred.is(pred))
            })
            .map(|a| a.name.to_string())
            .collect()
    }

    /// Whether some action's precondition requires `pred` to be false somewhere.
    fn needed_false(&self, pred: &str) -> bool {
        self.domain.actions.iter().any(|a| {
            let mut lits = Vec::new();
            if let Some(p) = &a.precondition {
                condition_literals(p, true, &mut lits);
            }
            lits.iter().any(|(atom, positive)| !positive && atom.pred.is(pred))
        })
    }

    fn init_atoms(&self) -> Vec<&Atom> {
        self.problem
            .init
            .iter()
            .filter_map(|e| match e {
                InitEntry::Atom(a) => Some(a),
                _ => None,
            })
            .collect()
    }

    fn drop_precondition(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let Some(pre) = &action.precondition else { continue };
            let in_and = matches!(pre.kind, ConditionKind::And(_));
            for c in conjuncts(pre) {
                let mut atoms = Vec::new();
                condition_atoms(c, &mut atoms);
                let predicates: BTreeSet<String> = atoms.iter().map(|a| key(&a.pred)).collect();
                // Whoever makes a dropped precondition true is affected by the mistake.
                let related =
                    predicates.iter().flat_map(|p| self.actions_changing(p, None)).collect();
                out.push(self.conjunct_removal(
                    action,
                    c.span,
                    in_and,
                    "precondition",
                    predicates,
                    related,
                ));
            }
        }
        out
    }

    fn drop_effect(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let Some(eff) = &action.effect else { continue };
            let in_and = matches!(eff.kind, EffectKind::And(_));
            for e in effect_conjuncts(eff) {
                let mut atoms = Vec::new();
                effect_atoms(e, &mut atoms);
                let predicates: BTreeSet<String> =
                    atoms.iter().filter(|(_, p)| p.is_some()).map(|(a, _)| key(&a.pred)).collect();
                // Whoever needs a dropped effect is affected by the mistake.
                let related = predicates.iter().flat_map(|p| self.actions_needing(p)).collect();
                out.push(
                    self.conjunct_removal(action, e.span, in_and, "effect", predicates, related),
                );
            }
        }
        out
    }

    /// The candidate that removes the conjunct at `span` from `action`'s `what`
    /// (`precondition` or `effect`); a lone conjunct (not in an `and`) becomes `(and)`.
    fn conjunct_removal(
        &self,
        action: &Action,
        span: pddl::Span,
        in_and: bool,
        what: &str,
        predicates: BTreeSet<String>,
        mut related: BTreeSet<String>,
    ) -> Candidate {
        let r = span_range(span);
        let written = squash(&self.text(FileKind::Domain, r.clone()));
        let change = if in_and {
            self.removal(FileKind::Domain, r)
        } else {
            Change { file: FileKind::Domain, range: r, text: "(and)".into() }
        };
        related.remove(action.name.as_str());
        Candidate {
            changes: vec![change],
            description: format!("dropped the {what} `{written}` of `{}`", action.name),
            action: Some(action.name.to_string()),
            predicates: predicates.into_iter().collect(),
            atoms: vec![written],
            related_actions: related.into_iter().collect(),
            ..Candidate::default()
        }
    }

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

    fn wrong_init_atom(&self) -> Vec<Candidate> {
        let init = self.init_atoms();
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

    fn missing_init_atom(&self) -> Vec<Candidate> {
        self.init_atoms()
            .into_iter()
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

    /// Whether a goal conjunct holds in the initial state (closed world).
    fn holds_initially(&self, c: &Condition, stated: &BTreeSet<String>) -> bool {
        match &c.kind {
            ConditionKind::Atom(a) => stated.contains(&a.to_string().to_ascii_lowercase()),
            ConditionKind::Not(inner) => match &inner.kind {
                ConditionKind::Atom(a) => !stated.contains(&a.to_string().to_ascii_lowercase()),
                _ => false,
            },
            _ => false,
        }
    }

    fn trivial_goal(&self) -> Vec<Candidate> {
        let Some(goal) = &self.problem.goal else { return Vec::new() };
        let init = self.init_atoms();
        let stated: BTreeSet<String> =
            init.iter().map(|a| a.to_string().to_ascii_lowercase()).collect();
        let wrap = |kind| Condition { kind, span: pddl::Span::default() };
        let mut goals: Vec<Condition> = Vec::new();
        // The goal's own conjuncts that already hold: the task's change forgotten.
        let kept: Vec<Condition> = conjuncts(goal)
            .into_iter()
            .filter(|c| self.holds_initially(c, &stated))
            .cloned()
            .collect();
        if !kept.is_empty() && kept.len() < conjuncts(goal).len() {
            goals.push(if kept.len() == 1 {
                kept[0].clone()
            } else {
                wrap(ConditionKind::And(kept))
            });
        }
        // Or one fact of the initial state.
        goals.extend(init.iter().map(|a| wrap(ConditionKind::Atom((*a).clone()))));
        let original = squash(&self.text(FileKind::Problem, span_range(goal.span)));
        goals
            .into_iter()
            .map(|g| {
                let text = pddl::printer::print_condition(&g);
                let mut atoms = Vec::new();
                condition_atoms(&g, &mut atoms);
                Candidate {
                    changes: vec![Change {
                        file: FileKind::Problem,
                        range: span_range(goal.span),
                        text: text.clone(),
                    }],
                    description: format!("replaced the goal by `{text}`, which holds initially"),
                    predicates: atoms
                        .iter()
                        .map(|a| key(&a.pred))
                        .collect::<BTreeSet<_>>()
                        .into_iter()
                        .collect(),
                    atoms: vec![original.clone()],
                    introduced: Some(text),
                    ..Candidate::default()
                }
            })
            .collect()
    }

    fn missing_memory_predicate(&self) -> Vec<Candidate> {
        let Some(goal) = &self.problem.goal else { return Vec::new() };
        let is_and = matches!(goal.kind, ConditionKind::And(_));
        let init = self.init_atoms();
        let mut out = Vec::new();
        for c in conjuncts(goal) {
            let ConditionKind::Atom(atom) = &c.kind else { continue };
            let pred = key(&atom.pred);
            let setters = self.actions_changing(&pred, Some(true));
            // It only records that a step happened: set, never unset, false at first, and
            // never required to be false (`on` in a task that only ever puts things down is
            // not a memory predicate: grasping needs nothing on top).
            let memory = !setters.is_empty()
                && self.actions_changing(&pred, Some(false)).is_empty()
                && !init.iter().any(|a| a.pred.is(&pred))
                && !self.needed_false(&pred);
            if !memory {
                continue;
            }
            let r = span_range(c.span);
            let written = self.text(FileKind::Problem, r.clone());
            let mut changes = vec![if is_and {
                self.removal(FileKind::Problem, r)
            } else {
                Change { file: FileKind::Problem, range: r, text: "(and)".into() }
            }];
            // Nothing needs it: the draft never had it, so its effects go too.
            let needed = !self.actions_needing(&pred).is_empty();
            let mut effects = 0;
            if !needed {
                for action in &self.domain.actions {
                    let Some(eff) = &action.effect else { continue };
                    let is_and = matches!(eff.kind, EffectKind::And(_));
                    for e in effect_conjuncts(eff) {
                        if matches!(&e.kind, EffectKind::Add(a) if a.pred.is(&pred)) {
                            changes.push(if is_and {
                                self.removal(FileKind::Domain, span_range(e.span))
                            } else {
                                Change {
                                    file: FileKind::Domain,
                                    range: span_range(e.span),
                                    text: "(and)".into(),
                                }
                            });
                            effects += 1;
                        }
                    }
                }
            }
            let also = match effects {
                0 => String::new(),
                1 => format!(" and the effect of `{}` that sets it", setters.join("`, `")),
                _ => {
                    format!(" and the {effects} effects of `{}` that set it", setters.join("`, `"))
                }
            };
            out.push(Candidate {
                changes,
                description: format!(
                    "left the memory predicate `{pred}` out of the goal (`{written}`){also}"
                ),
                predicates: vec![pred],
                atoms: vec![written],
                related_actions: setters,
                ..Candidate::default()
            });
        }
        out
    }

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

    fn undeclared_predicate(&self) -> Vec<Candidate> {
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

    fn wrong_arity(&self) -> Vec<Candidate> {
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
                let wrong =
                    Atom { pred: u.atom.pred.clone(), args: args.into(), span: u.atom.span };
                let (was, now) = (u.atom.to_string(), wrong.to_string());
                out.push(Candidate {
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
                });
            }
        }
        out
    }

    fn wrong_type(&self) -> Vec<Candidate> {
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

    fn syntax_slip(&self) -> Vec<Candidate> {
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
        for a in self.init_atoms() {
            slip(FileKind::Problem, a, "the initial state".into(), None);
        }
        if let Some(goal) = &self.problem.goal {
            let mut atoms = Vec::new();
            condition_atoms(goal, &mut atoms);
            for a in atoms {
                slip(FileKind::Problem, a, "the goal".into(), None);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain d)
  (:requirements :typing)
  (:types rod tube - object)
  (:predicates
    (hand_empty)               ; the gripper is empty
    (holding ?r - rod)
    (in ?r - rod ?t - tube)
    (done_look ?r - rod)       ; memory
  )
  (:action grasp
    :parameters (?r - rod ?t - tube)
    :precondition (and
      (hand_empty)
      (in ?r ?t)
    )
    :effect (and
      (not (hand_empty))
      (holding ?r)
      (not (in ?r ?t))
    )
  )
  (:action look
    :parameters (?r - rod)
    :precondition (holding ?r)
    :effect (done_look ?r))
  (:action drop
    :parameters (?r - rod)
    :precondition (holding ?r)
    :effect (and (not (holding ?r)) (hand_empty)))
)
";
    const PROBLEM: &str = "(define (problem p)
  (:domain d)
  (:objects a b - rod t - tube)
  (:init
    (hand_empty)
    (in a t)
  )
  (:goal (and
    (holding a)
    (done_look a)
  ))
)
";

    fn pair() -> PddlPair {
        PddlPair { domain: DOMAIN.into(), problem: PROBLEM.into() }
    }

    #[test]
    fn every_operator_applies_and_undoes_exactly() {
        for op in Operator::ALL {
            for seed in 0..5 {
                let (m, rec) =
                    apply(op, &pair(), seed).unwrap_or_else(|| panic!("{op} does not apply"));
                assert_ne!(m, pair(), "{op}");
                assert_eq!(rec.undo(&m), Some(pair()), "{op}: {}", rec.description);
                assert_eq!(apply(op, &pair(), seed), Some((m, rec)), "{op} is deterministic");
            }
        }
    }

    #[test]
    fn conjuncts_leave_with_their_line() {
        let (m, rec) =
            apply(Operator::MissingInitAtom, &pair(), 0).unwrap_or_else(|| panic!("no mutation"));
        let removed = &rec.atoms[0];
        assert!(!m.problem.contains(&format!("    {removed}\n")), "{}", m.problem);
        assert_eq!(m.problem.lines().count(), PROBLEM.lines().count() - 1);
        assert!(pddl::parse_problem(&m.problem).diagnostics.is_empty());
    }

    #[test]
    fn a_memory_predicate_goes_with_its_effect() {
        let (m, rec) = apply(Operator::MissingMemoryPredicate, &pair(), 0)
            .unwrap_or_else(|| panic!("no mutation"));
        assert_eq!(rec.predicates, ["done_look"]);
        assert_eq!(rec.related_actions, ["look"]);
        assert!(
            !m.problem.contains("done_look") && m.domain.contains(":effect (and)"),
            "{}",
            m.domain
        );
        assert!(!pddl::parse_domain(&m.domain).has_errors());
    }

    #[test]
    fn mistakes_are_what_they_say() {
        let (m, rec) = apply(Operator::UndeclaredPredicate, &pair(), 1)
            .unwrap_or_else(|| panic!("no mutation"));
        let wrong = rec.introduced.clone().unwrap_or_default();
        let used = |t: &str| t.contains(&format!("({wrong} ")) || t.contains(&format!("({wrong})"));
        assert!(used(&m.domain) && !used(DOMAIN), "{wrong}");
        let analysis =
            pddl::analyze(pddl::Input { domain: &m.domain, problem: Some(&m.problem), plan: None });
        assert!(analysis.has_errors());
        let (m, _) =
            apply(Operator::SyntaxSlip, &pair(), 2).unwrap_or_else(|| panic!("no mutation"));
        let parens = |t: &str| t.matches('(').count() as i64 - t.matches(')').count() as i64;
        assert_eq!(parens(&m.domain) + parens(&m.problem), 1);
        let (m, rec) =
            apply(Operator::TrivialGoal, &pair(), 3).unwrap_or_else(|| panic!("no mutation"));
        assert!(
            m.problem.contains(&format!("(:goal {})", rec.introduced.unwrap_or_default())),
            "{}",
            m.problem
        );
        assert_eq!(Operator::from_name("wrong-arity"), Some(Operator::WrongArity));
    }

    #[test]
    fn operators_that_do_not_apply_say_so() {
        let bare = PddlPair {
            domain: "(define (domain d) (:predicates (p)))".into(),
            problem: "(define (problem x) (:domain d) (:init) (:goal (p)))".into(),
        };
        assert_eq!(apply(Operator::MissingInitAtom, &bare, 0), None);
        assert_eq!(apply(Operator::DropPrecondition, &bare, 0), None);
        assert_eq!(apply(Operator::WrongType, &bare, 0), None);
        assert!(applicable(&bare).contains(&Operator::SyntaxSlip));
    }
}
