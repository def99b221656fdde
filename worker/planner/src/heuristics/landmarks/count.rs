//! The landmark-count heuristic (LAMA; Fast Downward's `landmark_sum` with unit costs and
//! its landmark progression, Büchner et al. 2023): the *future* landmarks of a state, those
//! that must still become true on the way from it. A landmark is *past* once it has held on
//! the path to a state. It is future when it is not past; when it was future before the
//! last step and that step did not make it true; when it is a goal that is false; when it
//! is false and ordered greedy-necessarily before a landmark that is not past; and when a
//! landmark ordered reasonably before it is not past. Both depend on the path, so the
//! search keeps them per state ([`LandmarkCount::initial`], [`LandmarkCount::progress`]).

use super::graph::{LandmarkGraph, Ordering};
use super::{reasonable, rhw};
use crate::heuristics::relaxed::{CostModel, RelaxedTask};
use crate::mutex::MutexGroups;
use crate::search::state::holds;
use crate::task::{FactId, OpId, Task};

/// Relaxed-exploration steps landmark generation may take (about a second's work).
const MAX_GENERATION_WORK: u64 = 200_000_000;

/// The landmark graph of a task and what counting needs.
pub struct LandmarkCount {
    relaxed: RelaxedTask,
    graph: LandmarkGraph,
    words: usize,
    /// For each landmark, its greedy-necessary children.
    gn_children: Vec<Vec<u32>>,
    /// For each landmark, the landmarks ordered reasonably before it.
    reasonable_parents: Vec<Vec<u32>>,
    /// For each relaxed proposition (a fact, or a fact's "is false"), the landmarks it is
    /// part of: what an operator achieves when it adds (deletes) the fact.
    of_prop: Vec<Vec<u32>>,
    /// The variables the mutex groups give (what the landmarks' transition graphs and the
    /// search's packed states use).
    variables: Vec<Vec<FactId>>,
}

impl LandmarkCount {
    /// Finds the landmarks of `task` and their orderings.
    pub fn new(task: &Task) -> LandmarkCount {
        let relaxed = RelaxedTask::new(task, CostModel::Unit);
        let mutexes = MutexGroups::find(task);
        let variables = mutexes.variables();
        let mut found = rhw::landmarks(task, &relaxed, &variables, MAX_GENERATION_WORK);
        let achievers = std::mem::take(&mut found.achievers);
        let mut graph = found.into_graph();
        reasonable::add_reasonable_orders(task, &relaxed, &achievers, &mutexes, &mut graph);
        graph.break_cycles();
        let gn_children = LandmarkGraph::of_kind(&graph.children, Ordering::GreedyNecessary);
        let reasonable_parents = LandmarkGraph::of_kind(&graph.parents, Ordering::Reasonable);
        let words = graph.len().div_ceil(64).max(1);
        let mut of_prop = vec![Vec::new(); relaxed.n_props];
        for (id, l) in graph.nodes.iter().enumerate() {
            for &p in &l.props {
                of_prop[p as usize].push(id as u32);
            }
        }
        LandmarkCount { relaxed, graph, words, gn_children, reasonable_parents, of_prop, variables }
    }

    /// The variables of the mutex groups the landmarks were found with.
    pub fn variables(&self) -> &[Vec<FactId>] {
        &self.variables
    }

    /// The landmark graph.
    pub fn graph(&self) -> &LandmarkGraph {
        &self.graph
    }

    /// Words of a state's landmark status: its past landmarks, then its future ones.
    pub fn words(&self) -> usize {
        2 * self.words
    }

    /// The status of the initial state `state` into `out` ([`LandmarkCount::words`]
    /// words): what holds is past, and future too if a landmark ordered before it does not
    /// hold; what does not hold is future.
    pub fn initial(&self, state: &[u64], out: &mut [u64]) {
        out.iter_mut().for_each(|w| *w = 0);
        let (past, future) = out.split_at_mut(self.words);
        for id in 0..self.graph.len() {
            if self.holds(id, state) {
                set(past, id);
                if self.graph.parents[id].iter().any(|&(p, _)| !self.holds(p as usize, state)) {
                    set(future, id);
                }
            } else {
                set(future, id);
            }
        }
    }

    /// The status of `state` into `out`, reached in one step from `parent_state` with
    /// status `parent`.
    pub fn progress(&self, parent: &[u64], parent_state: &[u64], state: &[u64], out: &mut [u64]) {
        let w = self.words;
        let (parent_past, parent_future) = parent.split_at(w);
        let (past, future) = out.split_at_mut(w);
        past.copy_from_slice(parent_past);
        future.iter_mut().for_each(|x| *x = 0);
        for id in 0..self.graph.len() {
            let now = self.holds(id, state);
            if now {
                set(past, id);
            }
            // Still to come unless this step made it true.
            if test(parent_future, id) && (!now || self.holds(id, parent_state)) {
                set(future, id);
            }
        }
        for id in 0..self.graph.len() {
            if test(future, id) {
                continue;
            }
            let needed = (self.graph.nodes[id].is_goal && !self.holds(id, state))
                || (!self.gn_children[id].is_empty()
                    && self.gn_children[id].iter().any(|&c| !test(past, c as usize))
                    && !self.holds(id, state))
                || self.reasonable_parents[id].iter().any(|&p| !test(past, p as usize));
            if needed {
                set(future, id);
            }
        }
    }

    /// The estimate for a state with landmark status `status`: its future landmarks.
    pub fn value(&self, status: &[u64]) -> u64 {
        status[self.words..].iter().map(|w| u64::from(w.count_ones())).sum()
    }

    #[inline]
    fn holds(&self, id: usize, state: &[u64]) -> bool {
        self.graph.holds(&self.relaxed, id as u32, state)
    }

    /// Appends to `out` the operators among `applicable` (in `state`, with landmark status
    /// `status`) that achieve a future landmark, as LAMA's landmark heuristic prefers
    /// them: an effect that fires adds a fact of one (or deletes a fact whose being false
    /// is one).
    pub fn preferred(
        &self,
        task: &Task,
        state: &[u64],
        status: &[u64],
        applicable: &[OpId],
        out: &mut Vec<OpId>,
    ) {
        let future = &status[self.words..];
        let achieves = |f: FactId, negated: bool| {
            let p = if negated { self.relaxed.neg_prop[f as usize] } else { Some(f) };
            p.is_some_and(|p| self.of_prop[p as usize].iter().any(|&l| test(future, l as usize)))
        };
        for &o in applicable {
            let op = &task.ops[o as usize];
            let fires = |c: &crate::task::CondEffect| {
                c.cond_pos.iter().all(|&f| holds(state, f))
                    && c.cond_neg.iter().all(|&f| !holds(state, f))
            };
            // As Fast Downward's `operator_is_preferred`, an effect counts whether or not
            // its fact already holds (a true landmark is future while it must be made true
            // again), unless the precondition implies it, which its translator drops.
            let hit = op.add.iter().any(|&f| !op.pre_pos.contains(&f) && achieves(f, false))
                || op.del.iter().any(|&f| !op.pre_neg.contains(&f) && achieves(f, true))
                || op.cond.iter().any(|c| {
                    fires(c)
                        && (c.add.iter().any(|&f| {
                            !op.pre_pos.contains(&f)
                                && !c.cond_pos.contains(&f)
                                && achieves(f, false)
                        }) || c.del.iter().any(|&f| {
                            !op.pre_neg.contains(&f)
                                && !c.cond_neg.contains(&f)
                                && achieves(f, true)
                        }))
                });
            if hit {
                out.push(o);
            }
        }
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
                // The ball's and the robot's variables pass their initial values.
                "(at ball a) Natural (at ball b)",
                "(free) GreedyNecessary (holding ball)",
                "(holding ball) GreedyNecessary (at ball b)",
                // Going to b first means going back to a (mutex with (robot b)) for the
                // ball, as Fast Downward orders it too.
                "(holding ball) Reasonable (robot b)",
                "(robot a) GreedyNecessary (holding ball)",
                "(robot a) Natural (robot b)",
                "(robot b) GreedyNecessary (at ball b)",
            ]
        );
        // Initially: the three facts that hold are past (and not future: nothing is ordered
        // before them); the
        // other three are still to come.
        let state = initial_state(&task);
        let mut accepted = vec![0; lc.words()];
        lc.initial(&state, &mut accepted);
        assert_eq!(lc.value(&accepted), 3);
    }

    #[test]
    fn the_count_prefers_operators_that_achieve_a_future_landmark() {
        let task = ball_task();
        let lc = LandmarkCount::new(&task);
        let state = initial_state(&task);
        let mut accepted = vec![0; lc.words()];
        lc.initial(&state, &mut accepted);
        let applicable: Vec<OpId> = (0..task.ops.len() as OpId)
            .filter(|&o| crate::search::state::applicable(&task.ops[o as usize], &state))
            .collect();
        let mut preferred = Vec::new();
        lc.preferred(&task, &state, &accepted, &applicable, &mut preferred);
        let names: Vec<String> = preferred.iter().map(|&o| task.op_name(o)).collect();
        // Going to b achieves (robot b), picking the ball up (holding ball); going
        // elsewhere achieves no landmark.
        assert_eq!(names, ["(move a b)", "(pick ball a)"]);
    }
}
