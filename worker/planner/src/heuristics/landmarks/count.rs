//! The landmark-count heuristic (LAMA; Fast Downward's `landmark_sum` with unit costs):
//! the landmarks not yet *accepted* on the path to a state, plus the accepted ones that
//! must become true again (goals that are false, and greedy-necessary predecessors, now
//! false, of landmarks not yet accepted). A landmark is accepted when it holds and every
//! landmark ordered before it is accepted. Acceptance depends on the path, so the search
//! keeps it per state ([`LandmarkCount::initial`], [`LandmarkCount::progress`]).

use super::graph::LandmarkGraph;
use super::{reasonable, rhw};
use crate::heuristics::relaxed::{CostModel, RelaxedTask};
use crate::task::Task;

/// Relaxed-exploration steps landmark generation may take (about a second's work).
const MAX_GENERATION_WORK: u64 = 200_000_000;

/// The landmark graph of a task and what counting needs.
pub struct LandmarkCount {
    relaxed: RelaxedTask,
    graph: LandmarkGraph,
    words: usize,
    /// For each landmark, its greedy-necessary children.
    gn_children: Vec<Vec<u32>>,
}

impl LandmarkCount {
    /// Finds the landmarks of `task` and their orderings.
    pub fn new(task: &Task) -> LandmarkCount {
        let relaxed = RelaxedTask::new(task, CostModel::Unit);
        let mut found = rhw::landmarks(task, &relaxed, MAX_GENERATION_WORK);
        let achievers = std::mem::take(&mut found.achievers);
        let mut graph = found.into_graph();
        reasonable::add_reasonable_orders(task, &relaxed, &achievers, &mut graph);
        graph.break_cycles();
        let gn_children = graph
            .children
            .iter()
            .map(|cs| {
                cs.iter()
                    .filter(|c| c.1 == super::graph::Ordering::GreedyNecessary)
                    .map(|c| c.0)
                    .collect()
            })
            .collect();
        let words = graph.len().div_ceil(64).max(1);
        LandmarkCount { relaxed, graph, words, gn_children }
    }

    /// The landmark graph.
    pub fn graph(&self) -> &LandmarkGraph {
        &self.graph
    }

    /// Words of a state's acceptance bit set.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The landmarks accepted in the initial state `state`: those that hold and have no
    /// predecessor. `out` has [`LandmarkCount::words`] words.
    pub fn initial(&self, state: &[u64], out: &mut [u64]) {
        out.iter_mut().for_each(|w| *w = 0);
        for id in 0..self.graph.len() {
            if self.graph.parents[id].is_empty()
                && self.graph.holds(&self.relaxed, id as u32, state)
            {
                set(out, id);
            }
        }
    }

    /// The landmarks accepted in `state`, reached from a state whose accepted landmarks are
    /// `parent`: those, and the ones that hold in `state` whose predecessors are all
    /// accepted.
    pub fn progress(&self, parent: &[u64], state: &[u64], out: &mut [u64]) {
        out.copy_from_slice(parent);
        for id in 0..self.graph.len() {
            if !test(out, id)
                && self.graph.parents[id].iter().all(|&(p, _)| test(out, p as usize))
                && self.graph.holds(&self.relaxed, id as u32, state)
            {
                set(out, id);
            }
        }
    }

    /// The estimate for `state` with `accepted` landmarks.
    pub fn value(&self, accepted: &[u64], state: &[u64]) -> u64 {
        let mut h = 0u64;
        for id in 0..self.graph.len() {
            let future = !test(accepted, id)
                || (!self.graph.holds(&self.relaxed, id as u32, state)
                    && (self.graph.nodes[id].is_goal
                        || self.gn_children[id].iter().any(|&c| !test(accepted, c as usize))));
            h += u64::from(future);
        }
        h
    }
}

#[inline]
fn test(bits: &[u64], i: usize) -> bool {
    bits[i >> 6] >> (i & 63) & 1 == 1
}

#[inline]
fn set(bits: &mut [u64], i: usize) {
    bits[i >> 6] |= 1 << (i & 63);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::state::initial_state;

    /// One ball, two rooms: carry it from A to B.
    fn ball_task() -> Task {
        let domain = "(define (domain carry) (:requirements :strips)
          (:predicates (robot ?r) (at ?b ?r) (free) (holding ?b))
          (:action move :parameters (?from ?to) :precondition (robot ?from)
            :effect (and (robot ?to) (not (robot ?from))))
          (:action pick :parameters (?b ?r) :precondition (and (at ?b ?r) (robot ?r) (free))
            :effect (and (holding ?b) (not (at ?b ?r)) (not (free))))
          (:action drop :parameters (?b ?r) :precondition (and (holding ?b) (robot ?r))
            :effect (and (at ?b ?r) (free) (not (holding ?b)))))";
        let problem = "(define (problem p) (:domain carry) (:objects a b ball)
          (:init (robot a) (at ball a) (free)) (:goal (at ball b)))";
        let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        let p = a.problem.as_ref().unwrap_or_else(|| panic!("a problem"));
        crate::ground(&a.domain, p).unwrap_or_else(|e| panic!("{e:?}"))
    }

    fn name(task: &Task, lm: &super::super::graph::Landmark) -> String {
        let names: Vec<&str> = lm.props.iter().map(|&p| task.facts[p as usize].as_str()).collect();
        names.join(" | ")
    }

    #[test]
    fn the_landmarks_of_carrying_a_ball_and_their_orders() {
        let task = ball_task();
        let lc = LandmarkCount::new(&task);
        let g = lc.graph();
        let mut landmarks: Vec<String> = g.nodes.iter().map(|l| name(&task, l)).collect();
        landmarks.sort();
        let mut orders: Vec<String> = Vec::new();
        for (child, parents) in g.parents.iter().enumerate() {
            for &(parent, how) in parents {
                orders.push(format!(
                    "{} {how:?} {}",
                    name(&task, &g.nodes[parent as usize]),
                    name(&task, &g.nodes[child])
                ));
            }
        }
        orders.sort();
        assert_eq!(
            landmarks,
            ["(at ball a)", "(at ball b)", "(free)", "(holding ball)", "(robot a)", "(robot b)"]
        );
        assert_eq!(
            orders,
            [
                "(at ball a) GreedyNecessary (holding ball)",
                "(free) GreedyNecessary (holding ball)",
                "(holding ball) GreedyNecessary (at ball b)",
                "(robot a) GreedyNecessary (holding ball)",
                "(robot b) GreedyNecessary (at ball b)",
            ]
        );
        // Fast Downward also orders (holding ball) reasonably before (robot b): going to b
        // first means going back to a, which leaves b. It knows from the mutex of (robot a)
        // and (robot b); without mutex groups the interference is not seen here.
        // Initially: the three facts that hold are accepted (they have no parents); the
        // other three are still to come.
        let state = initial_state(&task);
        let mut accepted = vec![0; lc.words()];
        lc.initial(&state, &mut accepted);
        assert_eq!(lc.value(&accepted, &state), 3);
    }
}
