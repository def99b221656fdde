//! Domain transition graphs of the variables that mutex groups give (Fast Downward's
//! `lm_rhw` lookahead): a variable's values are its group's facts and "none of those", and
//! an edge is a change of value some operator can make. When every way from the initial
//! value to a landmark's value, through values the relaxed task reaches before the
//! landmark, passes a value, that value is a landmark ordered naturally before it.

use crate::task::{FactId, Task};

/// Values a variable may have for its graph to be built (larger ones are left out: their
/// edges would be quadratic in the values).
const MAX_VALUES: usize = 1_000;

/// A variable: its values (the facts, then "none" at index `facts.len()`), the value it
/// has initially, and each value's successors.
struct Variable {
    facts: Vec<FactId>,
    init: u32,
    successors: Vec<Vec<u32>>,
}

/// The transition graphs.
pub(crate) struct Dtgs {
    /// For each fact, its variable and value, if it is in one.
    value_of: Vec<Option<(u32, u32)>>,
    vars: Vec<Variable>,
    // Search scratch.
    seen: Vec<bool>,
    stack: Vec<u32>,
}

impl Dtgs {
    /// The graphs of `variables` (disjoint sets of mutex facts) in `task`.
    pub(crate) fn new(task: &Task, variables: &[Vec<FactId>]) -> Dtgs {
        let mut value_of = vec![None; task.n_facts()];
        let mut vars: Vec<Variable> = Vec::new();
        for facts in variables.iter().filter(|f| f.len() <= MAX_VALUES) {
            let facts = facts.clone();
            let v = vars.len() as u32;
            for (i, &f) in facts.iter().enumerate() {
                value_of[f as usize] = Some((v, i as u32));
            }
            let n = facts.len();
            vars.push(Variable { facts, init: n as u32, successors: vec![Vec::new(); n + 1] });
        }
        for &f in &task.init {
            if let Some(Some((v, i))) = value_of.get(f as usize) {
                vars[*v as usize].init = *i;
            }
        }
        let value = |f: FactId| value_of.get(f as usize).copied().flatten();
        for op in &task.ops {
            // The value each variable must have for the operator to apply.
            let pre: Vec<(u32, u32)> = op.pre_pos.iter().filter_map(|&f| value(f)).collect();
            let pre_of = |v: u32| pre.iter().find(|p| p.0 == v).map(|p| p.1);
            let unconditional_add =
                |v: u32| op.add.iter().any(|&f| value(f).is_some_and(|x| x.0 == v));
            let effects = std::iter::once((&[][..], &op.add, &op.del))
                .chain(op.cond.iter().map(|c| (c.cond_pos.as_slice(), &c.add, &c.del)));
            for (cond, adds, dels) in effects {
                for &y in adds.iter() {
                    let Some((v, to)) = value(y) else { continue };
                    let in_cond = cond.iter().filter_map(|&f| value(f)).find(|x| x.0 == v);
                    let from = match (pre_of(v), in_cond) {
                        (Some(p), Some((_, c))) if p != c => continue, // Never fires.
                        (Some(p), _) => Some(p),
                        (None, Some((_, c))) => Some(c),
                        (None, None) => None,
                    };
                    let var = &mut vars[v as usize];
                    match from {
                        Some(x) => var.successors[x as usize].push(to),
                        None => var.successors.iter_mut().for_each(|s| s.push(to)),
                    }
                }
                for &d in dels.iter() {
                    let Some((v, at)) = value(d) else { continue };
                    // The variable leaves `d` for no value of its own, unless an add of it
                    // surely happens (then that add's edge is the change).
                    if unconditional_add(v) || pre_of(v).is_some_and(|p| p != at) {
                        continue;
                    }
                    let var = &mut vars[v as usize];
                    let none = var.facts.len() as u32;
                    var.successors[at as usize].push(none);
                }
            }
        }
        for var in &mut vars {
            for (i, s) in var.successors.iter_mut().enumerate() {
                s.sort_unstable();
                s.dedup();
                s.retain(|&x| x as usize != i);
            }
        }
        Dtgs { value_of, vars, seen: Vec::new(), stack: Vec::new() }
    }

    /// The facts every path of `p`'s variable from its initial value to `p` passes, through
    /// values that are `reached` (the relaxed task reaches before `p`; "none" counts as
    /// reached), the initial value included; empty if `p` is in no variable or holds
    /// initially. Adds the edges looked at to `work`.
    pub(crate) fn critical(&mut self, p: FactId, reached: &[bool], work: &mut u64) -> Vec<FactId> {
        let Some(Some((v, target))) = self.value_of.get(p as usize).copied() else {
            return Vec::new();
        };
        let Dtgs { vars, seen, stack, .. } = self;
        let var = &vars[v as usize];
        if var.init == target {
            return Vec::new();
        }
        let n = var.facts.len();
        let ok = |x: u32| x as usize == n || reached[var.facts[x as usize] as usize];
        let mut out = Vec::new();
        for w in 0..n as u32 {
            if w == target || !ok(w) {
                continue;
            }
            let critical = w == var.init || {
                // Is `target` reachable from the initial value without `w`?
                seen.clear();
                seen.resize(n + 1, false);
                stack.clear();
                seen[var.init as usize] = true;
                stack.push(var.init);
                let mut found = false;
                'search: while let Some(x) = stack.pop() {
                    for &y in &var.successors[x as usize] {
                        *work += 1;
                        if y == target {
                            found = true;
                            break 'search;
                        }
                        if y != w && ok(y) && !seen[y as usize] {
                            seen[y as usize] = true;
                            stack.push(y);
                        }
                    }
                }
                !found
            };
            if critical {
                out.push(var.facts[w as usize]);
            }
        }
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use super::*;
    use crate::mutex::MutexGroups;

    /// A robot on a line of rooms a - b - c (and, with `shortcut`, a door from a to c).
    fn line(shortcut: bool) -> Task {
        let door = if shortcut { "(door a c)" } else { "" };
        let domain = "(define (domain line) (:requirements :strips :typing) (:types room)
          (:predicates (robot ?r - room) (door ?from ?to - room))
          (:action move :parameters (?from ?to - room)
            :precondition (and (robot ?from) (door ?from ?to))
            :effect (and (robot ?to) (not (robot ?from)))))";
        let problem = format!(
            "(define (problem p) (:domain line) (:objects a b c - room)
              (:init (robot a) (door a b) (door b c) {door}) (:goal (robot c)))"
        );
        let a = pddl::analyze(pddl::Input { domain, problem: Some(&problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        crate::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap()
    }

    fn critical(task: &Task, goal: &str) -> Vec<String> {
        let f = |n: &str| task.facts.iter().position(|x| x == n).unwrap() as FactId;
        let mut dtgs = Dtgs::new(task, &MutexGroups::find(task).variables());
        // Everything but the goal is reached before it.
        let mut reached = vec![true; task.n_facts()];
        reached[f(goal) as usize] = false;
        let mut work = 0;
        let mut out: Vec<String> = dtgs
            .critical(f(goal), &reached, &mut work)
            .into_iter()
            .map(|x| task.facts[x as usize].clone())
            .collect();
        out.sort();
        out
    }

    #[test]
    fn the_rooms_on_the_only_way_are_landmarks() {
        assert_eq!(critical(&line(false), "(robot c)"), ["(robot a)", "(robot b)"]);
        // With a door from a to c, only the start is on every way.
        assert_eq!(critical(&line(true), "(robot c)"), ["(robot a)"]);
        // What holds initially has no predecessors to find.
        assert!(critical(&line(false), "(robot a)").is_empty());
    }
}
