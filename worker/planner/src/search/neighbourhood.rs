//! Plan-neighbourhood graph search (Nakhost and Müller, ICAPS 2010): the states a plan
//! passes through, and the states a few steps away from them, explored breadth-first from
//! all of the plan's states at once; then the cheapest path from the initial state to a goal
//! state within that graph. The plan itself is in the graph, so the result is never worse;
//! where the plan detours, a path through a neighbouring state shortcuts it. Repeated around
//! each new plan while it improves. The work is bounded by a count of generated states, so
//! the result is deterministic.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::state::{StateId, StateRegistry, initial_state, is_goal, successor, words_for};
use super::successors::SuccessorGenerator;
use super::{Budget, CHECK_EVERY, Control};
use crate::task::{OpId, Task};

/// The most rounds (graphs built around successive plans).
const MAX_ROUNDS: usize = 4;

/// The most memory one graph takes (states and edges), whatever the budget.
const MAX_GRAPH_BYTES: usize = 64 << 20;

/// How much a neighbourhood search may do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Effort {
    /// Successor states generated, in all rounds.
    pub generated: u64,
    /// Bytes one graph may take (states and edges).
    pub bytes: usize,
}

impl Effort {
    /// For a plan of `steps` steps, within the caller's memory budget: enough to look two or
    /// three steps around a long plan in a narrow task, bounded for wide ones (at most about
    /// half a second of work on the wide benchmark set).
    pub fn for_plan(steps: usize, budget: &Budget) -> Effort {
        let bytes = budget.max_memory_bytes.map_or(MAX_GRAPH_BYTES, |b| {
            usize::try_from(b).unwrap_or(usize::MAX).min(MAX_GRAPH_BYTES)
        });
        Effort { generated: (steps as u64 * 200).clamp(20_000, 400_000), bytes }
    }
}

/// What a plan costs, then how many real (not artificial) steps it has: the order plans
/// are compared in.
type Value = (u64, u64);

fn step_value(task: &Task, op: OpId) -> Value {
    let o = &task.ops[op as usize];
    (u64::from(o.cost), u64::from(!o.artificial))
}

fn plan_value(task: &Task, plan: &[OpId]) -> Value {
    plan.iter().fold((0, 0), |(c, n), &op| {
        let (dc, dn) = step_value(task, op);
        (c + dc, n + dn)
    })
}

/// Improves `plan` (valid for `task`) by plan-neighbourhood graph search within `effort`.
/// Returns a plan no worse in cost, then length; `plan` unchanged when it is not valid or
/// the control stops the search.
pub fn neighbourhood_search(
    task: &Task,
    plan: &[OpId],
    effort: Effort,
    control: &mut dyn Control,
) -> Vec<OpId> {
    let mut best = plan.to_vec();
    let mut best_value = plan_value(task, &best);
    let mut generated = 0u64;
    let mut generator = SuccessorGenerator::new(task);
    for _ in 0..MAX_ROUNDS {
        let left = Effort { generated: effort.generated.saturating_sub(generated), ..effort };
        if left.generated == 0 {
            break;
        }
        let Some(graph) = Graph::around(task, &best, &mut generator, left, control) else {
            break;
        };
        generated += graph.generated;
        match graph.cheapest_plan(task).map(|p| (plan_value(task, &p), p)) {
            Some((value, found)) if value < best_value => {
                best_value = value;
                best = found;
            }
            _ => break,
        }
    }
    best
}

/// A plan's neighbourhood: registered states and the edges out of the expanded ones.
struct Graph {
    states: StateRegistry,
    /// States are expanded in the order they were registered (breadth-first), so the
    /// expanded ones are ids `0..edges_of.len() - 1`, and state `k`'s edges are
    /// `edges[edges_of[k]..edges_of[k + 1]]`.
    edges_of: Vec<usize>,
    edges: Vec<(OpId, StateId)>,
    generated: u64,
}

impl Graph {
    /// Registers the states `plan` passes through (`None` if it is not applicable), then
    /// expands states breadth-first from all of them within `effort`.
    fn around(
        task: &Task,
        plan: &[OpId],
        generator: &mut SuccessorGenerator,
        effort: Effort,
        control: &mut dyn Control,
    ) -> Option<Graph> {
        let mut states = StateRegistry::new(words_for(task.n_facts()));
        let mut state = initial_state(task);
        let mut next = Vec::with_capacity(state.len());
        states.insert(&state);
        for &op in plan {
            let o = &task.ops[op as usize];
            if !super::state::applicable(o, &state) {
                return None;
            }
            successor(task, o, &state, &mut next);
            std::mem::swap(&mut state, &mut next);
            states.insert(&state);
        }
        if !is_goal(task, &state) {
            return None;
        }
        let mut graph = Graph { states, edges_of: vec![0], edges: Vec::new(), generated: 0 };
        let mut ops = Vec::new();
        // The queue is the registry itself: the plan's states, then each new successor.
        let mut at = 0;
        while at < graph.states.len()
            && graph.generated < effort.generated
            && graph.states.bytes() + graph.edges.capacity() * 8 < effort.bytes
        {
            if (at as u64).is_multiple_of(CHECK_EVERY) && control.check().is_some() {
                return None;
            }
            let id = at as StateId;
            at += 1;
            graph.states.state(id, &mut state);
            generator.applicable(task, &state, &mut ops);
            for &op in &ops {
                successor(task, &task.ops[op as usize], &state, &mut next);
                let (to, _) = graph.states.insert(&next);
                graph.edges.push((op, to));
            }
            graph.generated += ops.len() as u64;
            graph.edges_of.push(graph.edges.len());
        }
        Some(graph)
    }

    /// Dijkstra from the initial state (id 0) to the cheapest goal state in the graph.
    fn cheapest_plan(&self, task: &Task) -> Option<Vec<OpId>> {
        let n = self.states.len();
        let mut value: Vec<Option<Value>> = vec![None; n];
        let mut parent: Vec<(StateId, OpId)> = vec![(StateId::MAX, 0); n];
        let mut heap = BinaryHeap::new();
        value[0] = Some((0, 0));
        heap.push(Reverse(((0u64, 0u64), 0 as StateId)));
        let mut at = Vec::new();
        while let Some(Reverse((v, id))) = heap.pop() {
            if value[id as usize] != Some(v) {
                continue;
            }
            self.states.state(id, &mut at);
            if is_goal(task, &at) {
                let mut ops = Vec::new();
                let mut s = id;
                while s != 0 {
                    let (p, op) = parent[s as usize];
                    ops.push(op);
                    s = p;
                }
                ops.reverse();
                return Some(ops);
            }
            let k = id as usize;
            if k + 1 >= self.edges_of.len() {
                continue; // Not expanded: a leaf of the graph.
            }
            for &(op, to) in &self.edges[self.edges_of[k]..self.edges_of[k + 1]] {
                let (dc, dn) = step_value(task, op);
                let w = (v.0 + dc, v.1 + dn);
                if value[to as usize].is_none_or(|old| w < old) {
                    value[to as usize] = Some(w);
                    parent[to as usize] = (id, op);
                    heap.push(Reverse((w, to)));
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::Unlimited;
    use crate::search::improve::plan_cost;
    use crate::search::state::applicable;

    fn task(domain: &str, problem: &str) -> Task {
        let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        let problem = a.problem.as_ref().unwrap_or_else(|| panic!("a problem"));
        crate::ground(&a.domain, problem).unwrap_or_else(|e| panic!("{e:?}"))
    }

    /// Whether `plan` is applicable step by step and reaches the goal.
    fn valid(task: &Task, plan: &[OpId]) -> bool {
        let mut state = initial_state(task);
        let mut next = Vec::new();
        for &op in plan {
            let o = &task.ops[op as usize];
            if !applicable(o, &state) {
                return false;
            }
            successor(task, o, &state, &mut next);
            std::mem::swap(&mut state, &mut next);
        }
        is_goal(task, &state)
    }

    const LINE: &str = "(define (domain line) (:requirements :strips)
      (:predicates (at ?x) (next ?x ?y) (visited ?x))
      (:action move :parameters (?x ?y) :precondition (and (at ?x) (next ?x ?y))
        :effect (and (not (at ?x)) (at ?y) (visited ?y))))";

    /// Cells 0..=5 in a ring, each linked both ways; from 0, visit 5.
    fn ring_task() -> Task {
        let links: String = (0..6)
            .map(|i| format!("(next c{i} c{j}) (next c{j} c{i}) ", j = (i + 1) % 6))
            .collect();
        task(
            LINE,
            &format!(
                "(define (problem p) (:domain line) (:objects c0 c1 c2 c3 c4 c5)
                 (:init (at c0) {links}) (:goal (visited c5)))"
            ),
        )
    }

    const EFFORT: Effort = Effort { generated: 10_000, bytes: 1 << 20 };

    fn op(task: &Task, name: &str) -> OpId {
        (0..task.ops.len() as OpId)
            .find(|&o| task.op_name(o) == name)
            .unwrap_or_else(|| panic!("no operator {name}"))
    }

    /// The long way round: 0 → 1 → 2 → 3 → 4 → 5.
    fn long_way(t: &Task) -> Vec<OpId> {
        (0..5).map(|i| op(t, &format!("(move c{i} c{})", i + 1))).collect()
    }

    #[test]
    fn a_detour_is_shortcut_through_neighbouring_states() {
        let t = ring_task();
        let plan = long_way(&t);
        assert_eq!(
            crate::search::improve::eliminate_redundant(&t, &plan),
            plan,
            "no step can be dropped alone: action elimination keeps the long way"
        );
        let better = neighbourhood_search(&t, &plan, EFFORT, &mut Unlimited);
        let names: Vec<String> = better.iter().map(|&o| t.op_name(o)).collect();
        assert_eq!(names, ["(move c0 c5)"]);
        assert!(valid(&t, &better));
    }

    #[test]
    fn without_budget_or_with_an_invalid_plan_the_plan_is_kept() {
        let t = ring_task();
        let detour = long_way(&t);
        for effort in [Effort { generated: 0, ..EFFORT }, Effort { bytes: 0, ..EFFORT }] {
            assert_eq!(neighbourhood_search(&t, &detour, effort, &mut Unlimited), detour);
        }
        // Not applicable from the initial state: left alone.
        let invalid = vec![op(&t, "(move c2 c3)")];
        assert_eq!(neighbourhood_search(&t, &invalid, EFFORT, &mut Unlimited), invalid);
        // Not reaching the goal: left alone.
        let short = vec![op(&t, "(move c0 c1)")];
        assert_eq!(neighbourhood_search(&t, &short, EFFORT, &mut Unlimited), short);
        // The control stopping the search keeps the plan.
        let mut stop = || Some(crate::search::LimitKind::Cancelled);
        assert_eq!(neighbourhood_search(&t, &detour, EFFORT, &mut stop), detour);
        assert!(valid(&t, &detour) && plan_cost(&t, &detour) == 5);
    }
}
