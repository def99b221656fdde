//! Walks over the tree that many readers share: the conjuncts of a condition or an effect,
//! the atoms it mentions (with their polarity, or whether an effect adds or deletes them),
//! whether an effect does nothing, and the true atoms of a problem's initial state.
//!
//! The walks visit atoms in the order they are written. Only predicate atoms count: the
//! function terms of numeric comparisons and numeric effects are not atoms of a state.

use super::{Atom, Condition, ConditionKind, Effect, EffectKind, InitEntry, Problem};

/// Whether an atom is asserted or denied where it appears in a condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Polarity {
    /// Under an even number of negations: the condition needs it true.
    Positive,
    /// Under an odd number of negations (an `imply`'s antecedent counts as one): the
    /// condition needs it false.
    Negative,
}

impl Polarity {
    /// The other polarity.
    pub fn flip(self) -> Polarity {
        match self {
            Polarity::Positive => Polarity::Negative,
            Polarity::Negative => Polarity::Positive,
        }
    }

    /// Whether it is [`Polarity::Positive`].
    pub fn is_positive(self) -> bool {
        self == Polarity::Positive
    }
}

/// How an atom appears in an effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EffectUse {
    /// The effect makes it true.
    Add,
    /// `(not atom)`: the effect makes it false.
    Delete,
    /// It is read by the condition of a `(when c e)`, with its polarity there.
    Condition(Polarity),
}

impl EffectUse {
    /// Whether the effect changes the atom (adds or deletes it) rather than reads it.
    pub fn is_change(self) -> bool {
        matches!(self, EffectUse::Add | EffectUse::Delete)
    }
}

impl Condition {
    /// The top-level conjuncts: the parts of an `(and ...)`, or the condition itself.
    pub fn conjuncts(&self) -> &[Condition] {
        match &self.kind {
            ConditionKind::And(parts) => parts,
            _ => std::slice::from_ref(self),
        }
    }

    /// Calls `f` with every atom of the condition and its polarity, in written order (through
    /// `not`, `and`, `or`, `imply` and quantifiers; equalities and comparisons have none).
    pub fn for_each_atom<'a>(&'a self, mut f: impl FnMut(&'a Atom, Polarity)) {
        condition_atoms(self, Polarity::Positive, &mut f);
    }

    /// Every atom of the condition, in written order.
    pub fn atoms(&self) -> Vec<&Atom> {
        let mut out = Vec::new();
        self.for_each_atom(|a, _| out.push(a));
        out
    }
}

fn condition_atoms<'a, F: FnMut(&'a Atom, Polarity)>(c: &'a Condition, p: Polarity, f: &mut F) {
    match &c.kind {
        ConditionKind::Atom(a) => f(a, p),
        ConditionKind::Not(inner) => condition_atoms(inner, p.flip(), f),
        ConditionKind::And(parts) | ConditionKind::Or(parts) => {
            parts.iter().for_each(|part| condition_atoms(part, p, f));
        }
        ConditionKind::Imply(a, b) => {
            condition_atoms(a, p.flip(), f);
            condition_atoms(b, p, f);
        }
        ConditionKind::Exists(_, body) | ConditionKind::Forall(_, body) => {
            condition_atoms(body, p, f);
        }
        ConditionKind::Equal(..) | ConditionKind::Compare(..) | ConditionKind::Error => {}
    }
}

impl Effect {
    /// The top-level conjuncts: the parts of an `(and ...)`, or the effect itself.
    pub fn conjuncts(&self) -> &[Effect] {
        match &self.kind {
            EffectKind::And(parts) => parts,
            _ => std::slice::from_ref(self),
        }
    }

    /// Calls `f` with every atom of the effect and how it is used, in written order
    /// (through `and`, `forall` and `when`; a `when`'s condition atoms come before its
    /// effect's).
    pub fn for_each_atom<'a>(&'a self, mut f: impl FnMut(&'a Atom, EffectUse)) {
        effect_atoms(self, &mut f);
    }

    /// Every atom of the effect, `when` conditions included, in written order.
    pub fn atoms(&self) -> Vec<&Atom> {
        let mut out = Vec::new();
        self.for_each_atom(|a, _| out.push(a));
        out
    }

    /// Whether the effect is only `(and)`s: it does nothing. (An unreadable effect is not
    /// empty: a diagnostic already says what is wrong with it.)
    pub fn is_empty(&self) -> bool {
        match &self.kind {
            EffectKind::And(parts) => parts.iter().all(Effect::is_empty),
            _ => false,
        }
    }
}

fn effect_atoms<'a, F: FnMut(&'a Atom, EffectUse)>(e: &'a Effect, f: &mut F) {
    match &e.kind {
        EffectKind::And(parts) => parts.iter().for_each(|part| effect_atoms(part, f)),
        EffectKind::Add(a) => f(a, EffectUse::Add),
        EffectKind::Delete(a) => f(a, EffectUse::Delete),
        EffectKind::Forall(_, body) => effect_atoms(body, f),
        EffectKind::When(c, body) => {
            condition_atoms(c, Polarity::Positive, &mut |a, p| f(a, EffectUse::Condition(p)));
            effect_atoms(body, f);
        }
        EffectKind::Numeric(..) | EffectKind::Error => {}
    }
}

impl Problem {
    /// The atoms `(:init ...)` states true, in written order (not `(not ...)` entries or
    /// numeric values).
    pub fn init_atoms(&self) -> impl Iterator<Item = &Atom> {
        self.init.iter().filter_map(|e| match e {
            InitEntry::Atom(a) => Some(a),
            _ => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn action(text: &str) -> crate::ast::Action {
        let domain = format!("(define (domain d) {text})");
        let parsed = crate::parse_domain(&domain);
        parsed.value.actions.into_iter().next().unwrap_or_else(|| panic!("no action in {text}"))
    }

    fn show<T: Copy + std::fmt::Debug>(atoms: Vec<(&Atom, T)>) -> Vec<String> {
        atoms.into_iter().map(|(a, u)| format!("{a} {u:?}")).collect()
    }

    #[test]
    fn condition_atoms_carry_their_polarity() {
        let a = action(
            "(:action a :parameters (?x) :precondition (and (p ?x) (not (q ?x))
               (imply (r ?x) (not (s))) (or (exists (?y) (t ?x ?y)) (= ?x ?x))
               (not (forall (?y) (not (u ?y)))) (< (f) 1)))",
        );
        let pre = a.precondition.unwrap_or_else(|| panic!("no precondition"));
        let mut seen = Vec::new();
        pre.for_each_atom(|a, p| seen.push((a, p)));
        assert_eq!(
            show(seen),
            [
                "(p ?x) Positive",
                "(q ?x) Negative",
                "(r ?x) Negative",
                "(s) Negative",
                "(t ?x ?y) Positive",
                "(u ?y) Positive",
            ]
        );
        assert_eq!(pre.atoms().len(), 6);
        assert_eq!(pre.conjuncts().len(), 6);
        let lone = action("(:action a :precondition (p))");
        let lone = lone.precondition.unwrap_or_else(|| panic!("no precondition"));
        assert_eq!(lone.conjuncts(), std::slice::from_ref(&lone));
    }

    #[test]
    fn effect_atoms_say_how_they_are_used() {
        let a = action(
            "(:action a :parameters (?x) :effect (and (p ?x) (not (q ?x))
               (forall (?y) (when (and (r ?y) (not (s ?y))) (and (t ?y) (not (p ?y)))))
               (increase (total-cost) 1)))",
        );
        let eff = a.effect.unwrap_or_else(|| panic!("no effect"));
        let mut seen = Vec::new();
        eff.for_each_atom(|a, u| seen.push((a, u)));
        assert_eq!(
            show(seen),
            [
                "(p ?x) Add",
                "(q ?x) Delete",
                "(r ?y) Condition(Positive)",
                "(s ?y) Condition(Negative)",
                "(t ?y) Add",
                "(p ?y) Delete",
            ]
        );
        assert_eq!(eff.atoms().len(), 6);
        assert_eq!(eff.conjuncts().len(), 4);
        assert!(!eff.is_empty());
        assert!(
            EffectUse::Delete.is_change() && !EffectUse::Condition(Polarity::Positive).is_change()
        );
    }

    #[test]
    fn only_nested_ands_are_empty_effects() {
        let effect = |text: &str| {
            action(&format!("(:action a :effect {text})"))
                .effect
                .unwrap_or_else(|| panic!("no effect in {text}"))
        };
        assert!(effect("(and)").is_empty());
        assert!(effect("(and (and) (and (and)))").is_empty());
        assert!(!effect("(and (and) (p))").is_empty());
        assert!(!effect("(increase (total-cost) 1)").is_empty());
    }

    #[test]
    fn init_atoms_are_the_true_ones() {
        let problem = crate::parse_problem(
            "(define (problem p) (:domain d) (:init (a) (not (b)) (= (f) 2) (c x)))",
        )
        .value;
        let atoms: Vec<String> = problem.init_atoms().map(ToString::to_string).collect();
        assert_eq!(atoms, ["(a)", "(c x)"]);
    }
}
