//! Delete-relaxed reachability over the learned model's ground actions, with negative
//! literals as facts of their own (an atom false initially, or made false by some action,
//! can be relied on being false). Used to find landmarks: ground actions every plan for a
//! goal must contain, so that memory atoms are not asked for what the goal forces anyway.

use std::collections::BTreeSet;

use crate::fact::{Fact, FactSet};
use crate::schema::{Condition, Effect, Schema};
use crate::types::Types;

/// The most ground actions the landmark analysis enumerates (beyond, it is skipped and
/// every memory atom stays in the goal).
pub(crate) const MAX_GROUND_ACTIONS: usize = 20_000;
/// The most ground actions times objects (the cost of one relaxed pass over quantified
/// conditions) the landmark analysis accepts.
pub(crate) const MAX_GROUND_WORK: usize = 1_000_000;

/// A ground action: a schema and its arguments.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Ground {
    /// The schema.
    pub schema: usize,
    /// The arguments.
    pub args: Vec<u16>,
}

/// Every ground action whose arguments fit the schemas' parameter types, or `None` if
/// there are more than [`MAX_GROUND_ACTIONS`].
pub(crate) fn ground_actions(
    schemas: &[Schema],
    object_types: &[usize],
    types: &Types,
) -> Option<Vec<Ground>> {
    let mut out = Vec::new();
    for (k, s) in schemas.iter().enumerate() {
        let fits: Vec<Vec<u16>> = s
            .params
            .iter()
            .map(|&t| {
                (0..object_types.len())
                    .filter(|&o| types.is_sub(object_types[o], t))
                    .map(|o| o as u16)
                    .collect()
            })
            .collect();
        let mut tuples: Vec<Vec<u16>> = vec![Vec::new()];
        for choices in &fits {
            let mut next = Vec::with_capacity(tuples.len().saturating_mul(choices.len()));
            for t in &tuples {
                for &c in choices {
                    let mut u = t.clone();
                    u.push(c);
                    next.push(u);
                }
            }
            tuples = next;
            let total = out.len() + tuples.len();
            if total > MAX_GROUND_ACTIONS
                || total.saturating_mul(object_types.len()) > MAX_GROUND_WORK
            {
                return None;
            }
        }
        out.extend(tuples.into_iter().map(|args| Ground { schema: k, args }));
    }
    Some(out)
}

/// What the relaxation can make true and false.
struct Reach<'a> {
    init: &'a FactSet,
    made_true: BTreeSet<Fact>,
    made_false: BTreeSet<Fact>,
}

impl Reach<'_> {
    fn can(&self, f: &Fact, value: bool) -> bool {
        if value {
            self.init.contains(f) || self.made_true.contains(f)
        } else {
            !self.init.contains(f) || self.made_false.contains(f)
        }
    }

    fn condition(&self, c: &Condition, args: &[u16], n: usize) -> bool {
        match c {
            Condition::Lit { positive, pattern } => self.can(&pattern.ground(args, 0), *positive),
            Condition::NoneOf { pattern, except } => (0..n as u16)
                .filter(|z| !except.iter().any(|&i| args.get(usize::from(i)) == Some(z)))
                .all(|z| self.can(&pattern.ground(args, z), false)),
            Condition::Some { pattern } => (0..n as u16)
                .filter(|z| !args.contains(z))
                .any(|z| self.can(&pattern.ground(args, z), true)),
            Condition::Implies { antecedent, positive, consequent } => (0..n as u16).all(|z| {
                self.can(&antecedent.ground(args, z), false)
                    || self.can(&consequent.ground(args, z), *positive)
            }),
        }
    }

    fn apply(&mut self, s: &Schema, args: &[u16], n: usize) -> bool {
        let mut changed = false;
        for e in &s.eff {
            match e {
                Effect::Add(p) => changed |= self.made_true.insert(p.ground(args, 0)),
                Effect::Del(p) => changed |= self.made_false.insert(p.ground(args, 0)),
                Effect::DelAll { pattern, except } => {
                    for z in (0..n as u16)
                        .filter(|z| !except.iter().any(|&i| args.get(usize::from(i)) == Some(z)))
                    {
                        changed |= self.made_false.insert(pattern.ground(args, z));
                    }
                }
            }
        }
        changed
    }
}

/// Whether every literal of `goal` (atom, value) can be reached from `init` in the delete
/// relaxation without ground action `excluded`.
pub(crate) fn reachable(
    schemas: &[Schema],
    ground: &[Ground],
    init: &FactSet,
    n_objects: usize,
    goal: &[(Fact, bool)],
    excluded: Option<usize>,
) -> bool {
    let mut r = Reach { init, made_true: BTreeSet::new(), made_false: BTreeSet::new() };
    let mut applied = vec![false; ground.len()];
    loop {
        if goal.iter().all(|(f, v)| r.can(f, *v)) {
            return true;
        }
        let mut progress = false;
        for (g_idx, g) in ground.iter().enumerate() {
            if applied[g_idx] || Some(g_idx) == excluded {
                continue;
            }
            let Some(s) = schemas.get(g.schema) else { continue };
            if s.pre.iter().all(|c| r.condition(c, &g.args, n_objects)) {
                applied[g_idx] = true;
                progress |= r.apply(s, &g.args, n_objects);
            }
        }
        if !progress {
            return goal.iter().all(|(f, v)| r.can(f, *v));
        }
    }
}
