//! The SAM-style action-model learner: per action name, lifted over its parameters, the
//! preconditions are the (positive and negative) atoms that held in the state before every
//! annotated occurrence, and the effects are the atoms that became true or false across
//! every occurrence's segment. Atoms about other objects are covered by one universally
//! quantified variable (`no other object is held`, `whatever it was lined up with before,
//! it is not now`, `if it is inside a container, that container is open`).

use std::collections::BTreeSet;

use crate::entity::Universe;
use crate::fact::{Fact, FactSet};
use crate::predicate::Predicate;
use crate::schema::{Condition, Effect, Pattern, PredTable, Schema, Term};
use crate::steps::Occurrence;
use crate::types::{OBJECT, TypeId};

/// The observed data the learner works from: the annotated steps with their argument
/// indices and the observed states at their boundaries.
#[derive(Clone, Debug)]
pub(crate) struct Episode {
    /// The annotated steps, in order.
    pub occurrences: Vec<Occurrence>,
    /// Per step, its arguments' object indices.
    pub args: Vec<Vec<u16>>,
    /// Per step, the observed state at its first sample.
    pub pre: Vec<FactSet>,
    /// Per step, the observed state at its last sample.
    pub post: Vec<FactSet>,
    /// The observed state at the first sample of the trajectory.
    pub init: FactSet,
    /// The observed state at the last sample of the trajectory.
    pub last: FactSet,
}

/// An observed change no learned effect accounts for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Unexplained {
    /// The step (index into the episode).
    pub occurrence: usize,
    /// The atom.
    pub fact: Fact,
    /// Whether it became true (else false).
    pub became_true: bool,
}

/// What the learner produced.
#[derive(Clone, Debug)]
pub(crate) struct Learned {
    /// The predicates.
    pub table: PredTable,
    /// One schema per action name, in order of first occurrence.
    pub schemas: Vec<Schema>,
    /// Per step, the schema it is an occurrence of.
    pub schema_of: Vec<usize>,
    /// Observed changes that no effect explains.
    pub unexplained: Vec<Unexplained>,
    /// Preconditions dropped as implied by the vocabulary's invariants, per schema.
    pub redundant: Vec<Vec<Condition>>,
}

/// The types of objects seen in each predicate's slots, for telling informative negative
/// conditions from vacuous ones.
struct Seen(BTreeSet<(u16, [TypeId; 2])>);

impl Seen {
    fn new(universe: &Universe, episode: &Episode) -> Seen {
        let ty = |i: u16| universe.entities.get(usize::from(i)).map_or(OBJECT, |e| e.ty);
        let mut seen = BTreeSet::new();
        let states = episode.pre.iter().chain(&episode.post).chain([&episode.init, &episode.last]);
        for s in states {
            for f in s {
                seen.insert((f.pred, [ty(f.args[0]), ty(f.args[1])]));
            }
        }
        Seen(seen)
    }

    /// Whether an atom of `pattern`'s shape, with parameters of `params`' types, was ever
    /// true of some objects (an atom naming one parameter twice never counts: `(not (on ?o
    /// ?o))` says nothing).
    fn informative(&self, universe: &Universe, pattern: &Pattern, params: &[TypeId]) -> bool {
        let t = pattern.terms();
        if t.len() == 2 && t[0] == t[1] {
            return false;
        }
        self.0.iter().filter(|(p, _)| *p == pattern.pred).any(|(_, types)| {
            pattern.terms().iter().enumerate().all(|(slot, t)| match t {
                Term::Param(i) => params
                    .get(usize::from(*i))
                    .is_some_and(|&pt| universe.types.overlap(types[slot], pt)),
                Term::Free => true,
            })
        })
    }
}

impl Seen {
    /// Whether predicate `pred` was ever true with an object of type `ty` (or one of its
    /// subtypes) in slot `slot`.
    fn in_slot(&self, universe: &Universe, pred: u16, slot: usize, ty: TypeId) -> bool {
        self.0.iter().any(|(p, types)| *p == pred && universe.types.is_sub(types[slot], ty))
    }
}

/// Every lifted atom over `n_params` parameters: those without the quantified variable and
/// those with it exactly once. Memory predicates (in `table` after the geometric ones) only
/// appear over distinct parameters.
fn patterns(table: &PredTable, n_params: usize) -> (Vec<Pattern>, Vec<Pattern>) {
    let mut literal = Vec::new();
    let mut quantified = Vec::new();
    let params: Vec<Term> = (0..n_params.min(255)).map(|i| Term::Param(i as u8)).collect();
    for (id, entry) in table.entries.iter().enumerate() {
        let pred = id as u16;
        let memory = entry.geo.is_none();
        match entry.arity {
            0 => literal.push(Pattern { pred, arity: 0, terms: [Term::Free; 2] }),
            1 => {
                for &a in &params {
                    literal.push(Pattern { pred, arity: 1, terms: [a, Term::Free] });
                }
                quantified.push(Pattern { pred, arity: 1, terms: [Term::Free, Term::Free] });
            }
            _ => {
                for &a in &params {
                    for &b in params.iter().filter(|&&b| !memory || b != a) {
                        literal.push(Pattern { pred, arity: 2, terms: [a, b] });
                    }
                    quantified.push(Pattern { pred, arity: 2, terms: [a, Term::Free] });
                    quantified.push(Pattern { pred, arity: 2, terms: [Term::Free, a] });
                }
            }
        }
    }
    (literal, quantified)
}

fn is(p: &Pattern, q: Predicate) -> bool {
    Predicate::ALL.get(usize::from(p.pred)) == Some(&q)
}

/// Whether `c` follows from the positive literals `pos` by the vocabulary's invariants:
/// `at`, `holding` and `inspecting` hold of one thing at most; `hand_empty` means nothing is
/// held, and what is inspected is held; a held object is on, inside, near or blocking
/// nothing, and nothing blocks it; and a negative literal follows from a quantified one
/// that covers it.
fn implied(c: &Condition, pos: &[Pattern], others: &[Condition]) -> bool {
    let has = |q: Predicate| pos.iter().any(|p| is(p, q));
    let holds_param =
        |q: Predicate, i: u8| pos.iter().any(|p| is(p, q) && p.terms[0] == Term::Param(i));
    let held_relation = |p: &Pattern| {
        p.terms().iter().enumerate().any(|(slot, t)| match t {
            Term::Param(i) => {
                holds_param(Predicate::Holding, *i)
                    && ((slot == 0 && (is(p, Predicate::On) || is(p, Predicate::Inside)))
                        || is(p, Predicate::Blocks)
                        || is(p, Predicate::Near))
            }
            Term::Free => false,
        })
    };
    // A negative literal is one instance of a quantified one that lets the parameter in.
    let covered = |p: &Pattern| {
        others.iter().any(|o| match o {
            Condition::NoneOf { pattern: q, except } => {
                q.pred == p.pred
                    && q.terms().iter().zip(p.terms()).all(|(a, b)| match (a, b) {
                        (Term::Free, Term::Param(i)) => !except.contains(i),
                        _ => a == b,
                    })
            }
            _ => false,
        })
    };
    match c {
        Condition::NoneOf { pattern, except } => {
            let exclusive = [Predicate::At, Predicate::Holding, Predicate::Inspecting]
                .into_iter()
                .any(|q| is(pattern, q) && except.iter().any(|&i| holds_param(q, i)));
            let empty_hand = has(Predicate::HandEmpty)
                && (is(pattern, Predicate::Holding) || is(pattern, Predicate::Inspecting));
            exclusive || empty_hand || held_relation(pattern)
        }
        Condition::Lit { positive: false, pattern } => {
            covered(pattern)
                || (has(Predicate::HandEmpty)
                    && (is(pattern, Predicate::Holding) || is(pattern, Predicate::Inspecting)))
                || (is(pattern, Predicate::HandEmpty) && has(Predicate::Holding))
                || held_relation(pattern)
        }
        _ => false,
    }
}

/// Learns one schema from its occurrences `occ` (indices into `episode`). A `tolerant`
/// schema keeps as a precondition an atom over its parameters that held before all of at
/// least three occurrences but one (one boundary observation may be off).
fn learn_schema(
    name: &str,
    occ: &[usize],
    universe: &Universe,
    episode: &Episode,
    seen: &Seen,
    table: &PredTable,
    tolerant: bool,
) -> (Schema, Vec<Condition>) {
    let n = universe.len();
    let n_params = occ.first().map_or(0, |&o| episode.args[o].len());
    let mut params: Vec<TypeId> = Vec::with_capacity(n_params);
    for slot in 0..n_params {
        let mut t: Option<TypeId> = None;
        for &o in occ {
            let ty = episode.args[o]
                .get(slot)
                .and_then(|&a| universe.entities.get(usize::from(a)))
                .map_or(OBJECT, |e| e.ty);
            t = Some(t.map_or(ty, |x| universe.types.lca(x, ty)));
        }
        params.push(t.unwrap_or(OBJECT));
    }
    let (literal, quantified) = patterns(table, n_params);
    let mut pre = Vec::new();
    let mut eff = Vec::new();
    let non_args = |o: usize| {
        let args = &episode.args[o];
        (0..n as u16).filter(move |z| !args.contains(z))
    };
    for p in &literal {
        let before: Vec<bool> =
            occ.iter().map(|&o| episode.pre[o].contains(&p.ground(&episode.args[o], 0))).collect();
        let after: Vec<bool> =
            occ.iter().map(|&o| episode.post[o].contains(&p.ground(&episode.args[o], 0))).collect();
        // What was done is only ever required, never forbidden.
        let memory = table.get(p.pred).is_some_and(|e| e.geo.is_none());
        let held = before.iter().filter(|&&b| b).count();
        let enough = if tolerant && before.len() >= 3 { before.len() - 1 } else { before.len() };
        if held >= enough {
            pre.push(Condition::Lit { positive: true, pattern: *p });
        } else if !memory && before.iter().all(|&b| !b) && seen.informative(universe, p, &params) {
            pre.push(Condition::Lit { positive: false, pattern: *p });
        }
        let became_true = before.iter().zip(&after).any(|(&b, &a)| !b && a);
        let became_false = before.iter().zip(&after).any(|(&b, &a)| b && !a);
        if became_true && after.iter().all(|&a| a) {
            eff.push(Effect::Add(*p));
        } else if became_false && after.iter().all(|&a| !a) {
            eff.push(Effect::Del(*p));
        }
    }
    for q in &quantified {
        // What was done is only ever required (`it was placed somewhere`), never forbidden.
        let memory = table.get(q.pred).is_some_and(|e| e.geo.is_none());
        let except_where = |states: &[FactSet]| -> Vec<u8> {
            (0..n_params)
                .filter(|&i| {
                    occ.iter().any(|&o| {
                        let args = &episode.args[o];
                        states[o].contains(&q.ground(args, args[i]))
                    })
                })
                .map(|i| i as u8)
                .collect()
        };
        let none_before = occ.iter().all(|&o| {
            non_args(o).all(|z| !episode.pre[o].contains(&q.ground(&episode.args[o], z)))
        });
        if !memory && none_before && seen.informative(universe, q, &params) {
            pre.push(Condition::NoneOf { pattern: *q, except: except_where(&episode.pre) });
        }
        let some_before = occ
            .iter()
            .all(|&o| non_args(o).any(|z| episode.pre[o].contains(&q.ground(&episode.args[o], z))));
        if some_before {
            pre.push(Condition::Some { pattern: *q });
        }
        let none_after = occ.iter().all(|&o| {
            non_args(o).all(|z| !episode.post[o].contains(&q.ground(&episode.args[o], z)))
        });
        let some_deleted = occ.iter().any(|&o| {
            let args = &episode.args[o];
            non_args(o).any(|z| {
                let f = q.ground(args, z);
                episode.pre[o].contains(&f) && !episode.post[o].contains(&f)
            })
        });
        if !memory && none_after && some_deleted {
            eff.push(Effect::DelAll { pattern: *q, except: except_where(&episode.post) });
        }
    }
    // Implications: whatever the parameter is related to (inside, on, ...) is open, or not.
    let open = Pattern {
        pred: crate::fact::pred_id(Predicate::Open),
        arity: 1,
        terms: [Term::Free, Term::Free],
    };
    for a in quantified
        .iter()
        .filter(|q| q.arity == 2 && table.get(q.pred).is_some_and(|e| e.geo.is_some()))
    {
        let mut support = false;
        let mut valid = [true, true];
        for &o in occ {
            let args = &episode.args[o];
            for z in 0..n as u16 {
                if episode.pre[o].contains(&a.ground(args, z)) {
                    // Support only from things that can be open at all.
                    let ty = universe.entities.get(usize::from(z)).map_or(OBJECT, |e| e.ty);
                    support |= seen.in_slot(universe, open.pred, 0, ty);
                    let c = episode.pre[o].contains(&open.ground(args, z));
                    valid[0] &= c;
                    valid[1] &= !c;
                }
            }
        }
        for (positive, ok) in [(true, valid[0]), (false, valid[1])] {
            if support && ok && seen.informative(universe, &open, &params) {
                pre.push(Condition::Implies { antecedent: *a, positive, consequent: open });
            }
        }
    }
    let pos: Vec<Pattern> = pre
        .iter()
        .filter_map(|c| match c {
            Condition::Lit { positive: true, pattern } => Some(*pattern),
            _ => None,
        })
        .collect();
    let all = pre.clone();
    let (redundant, pre): (Vec<Condition>, Vec<Condition>) =
        pre.into_iter().partition(|c| implied(c, &pos, &all));
    (Schema { name: name.to_string(), params, pre, eff, occurrences: occ.to_vec() }, redundant)
}

/// Learns a schema for every action the episode's steps use. With `order_memory` (for
/// demonstrations without a scene, whose vocabulary cannot see mechanisms), every action also
/// remembers that it was done (`done_ACTION`), and what was done before every occurrence of
/// an action on the same objects becomes its precondition: the demonstrated order is kept.
///
/// The actions in `tolerant` (those the pipeline's feedback says were executed where they
/// could not be) learn their preconditions tolerating one odd observation.
pub(crate) fn learn(
    universe: &Universe,
    episode: &Episode,
    order_memory: bool,
    tolerant: &[String],
) -> Learned {
    let mut names: Vec<&str> = Vec::new();
    let mut schema_of = Vec::with_capacity(episode.occurrences.len());
    for o in &episode.occurrences {
        let k = match names.iter().position(|n| *n == o.action) {
            Some(k) => k,
            None => {
                names.push(&o.action);
                names.len() - 1
            }
        };
        schema_of.push(k);
    }
    let mut table = PredTable::geometric();
    let mut remembered = std::borrow::Cow::Borrowed(episode);
    if order_memory {
        let mut e = episode.clone();
        let mut done = FactSet::new();
        for (o, &k) in schema_of.iter().enumerate() {
            let arity = episode.args[o].len();
            if arity > 2 {
                continue;
            }
            let pred = table.add_memory(k, names[k], arity);
            e.pre[o].extend(done.iter().copied());
            done.insert(Fact::new(
                pred,
                &episode.args[o].iter().map(|&a| usize::from(a)).collect::<Vec<_>>(),
            ));
            e.post[o].extend(done.iter().copied());
        }
        e.last.extend(done.iter().copied());
        remembered = std::borrow::Cow::Owned(e);
    }
    let episode: &Episode = &remembered;
    let seen = Seen::new(universe, episode);
    let mut schemas = Vec::with_capacity(names.len());
    let mut redundant = Vec::with_capacity(names.len());
    for (k, name) in names.iter().enumerate() {
        let occ: Vec<usize> = (0..schema_of.len()).filter(|&o| schema_of[o] == k).collect();
        let tolerates = tolerant.iter().any(|t| t.eq_ignore_ascii_case(name));
        let (s, r) = learn_schema(name, &occ, universe, episode, &seen, &table, tolerates);
        schemas.push(s);
        redundant.push(r);
    }
    let n = universe.len();
    let mut unexplained = Vec::new();
    for (o, &k) in schema_of.iter().enumerate() {
        let predicted = schemas[k].apply(&episode.args[o], &episode.pre[o], n);
        for f in episode.post[o].symmetric_difference(&predicted) {
            unexplained.push(Unexplained {
                occurrence: o,
                fact: *f,
                became_true: episode.post[o].contains(f),
            });
        }
    }
    Learned { table, schemas, schema_of, unexplained, redundant }
}
