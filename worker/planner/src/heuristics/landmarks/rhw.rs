//! Finding landmarks by back-chaining from the goal (Richter, Helmert and Westphal 2008;
//! Fast Downward's `lm_rhw`): a landmark's *first
//! achievers* are the operators that achieve it and could be applied before it first holds
//! (relaxed reachability with its achievers left out); the preconditions all of them share
//! are landmarks ordered greedy-necessarily before it, and so are the disjunctions of their
//! preconditions of one predicate, when every first achiever has one and there are at most
//! four. The values a landmark's variable must pass on the way to it ([`Dtgs::critical`])
//! are landmarks ordered naturally before it.

use std::collections::VecDeque;

use rustc_hash::FxHashMap;

use super::dtg::Dtgs;
use super::graph::{LandmarkGraph, LandmarkId, Ordering};
use crate::heuristics::relaxed::RelaxedTask;

use crate::search::state::initial_state;
use crate::task::{FactId, Task};

/// The most propositions in a disjunctive landmark.
const MAX_DISJUNCTION: usize = 4;

/// What back-chaining knows while it runs.
pub(crate) struct Rhw<'a> {
    relaxed: &'a RelaxedTask,
    /// For each proposition, the relaxed operators that achieve it.
    pub(crate) achievers: Vec<Vec<u32>>,
    /// Propositions true in the initial state.
    pub(crate) in_init: Vec<bool>,
    /// For each proposition, its predicate (negated ones get their own numbers).
    predicate: Vec<u32>,
    simple: FxHashMap<u32, LandmarkId>,
    disjunctive: FxHashMap<Vec<u32>, LandmarkId>,
    /// For each proposition, the disjunctive landmark it is part of.
    in_disjunction: FxHashMap<u32, LandmarkId>,
    graph: LandmarkGraph,
    // Exploration scratch.
    unsat: Vec<u32>,
    reached: Vec<bool>,
    stack: Vec<u32>,
}

/// Landmarks and their greedy-necessary orderings for `task`, with at most `max_work`
/// steps of relaxed exploration (a deterministic bound: landmarks left unexpanded when it
/// is spent are still counted, only not back-chained from).
pub(crate) fn landmarks<'a>(
    task: &Task,
    relaxed: &'a RelaxedTask,
    variables: &[Vec<FactId>],
    max_work: u64,
) -> Rhw<'a> {
    let mut rhw = Rhw::new(task, relaxed);
    let mut dtgs = Dtgs::new(task, variables);
    let mut queue: VecDeque<LandmarkId> = VecDeque::new();
    let mut goal = relaxed.goal.clone();
    goal.sort_unstable();
    goal.dedup();
    for &g in &goal {
        let (id, _) = rhw.simple_landmark(g, true);
        queue.push_back(id);
    }
    let mut work: u64 = 0;
    while let Some(id) = queue.pop_front() {
        if work > max_work {
            break;
        }
        let props = rhw.graph.nodes[id as usize].props.clone();
        if props.iter().any(|&p| rhw.in_init[p as usize]) {
            continue;
        }
        work += rhw.explore_without(&props);
        let first: Vec<u32> = props
            .iter()
            .flat_map(|&p| rhw.achievers[p as usize].iter().copied())
            .filter(|&o| relaxed.ops[o as usize].pre.iter().all(|&q| rhw.reached[q as usize]))
            .collect();
        let mut first = first;
        first.sort_unstable();
        first.dedup();
        if first.is_empty() {
            continue;
        }
        // Shared preconditions.
        let mut shared: Vec<u32> = relaxed.ops[first[0] as usize].pre.clone();
        shared.sort_unstable();
        shared.dedup();
        for &o in &first[1..] {
            let pre = &relaxed.ops[o as usize].pre;
            shared.retain(|p| pre.contains(p));
        }
        for &p in &shared {
            if props.contains(&p) {
                continue;
            }
            let (pid, new) = rhw.simple_landmark(p, false);
            rhw.graph.order(pid, id, Ordering::GreedyNecessary);
            if new {
                queue.push_back(pid);
            }
        }
        // The values its variable must pass.
        if let [p] = props[..]
            && (p as usize) < relaxed.n_facts
        {
            for w in dtgs.critical(p, &rhw.reached, &mut work) {
                let (wid, new) = rhw.simple_landmark(w, false);
                rhw.graph.order(wid, id, Ordering::Natural);
                if new {
                    queue.push_back(wid);
                }
            }
        }
        // Disjunctions of one predicate's preconditions.
        let mut by_pred: FxHashMap<u32, (usize, Vec<u32>)> = FxHashMap::default();
        for (k, &o) in first.iter().enumerate() {
            for &p in &relaxed.ops[o as usize].pre {
                if shared.contains(&p) {
                    continue;
                }
                let e = by_pred.entry(rhw.predicate[p as usize]).or_insert((0, Vec::new()));
                // Count each first achiever once per predicate.
                if e.0 == k {
                    e.0 = k + 1;
                }
                e.1.push(p);
            }
        }
        let mut candidates: Vec<Vec<u32>> = by_pred
            .into_values()
            .filter(|(n, _)| *n == first.len())
            .map(|(_, mut ps)| {
                ps.sort_unstable();
                ps.dedup();
                ps
            })
            .filter(|ps| ps.len() > 1 && ps.len() <= MAX_DISJUNCTION)
            .collect();
        candidates.sort_unstable();
        for ps in candidates {
            if let Some((did, new)) = rhw.disjunctive_landmark(ps) {
                rhw.graph.order(did, id, Ordering::GreedyNecessary);
                if new {
                    queue.push_back(did);
                }
            }
        }
    }
    rhw
}

impl<'a> Rhw<'a> {
    fn new(task: &Task, relaxed: &'a RelaxedTask) -> Rhw<'a> {
        let n = relaxed.n_props;
        let mut achievers = vec![Vec::new(); n];
        for (i, op) in relaxed.ops.iter().enumerate() {
            for &e in &op.eff {
                achievers[e as usize].push(i as u32);
            }
        }
        for a in &mut achievers {
            a.sort_unstable();
            a.dedup();
        }
        let mut in_init = vec![false; n];
        relaxed.for_each_true(&initial_state(task), |p| in_init[p as usize] = true);
        let mut names: FxHashMap<&str, u32> = FxHashMap::default();
        let mut predicate = Vec::with_capacity(n);
        for f in &task.facts {
            let name = f.trim_start_matches('(').split([' ', ')']).next().unwrap_or("");
            let next = names.len() as u32;
            predicate.push(*names.entry(name).or_insert(next));
        }
        let n_preds = names.len() as u32;
        for &(fact, _) in &relaxed.negated_facts {
            predicate.push(n_preds + predicate[fact as usize]);
        }
        Rhw {
            relaxed,
            achievers,
            in_init,
            predicate,
            simple: FxHashMap::default(),
            disjunctive: FxHashMap::default(),
            in_disjunction: FxHashMap::default(),
            graph: LandmarkGraph::default(),
            unsat: vec![0; relaxed.ops.len()],
            reached: vec![false; n],
            stack: Vec::new(),
        }
    }

    /// The graph found.
    pub(crate) fn into_graph(self) -> LandmarkGraph {
        self.graph
    }

    /// The landmark for proposition `p`, and whether it is new.
    fn simple_landmark(&mut self, p: u32, is_goal: bool) -> (LandmarkId, bool) {
        if let Some(&id) = self.simple.get(&p) {
            if is_goal {
                self.graph.nodes[id as usize].is_goal = true;
            }
            return (id, false);
        }
        let id = self.graph.add(vec![p], is_goal);
        self.simple.insert(p, id);
        (id, true)
    }

    /// The disjunctive landmark over `props`, and whether it is new; `None` when one of them
    /// is a landmark of its own, holds initially, or is part of another disjunction.
    fn disjunctive_landmark(&mut self, props: Vec<u32>) -> Option<(LandmarkId, bool)> {
        if let Some(&id) = self.disjunctive.get(&props) {
            return Some((id, false));
        }
        if props.iter().any(|p| {
            self.simple.contains_key(p)
                || self.in_init[*p as usize]
                || self.in_disjunction.contains_key(p)
        }) {
            return None;
        }
        let id = self.graph.add(props.clone(), false);
        for &p in &props {
            self.in_disjunction.insert(p, id);
        }
        self.disjunctive.insert(props, id);
        Some((id, true))
    }

    /// Relaxed reachability from the initial state with the achievers of `props` left out
    /// (and `props` never reached); fills `reached`. Returns the work done.
    fn explore_without(&mut self, props: &[u32]) -> u64 {
        let r = self.relaxed;
        let mut work = 0u64;
        for (i, op) in r.ops.iter().enumerate() {
            self.unsat[i] = op.pre.len() as u32;
        }
        for &p in props {
            for &o in &self.achievers[p as usize] {
                // Never enabled.
                self.unsat[o as usize] = u32::MAX;
            }
        }
        self.reached.iter_mut().for_each(|x| *x = false);
        self.stack.clear();
        for p in 0..r.n_props {
            if self.in_init[p] && !props.contains(&(p as u32)) {
                self.reached[p] = true;
                self.stack.push(p as u32);
            }
        }
        let fire = |o: u32, reached: &mut Vec<bool>, stack: &mut Vec<u32>| {
            for &e in &r.ops[o as usize].eff {
                if !reached[e as usize] && !props.contains(&e) {
                    reached[e as usize] = true;
                    stack.push(e);
                }
            }
        };
        for &o in &r.no_pre {
            if self.unsat[o as usize] == 0 {
                fire(o, &mut self.reached, &mut self.stack);
            }
        }
        while let Some(p) = self.stack.pop() {
            for &o in &r.needed_by[p as usize] {
                work += 1;
                let u = &mut self.unsat[o as usize];
                if *u == u32::MAX {
                    continue;
                }
                *u -= 1;
                if *u == 0 {
                    fire(o, &mut self.reached, &mut self.stack);
                }
            }
        }
        work + r.ops.len() as u64
    }
}
