//! Mutex groups: sets of facts of which at most one holds in any reachable state, found by
//! invariant synthesis (Helmert 2009, Fast Downward's `invariant_finder`).
//!
//! A candidate invariant is a set of *parts*, each a predicate with at most one *counted*
//! argument; the other arguments are the invariant's parameters. For each binding of the
//! parameters, the atoms of all parts that agree with it form one *instance*, and the
//! candidate claims that no operator raises an instance's number of true atoms above one.
//! Candidates start as one predicate each and are refined, as Fast Downward refines them,
//! by a predicate the unbalancing operator deletes. Unlike Fast Downward, which proves a
//! candidate on the action schemas, a candidate is proven here on the ground operators (what
//! the search applies), so the proof needs no unification: an instance is a tuple of
//! objects. An operator *balances* an added atom when it deletes an atom of the same
//! instance that its precondition (or the effect's condition) requires, and adds no second
//! atom of it. Instances with at most one atom true initially are then mutex groups by
//! induction over the operators.

use std::collections::VecDeque;

use rustc_hash::{FxHashMap, FxHashSet};

use crate::task::{FactId, OpId, Task};

/// Candidate invariants synthesis may examine (Fast Downward's bound is 100,000).
const MAX_CANDIDATES: usize = 10_000;
/// Operator checks, each counted with the atoms it adds, synthesis may spend (a
/// deterministic bound on its time, about 0.1 s).
const MAX_WORK: u64 = 2_000_000;
/// An argument position that is not counted.
const NONE: u8 = u8::MAX;

/// Mutex groups of a task.
#[derive(Clone, Debug, Default)]
pub struct MutexGroups {
    /// The groups, each its facts ascending (at least two), the groups in a deterministic
    /// order.
    pub groups: Vec<Vec<FactId>>,
    /// For each fact, the groups it is in, ascending.
    pub of_fact: Vec<Vec<u32>>,
}

impl MutexGroups {
    /// The mutex groups of `task` that invariant synthesis proves within its bounds.
    pub fn find(task: &Task) -> MutexGroups {
        let atoms = Atoms::new(task);
        let invariants = synthesize(task, &atoms, MAX_CANDIDATES, MAX_WORK);
        let groups = instantiate(task, &atoms, &invariants);
        let mut of_fact = vec![Vec::new(); task.n_facts()];
        for (g, facts) in groups.iter().enumerate() {
            for &f in facts {
                of_fact[f as usize].push(g as u32);
            }
        }
        MutexGroups { groups, of_fact }
    }

    /// Whether `a` and `b` are different facts that cannot hold together.
    pub fn are_mutex(&self, a: FactId, b: FactId) -> bool {
        if a == b {
            return false;
        }
        let (Some(ga), Some(gb)) = (self.of_fact.get(a as usize), self.of_fact.get(b as usize))
        else {
            return false;
        };
        // Both ascending: a merge.
        let (mut i, mut j) = (0, 0);
        while i < ga.len() && j < gb.len() {
            match ga[i].cmp(&gb[j]) {
                std::cmp::Ordering::Equal => return true,
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
            }
        }
        false
    }

    /// A partition of the grouped facts into variables, as Fast Downward's translator
    /// chooses them: repeatedly the group with the most facts not yet in a variable (the
    /// first of equals), those facts; groups left with fewer than two are not variables.
    pub fn variables(&self) -> Vec<Vec<FactId>> {
        let mut covered: FxHashSet<FactId> = FxHashSet::default();
        let mut left: Vec<Vec<FactId>> = self.groups.clone();
        let mut out = Vec::new();
        loop {
            let best = left
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.len().cmp(&b.1.len()).then(b.0.cmp(&a.0)))
                .map(|(i, g)| (i, g.len()));
            let Some((i, len)) = best else { break };
            if len < 2 {
                break;
            }
            let chosen = std::mem::take(&mut left[i]);
            covered.extend(chosen.iter().copied());
            for g in &mut left {
                g.retain(|f| !covered.contains(f));
            }
            out.push(chosen);
        }
        out
    }
}

/// The ground atoms of the task's basic facts, split into predicate and arguments.
struct Atoms {
    /// For each fact, its predicate (`u32::MAX` for derived facts, which no invariant has).
    pred: Vec<u32>,
    /// For each fact, its arguments' range in `args`.
    range: Vec<(u32, u32)>,
    args: Vec<u32>,
    /// For each predicate, its arity.
    arity: Vec<u8>,
    /// For each predicate, the operators that add one of its atoms (in any effect).
    adders: Vec<Vec<OpId>>,
    /// For each predicate, its facts.
    facts: Vec<Vec<FactId>>,
}

impl Atoms {
    fn new(task: &Task) -> Atoms {
        let mut preds: FxHashMap<&str, u32> = FxHashMap::default();
        let mut objects: FxHashMap<&str, u32> = FxHashMap::default();
        let (mut pred, mut range, mut args) = (Vec::new(), Vec::new(), Vec::new());
        let mut arity: Vec<u8> = Vec::new();
        let mut facts: Vec<Vec<FactId>> = Vec::new();
        for (f, name) in task.facts.iter().enumerate() {
            let start = args.len() as u32;
            let mut words = name.trim_start_matches('(').trim_end_matches(')').split(' ');
            let head = words.next().unwrap_or("");
            let derived = task.derived.get(f).copied().unwrap_or(false);
            if derived {
                pred.push(u32::MAX);
                range.push((start, start));
                continue;
            }
            for w in words.filter(|w| !w.is_empty()) {
                let next = objects.len() as u32;
                args.push(*objects.entry(w).or_insert(next));
            }
            let n = args.len() as u32 - start;
            let next = preds.len() as u32;
            let p = *preds.entry(head).or_insert(next);
            if p as usize == arity.len() {
                arity.push(n.min(u32::from(NONE - 1)) as u8);
                facts.push(Vec::new());
            }
            if u32::from(arity[p as usize]) != n {
                // Not one shape: leave the fact out of every invariant.
                pred.push(u32::MAX);
                range.push((start, start));
                continue;
            }
            pred.push(p);
            range.push((start, args.len() as u32));
            facts[p as usize].push(f as FactId);
        }
        let mut adders = vec![Vec::new(); arity.len()];
        for (o, op) in task.ops.iter().enumerate() {
            let adds = op.add.iter().chain(op.cond.iter().flat_map(|c| c.add.iter()));
            for &f in adds {
                if let Some(&p) = pred.get(f as usize).filter(|&&p| p != u32::MAX) {
                    adders[p as usize].push(o as OpId);
                }
            }
        }
        for a in &mut adders {
            a.dedup();
        }
        Atoms { pred, range, args, arity, adders, facts }
    }

    fn args(&self, f: FactId) -> &[u32] {
        let (a, b) = self.range[f as usize];
        &self.args[a as usize..b as usize]
    }
}

/// A part of an invariant: a predicate, its counted argument position (or [`NONE`]), and
/// for each parameter of the invariant the argument position that holds it.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Part {
    pred: u32,
    counted: u8,
    order: Vec<u8>,
}

/// A candidate invariant: parts of distinct predicates, ascending by predicate, with the
/// parameters numbered by their position in the first part (a canonical form, so that a
/// candidate found twice is examined once).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct Invariant {
    parts: Vec<Part>,
}

impl Invariant {
    fn new(mut parts: Vec<Part>) -> Invariant {
        parts.sort();
        // Renumber the parameters so that the first part's positions ascend.
        if let Some(first) = parts.first() {
            let mut perm: Vec<usize> = (0..first.order.len()).collect();
            perm.sort_by_key(|&i| first.order[i]);
            for part in &mut parts {
                part.order = perm.iter().map(|&i| part.order[i]).collect();
            }
        }
        Invariant { parts }
    }

    fn part(&self, pred: u32) -> Option<&Part> {
        self.parts.iter().find(|p| p.pred == pred)
    }

    /// The instance `f` belongs to, if its predicate is one of the parts.
    fn key(&self, atoms: &Atoms, f: FactId) -> Option<Vec<u32>> {
        let p = *atoms.pred.get(f as usize)?;
        let part = self.part(p)?;
        let args = atoms.args(f);
        Some(part.order.iter().map(|&i| args[i as usize]).collect())
    }
}

/// How a candidate fails on an operator.
enum Failure {
    /// The operator can add two atoms of one instance: no refinement helps.
    TooHeavy,
    /// The operator adds `atom`, in its `effect` (0 the unconditional one, `i + 1` the
    /// `i`-th conditional one), without deleting an atom of its instance that holds.
    Unbalanced { op: OpId, atom: FactId, effect: usize },
}

/// The invariants proven on `task`'s operators, from at most `max_candidates` candidates
/// and `max_work` work (see [`MAX_WORK`]).
fn synthesize(task: &Task, atoms: &Atoms, max_candidates: usize, max_work: u64) -> Vec<Invariant> {
    let mut queue: VecDeque<Invariant> = VecDeque::new();
    let mut seen: FxHashSet<Invariant> = FxHashSet::default();
    for (p, &n) in atoms.arity.iter().enumerate() {
        if atoms.adders[p].is_empty() {
            continue; // Never added: nothing to prove, nothing to group.
        }
        let counted = std::iter::once(NONE).chain(0..n);
        for c in counted {
            let order: Vec<u8> = (0..n).filter(|&i| i != c).collect();
            let inv = Invariant::new(vec![Part { pred: p as u32, counted: c, order }]);
            if seen.insert(inv.clone()) {
                queue.push_back(inv);
            }
        }
    }
    let mut proven = Vec::new();
    let mut work = 0u64;
    while let Some(inv) = queue.pop_front() {
        if work > max_work {
            break;
        }
        match check(task, atoms, &inv, &mut work) {
            Ok(()) => proven.push(inv),
            Err(Failure::TooHeavy) => {}
            Err(Failure::Unbalanced { op, atom, effect }) => {
                for refined in refinements(task, atoms, &inv, op, atom, effect) {
                    if seen.len() >= max_candidates {
                        break;
                    }
                    if seen.insert(refined.clone()) {
                        queue.push_back(refined);
                    }
                }
            }
        }
    }
    proven
}

/// Whether every operator that adds an atom of `inv` keeps each instance at most one.
fn check(task: &Task, atoms: &Atoms, inv: &Invariant, work: &mut u64) -> Result<(), Failure> {
    let mut ops: Vec<OpId> =
        inv.parts.iter().flat_map(|p| atoms.adders[p.pred as usize].iter().copied()).collect();
    if inv.parts.len() > 1 {
        ops.sort_unstable();
        ops.dedup();
    }
    for o in ops {
        let op = &task.ops[o as usize];
        *work += 1 + (op.add.len() + op.cond.iter().map(|c| c.add.len()).sum::<usize>()) as u64;
        check_operator(task, atoms, inv, o)?;
    }
    Ok(())
}

fn check_operator(task: &Task, atoms: &Atoms, inv: &Invariant, o: OpId) -> Result<(), Failure> {
    let op = &task.ops[o as usize];
    let added_anywhere =
        |f: FactId| op.add.contains(&f) || op.cond.iter().any(|c| c.add.contains(&f));
    // The effects as (condition facts, adds, deletes); the first is the unconditional one.
    let effects = std::iter::once((&[][..], &op.add, &op.del))
        .chain(op.cond.iter().map(|c| (c.cond_pos.as_slice(), &c.add, &c.del)));
    // Atoms of the invariant that may become true, with their instance.
    let mut raised: Vec<(Vec<u32>, FactId)> = Vec::new();
    for (e, (cond, adds, dels)) in effects.enumerate() {
        for &a in adds.iter() {
            if op.pre_pos.contains(&a) || cond.contains(&a) {
                continue; // True already: nothing rises.
            }
            let Some(key) = inv.key(atoms, a) else { continue };
            if raised.iter().any(|(k, f)| *k == key && *f != a) {
                return Err(Failure::TooHeavy);
            }
            // A delete that surely happens with this add, of an atom of the instance that
            // surely holds before (and is not added back).
            let deletes = |dels: &[FactId], holds: &dyn Fn(FactId) -> bool| {
                dels.iter().any(|&d| {
                    d != a
                        && holds(d)
                        && !added_anywhere(d)
                        && inv.key(atoms, d).is_some_and(|k| k == key)
                })
            };
            let balanced = deletes(&op.del, &|d| op.pre_pos.contains(&d))
                || (e > 0 && deletes(dels, &|d| op.pre_pos.contains(&d) || cond.contains(&d)));
            if !balanced {
                return Err(Failure::Unbalanced { op: o, atom: a, effect: e });
            }
            raised.push((key, a));
        }
    }
    Ok(())
}

/// Candidates that add to `inv` a part for a predicate that `op` deletes, so that the
/// deleted atom is in the instance of the unbalanced `atom`. Only the deletes that could
/// balance `atom` (see [`check_operator`]) are used: the unconditional ones and those of
/// `atom`'s own `effect`. A part from another conditional effect leaves `atom` unbalanced,
/// and ground operators repeat such deletes by the hundred (rubiks-cube).
fn refinements(
    task: &Task,
    atoms: &Atoms,
    inv: &Invariant,
    op: OpId,
    atom: FactId,
    effect: usize,
) -> Vec<Invariant> {
    let Some(key) = inv.key(atoms, atom) else { return Vec::new() };
    let op = &task.ops[op as usize];
    let own = effect.checked_sub(1).and_then(|i| op.cond.get(i)).map_or(&[][..], |c| &c.del[..]);
    let dels = op.del.iter().chain(own.iter());
    let mut out = Vec::new();
    for &d in dels {
        let Some(&p) = atoms.pred.get(d as usize) else { continue };
        if p == u32::MAX || inv.part(p).is_some() {
            continue;
        }
        let args = atoms.args(d);
        if args.len() < key.len() || args.len() > key.len() + 1 {
            continue;
        }
        // Each way to find the instance's objects among the deleted atom's arguments.
        let mut order: Vec<u8> = Vec::with_capacity(key.len());
        let mut used = vec![false; args.len()];
        assign(&key, args, &mut order, &mut used, &mut |order, used| {
            let counted = used.iter().position(|u| !u).map_or(NONE, |i| i as u8);
            let mut parts = inv.parts.clone();
            parts.push(Part { pred: p, counted, order: order.to_vec() });
            out.push(Invariant::new(parts));
        });
    }
    out
}

/// Calls `found` with each injective assignment of `key`'s positions to positions of `args`
/// holding the same object.
fn assign(
    key: &[u32],
    args: &[u32],
    order: &mut Vec<u8>,
    used: &mut Vec<bool>,
    found: &mut dyn FnMut(&[u8], &[bool]),
) {
    if order.len() == key.len() {
        found(order, used);
        return;
    }
    let want = key[order.len()];
    for (i, &a) in args.iter().enumerate() {
        if a == want && !used[i] {
            used[i] = true;
            order.push(i as u8);
            assign(key, args, order, used, found);
            order.pop();
            used[i] = false;
        }
    }
}

/// The instances of the proven invariants with at most one atom true initially and at
/// least two atoms, each once.
fn instantiate(task: &Task, atoms: &Atoms, invariants: &[Invariant]) -> Vec<Vec<FactId>> {
    let mut init = vec![false; task.n_facts()];
    for &f in &task.init {
        if let Some(x) = init.get_mut(f as usize) {
            *x = true;
        }
    }
    let mut seen: FxHashSet<Vec<FactId>> = FxHashSet::default();
    let mut out = Vec::new();
    for inv in invariants {
        let mut instances: FxHashMap<Vec<u32>, Vec<FactId>> = FxHashMap::default();
        for part in &inv.parts {
            for &f in &atoms.facts[part.pred as usize] {
                if let Some(key) = inv.key(atoms, f) {
                    instances.entry(key).or_default().push(f);
                }
            }
        }
        let mut found: Vec<Vec<FactId>> = instances
            .into_values()
            .filter(|g| g.len() >= 2 && g.iter().filter(|&&f| init[f as usize]).count() <= 1)
            .map(|mut g| {
                g.sort_unstable();
                g
            })
            .collect();
        found.sort_unstable();
        for g in found {
            if seen.insert(g.clone()) {
                out.push(g);
            }
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use super::*;

    fn task(domain: &str, problem: &str) -> Task {
        let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        crate::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap()
    }

    fn named(task: &Task, groups: &MutexGroups) -> Vec<String> {
        let mut out: Vec<String> = groups
            .groups
            .iter()
            .map(|g| {
                let mut names: Vec<&str> =
                    g.iter().map(|&f| task.facts[f as usize].as_str()).collect();
                names.sort_unstable();
                names.join(" ")
            })
            .collect();
        out.sort();
        out
    }

    const CARRY: &str = "(define (domain carry) (:requirements :strips :typing)
      (:types place ball)
      (:predicates (robot ?r - place) (at ?b - ball ?r - place) (free) (holding ?b - ball))
      (:action move :parameters (?from ?to - place) :precondition (robot ?from)
        :effect (and (robot ?to) (not (robot ?from))))
      (:action pick :parameters (?b - ball ?r - place)
        :precondition (and (at ?b ?r) (robot ?r) (free))
        :effect (and (holding ?b) (not (at ?b ?r)) (not (free))))
      (:action drop :parameters (?b - ball ?r - place) :precondition (and (holding ?b) (robot ?r))
        :effect (and (at ?b ?r) (free) (not (holding ?b)))))";

    #[test]
    fn the_robot_the_ball_and_the_gripper_each_are_in_one_place() {
        let t = task(
            CARRY,
            "(define (problem p) (:domain carry) (:objects a b - place ball1 ball2 - ball)
              (:init (robot a) (at ball1 a) (at ball2 b) (free)) (:goal (at ball1 b)))",
        );
        let m = MutexGroups::find(&t);
        assert_eq!(
            named(&t, &m),
            [
                // The gripper: free, or holding one ball (refined from (free) by pick).
                "(at ball1 a) (at ball1 b) (holding ball1)",
                "(at ball2 a) (at ball2 b) (holding ball2)",
                "(free) (holding ball1) (holding ball2)",
                "(robot a) (robot b)",
            ]
        );
        let f = |n: &str| t.facts.iter().position(|x| x == n).unwrap() as FactId;
        assert!(m.are_mutex(f("(robot a)"), f("(robot b)")));
        assert!(m.are_mutex(f("(free)"), f("(holding ball2)")));
        assert!(!m.are_mutex(f("(robot a)"), f("(free)")));
        assert!(!m.are_mutex(f("(robot a)"), f("(robot a)")));
        // The variables cover each fact once, the largest groups first.
        let vars = m.variables();
        let mut all: Vec<FactId> = vars.iter().flatten().copied().collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n);
        assert_eq!(vars[0].len(), 3);
    }

    #[test]
    fn an_operator_that_adds_without_deleting_breaks_the_invariant() {
        // `spawn` puts a second robot down: (robot ?r) is no invariant.
        let domain = CARRY.replace(
            "(:action move",
            "(:action spawn :parameters (?r - place) :precondition (free) :effect (robot ?r))
             (:action move",
        );
        let t = task(
            &domain,
            "(define (problem p) (:domain carry) (:objects a b - place ball1 - ball)
              (:init (robot a) (at ball1 a) (free)) (:goal (at ball1 b)))",
        );
        let m = MutexGroups::find(&t);
        assert!(named(&t, &m).iter().all(|g| !g.contains("(robot a)")), "{:?}", named(&t, &m));
    }

    #[test]
    fn two_facts_true_initially_are_no_group() {
        let t = task(
            CARRY,
            "(define (problem p) (:domain carry) (:objects a b - place ball1 - ball)
              (:init (robot a) (robot b) (at ball1 a) (free)) (:goal (at ball1 b)))",
        );
        let m = MutexGroups::find(&t);
        assert!(named(&t, &m).iter().all(|g| !g.contains("(robot a)")), "{:?}", named(&t, &m));
    }

    #[test]
    fn conditional_effects_balance_within_their_effect() {
        // Moving carries the box along: the box's place changes in a conditional effect.
        let domain = "(define (domain boxes) (:requirements :adl)
          (:predicates (robot ?r) (box ?r) (loaded))
          (:action move :parameters (?from ?to) :precondition (robot ?from)
            :effect (and (robot ?to) (not (robot ?from))
                         (when (and (loaded) (box ?from)) (and (box ?to) (not (box ?from)))))))";
        let t = task(
            domain,
            "(define (problem p) (:domain boxes) (:objects a b c)
              (:init (robot a) (box a) (loaded)) (:goal (box c)))",
        );
        let m = MutexGroups::find(&t);
        let groups = named(&t, &m);
        assert!(groups.contains(&"(box a) (box b) (box c)".to_string()), "{groups:?}");
        assert!(groups.contains(&"(robot a) (robot b) (robot c)".to_string()), "{groups:?}");
    }

    #[test]
    fn a_candidate_is_refined_by_the_deletes_of_the_unbalanced_atoms_own_effect() {
        // Picking up and putting down are conditional: (holding ?b) is balanced only by the
        // (not (free)) of its own effect in grab, and (free) only by the (not (holding ?b))
        // of its own in put, so each candidate is refined from a conditional effect's
        // deletes; grab's other effect's, (not (lamp)), balances nothing.
        let domain = "(define (domain grab) (:requirements :adl :typing)
          (:types place ball)
          (:predicates (robot ?r - place) (at ?b - ball ?r - place) (free) (holding ?b - ball)
                       (lamp))
          (:action move :parameters (?from ?to - place) :precondition (robot ?from)
            :effect (and (robot ?to) (not (robot ?from))))
          (:action grab :parameters (?b - ball ?r - place) :precondition (robot ?r)
            :effect (and (when (and (at ?b ?r) (free)) (and (holding ?b) (not (at ?b ?r)) (not (free))))
                         (when (lamp) (not (lamp)))))
          (:action put :parameters (?b - ball ?r - place) :precondition (robot ?r)
            :effect (when (holding ?b) (and (at ?b ?r) (free) (not (holding ?b))))))";
        let t = task(
            domain,
            "(define (problem p) (:domain grab) (:objects a b - place ball1 ball2 - ball)
              (:init (robot a) (at ball1 a) (at ball2 b) (free) (lamp))
              (:goal (and (at ball1 b) (at ball2 a))))",
        );
        let m = MutexGroups::find(&t);
        let groups = named(&t, &m);
        assert!(
            groups.contains(&"(free) (holding ball1) (holding ball2)".to_string()),
            "{groups:?}"
        );
        assert!(groups.iter().all(|g| !g.contains("(lamp)") || g == "(lamp)"), "{groups:?}");
    }
}
