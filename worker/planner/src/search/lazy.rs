//! Lazy best-first search with FF and preferred operators, as Fast Downward's `lazy_greedy`
//! and `lazy_wastar` with `preferred=[ff], boost=1000`: successors enter the open lists with
//! their parent's estimate and are evaluated only when taken out; a regular and a
//! preferred-only list alternate, and the preferred list gets 1000 extra turns whenever the
//! best estimate improves. With the landmark count beside FF (lama-first), each has its
//! regular and preferred-only list, four in all, and either's progress boosts both
//! preferred lists. An operator is preferred when either heuristic prefers it (FF: on its
//! relaxed plan; the landmark count: it achieves a future landmark), as in LAMA as
//! published (Richter and Westphal 2010). That is where we part from Fast Downward's
//! lama-first, whose landmark count has `pref=false` so that only FF's are preferred:
//! with the landmark count's too, parking and ricochet-robots are solved and thoughtful
//! p13 is not (see issue 14's notes). Greedy (key h) or weighted A* (key g + w·h,
//! reopening states reached more cheaply), with an optional cost bound.

use super::open_list::Alternation;
use super::state::{StateRegistry, initial_state, is_goal, successor, words_for};
use super::successors::SuccessorGenerator;
use super::{
    Budget, CHECK_EVERY, Control, LimitKind, Outcome, SearchResult, SearchStats, Unsolvable,
    extract_plan,
};
use crate::heuristics::Heuristic;
use crate::heuristics::ff::FfHeuristic;
use crate::heuristics::landmarks::LandmarkCount;
use crate::heuristics::relaxed::CostModel;
use crate::task::{OpId, Task};

const BOOST: i64 = 1000;
/// Open lists: FF's regular and preferred-only ones, then the landmark count's.
const FF_REGULAR: usize = 0;
const FF_PREFERRED: usize = 1;
const LM_REGULAR: usize = 2;
const LM_PREFERRED: usize = 3;

/// How a lazy search orders and bounds its open list.
#[derive(Clone, Copy, Debug)]
pub struct LazyConfig {
    /// `None`: greedy (key h); `Some(w)`: weighted A* (key g + w·h) with reopening.
    pub weight: Option<u64>,
    /// Only paths cheaper than this are followed.
    pub bound: Option<u64>,
    /// The most heuristic evaluations (a deterministic effort limit).
    pub max_evaluations: Option<u64>,
}

/// Lazy greedy best-first search on `task` as lama-first: FF and the landmark count
/// (unit costs), alternating, with both heuristics' preferred operators (lama-first: FF's
/// alone), and states stored packed by the mutex groups' variables.
pub fn lazy_greedy(task: &Task, budget: Budget, control: &mut dyn Control) -> SearchResult {
    let mut ff = FfHeuristic::new(task, CostModel::Unit);
    let lm = LandmarkCount::new(task);
    let config = LazyConfig { weight: None, bound: None, max_evaluations: None };
    lazy_search(task, &mut ff, Some(&lm), config, budget, control)
}

/// The landmark count's per-state part: landmark status (past and future) and estimates.
struct LandmarkState<'a> {
    lm: &'a LandmarkCount,
    /// The landmark status of every registered state, `lm.words()` words each.
    status: Vec<u64>,
    h: Vec<u64>,
    scratch: Vec<u64>,
}

impl LandmarkState<'_> {
    fn of(&self, id: u32) -> &[u64] {
        let w = self.lm.words();
        &self.status[id as usize * w..(id as usize + 1) * w]
    }

    /// Registers state `id` (the next id) reached from `parent` (in `parent_state`), or
    /// initial.
    fn register(&mut self, parent: Option<(u32, &[u64])>, state: &[u64]) -> u64 {
        let w = self.lm.words();
        self.scratch.resize(w, 0);
        let mut scratch = std::mem::take(&mut self.scratch);
        match parent {
            Some((p, parent_state)) => {
                self.lm.progress(self.of(p), parent_state, state, &mut scratch)
            }
            None => self.lm.initial(state, &mut scratch),
        }
        let h = self.lm.value(&scratch);
        self.status.extend_from_slice(&scratch);
        self.scratch = scratch;
        self.h.push(h);
        h
    }
}

/// Runs a lazy best-first search with `h` (FF-like, with preferred operators) and, when
/// given, the landmark count alternating with it.
pub fn lazy_search(
    task: &Task,
    h: &mut dyn Heuristic,
    landmarks: Option<&LandmarkCount>,
    config: LazyConfig,
    budget: Budget,
    control: &mut dyn Control,
) -> SearchResult {
    let mut stats = SearchStats::default();
    if let Some(lm) = landmarks {
        stats.landmarks = lm.graph().len() as u64;
        stats.landmark_orderings = lm.graph().n_orderings() as u64;
    }
    let mut succ_gen = SuccessorGenerator::new(task);
    let mut registry = match landmarks {
        Some(lm) => StateRegistry::packed(task.n_facts(), lm.variables()),
        None => StateRegistry::new(words_for(task.n_facts())),
    };
    // The last state taken from the registry (successors of one parent come in a row).
    let mut parent_state: Vec<u64> = Vec::new();
    let mut parent_id = u32::MAX;
    let mut parents: Vec<(u32, OpId)> = Vec::new();
    let mut g: Vec<u64> = Vec::new();
    let mut hval: Vec<u64> = Vec::new();
    let mut lms = landmarks.map(|lm| LandmarkState {
        lm,
        status: Vec::new(),
        h: Vec::new(),
        scratch: Vec::new(),
    });
    let init = initial_state(task);
    let (init_id, _) = registry.insert(&init);
    parents.push((u32::MAX, 0));
    g.push(0);
    stats.evaluated += 1;
    let Some(h0) = h.evaluate(&init) else {
        return SearchResult { outcome: Outcome::Unsolvable(unreachable_goal(task)), stats };
    };
    hval.push(h0);
    stats.initial_h = Some(h0);
    let mut best_lm = lms.as_mut().map_or(0, |l| l.register(None, &init));
    let bound = config.bound.unwrap_or(u64::MAX);
    let mut best_h = h0;
    let n_queues = if lms.is_some() { 4 } else { 2 };
    let mut open: Alternation<(u32, OpId)> = Alternation::new(n_queues);
    let mut applicable: Vec<OpId> = Vec::new();
    let mut next = Vec::new();
    let mut state = init.clone();
    let mut preferred: Vec<OpId> = h.preferred().to_vec();
    let mut expand_id = init_id;
    let key_of = |gs: u64, cost: u64, hs: u64| -> usize {
        let key = match config.weight {
            None => hs,
            Some(w) => gs + cost + w.saturating_mul(hs),
        };
        usize::try_from(key).unwrap_or(usize::MAX / 2)
    };
    loop {
        // Expand `expand_id` (in `state`, with estimates and preferred operators).
        stats.expanded += 1;
        succ_gen.applicable(task, &state, &mut applicable);
        if let Some(l) = lms.as_mut() {
            // The landmark count's preferred operators join FF's (lama-first has FF's
            // alone; see the module's comment).
            let w = l.lm.words();
            let at = expand_id as usize * w;
            let status = &l.status[at..at + w];
            let ff_only = preferred.len();
            l.lm.preferred(task, &state, status, &applicable, &mut preferred);
            if preferred.len() > ff_only {
                preferred.sort_unstable();
                preferred.dedup();
            }
        }
        let gs = g[expand_id as usize];
        let hs = hval[expand_id as usize];
        let hl = lms.as_ref().map_or(0, |l| l.h[expand_id as usize]);
        for &op in applicable.iter() {
            let cost = u64::from(task.ops[op as usize].cost);
            if gs + cost >= bound {
                continue;
            }
            stats.generated += 1;
            let is_preferred = preferred.binary_search(&op).is_ok();
            let key = key_of(gs, cost, hs);
            open.push(FF_REGULAR, key, (expand_id, op));
            if is_preferred {
                open.push(FF_PREFERRED, key, (expand_id, op));
            }
            if lms.is_some() {
                let key = key_of(gs, cost, hl);
                open.push(LM_REGULAR, key, (expand_id, op));
                if is_preferred {
                    open.push(LM_PREFERRED, key, (expand_id, op));
                }
            }
        }
        // Take the next successor that is new (or reached more cheaply, for weighted A*).
        loop {
            let over = config.max_evaluations.is_some_and(|m| stats.evaluated >= m)
                || budget.max_expansions.is_some_and(|m| stats.expanded >= m);
            if over || stats.evaluated % CHECK_EVERY == 1 {
                let limit = if over {
                    Some(LimitKind::Nodes)
                } else {
                    // Per state: parent and g (16 bytes), FF's estimate (8), and with
                    // landmarks their status bits and estimate.
                    let lm_bytes = lms.as_ref().map_or(0, |l| (l.lm.words() as u64 + 1) * 8);
                    let per_state = 24 + lm_bytes;
                    check_limits(&budget, control, &stats, &registry, &open, per_state)
                };
                if let Some(limit) = limit {
                    stats.registered = registry.len() as u64;
                    return SearchResult { outcome: Outcome::Limit(limit), stats };
                }
            }
            let Some((_, (parent, op))) = open.pop() else {
                stats.registered = registry.len() as u64;
                return SearchResult { outcome: Outcome::Unsolvable(Unsolvable::Exhausted), stats };
            };
            let new_g = g[parent as usize] + u64::from(task.ops[op as usize].cost);
            if new_g >= bound {
                continue;
            }
            if parent != parent_id {
                registry.state(parent, &mut parent_state);
                parent_id = parent;
            }
            successor(task, &task.ops[op as usize], &parent_state, &mut next);
            let (id, new) = registry.insert(&next);
            if !new {
                let reopen = config.weight.is_some()
                    && new_g < g[id as usize]
                    && hval[id as usize] != u64::MAX;
                if !reopen {
                    continue;
                }
                stats.reopened += 1;
                g[id as usize] = new_g;
                parents[id as usize] = (parent, op);
                stats.evaluated += 1;
                h.evaluate(&next);
                preferred.clear();
                preferred.extend_from_slice(h.preferred());
                std::mem::swap(&mut state, &mut next);
                expand_id = id;
                break;
            }
            parents.push((parent, op));
            g.push(new_g);
            let hl = lms.as_mut().map_or(0, |l| l.register(Some((parent, &parent_state)), &next));
            if is_goal(task, &next) {
                hval.push(0);
                stats.registered = registry.len() as u64;
                let ops = extract_plan(&parents, id);
                return SearchResult { outcome: Outcome::Plan { ops, cost: new_g }, stats };
            }
            stats.evaluated += 1;
            let Some(hv) = h.evaluate(&next) else {
                hval.push(u64::MAX);
                stats.dead_ends += 1;
                continue;
            };
            hval.push(hv);
            let mut progress = false;
            if hv < best_h {
                best_h = hv;
                progress = true;
            }
            if lms.is_some() && hl < best_lm {
                best_lm = hl;
                progress = true;
            }
            if progress {
                open.boost(FF_PREFERRED, BOOST);
                if lms.is_some() {
                    open.boost(LM_PREFERRED, BOOST);
                }
            }
            preferred.clear();
            preferred.extend_from_slice(h.preferred());
            std::mem::swap(&mut state, &mut next);
            expand_id = id;
            break;
        }
    }
}

pub(crate) fn check_limits<T>(
    budget: &Budget,
    control: &mut dyn Control,
    stats: &SearchStats,
    registry: &StateRegistry,
    open: &Alternation<T>,
    bytes_per_state: u64,
) -> Option<LimitKind> {
    if let Some(limit) = control.check() {
        return Some(limit);
    }
    if budget.max_expansions.is_some_and(|m| stats.expanded >= m) {
        return Some(LimitKind::Nodes);
    }
    let bytes =
        registry.bytes() as u64 + registry.len() as u64 * bytes_per_state + open.len() as u64 * 8;
    if budget.max_memory_bytes.is_some_and(|m| bytes >= m) {
        return Some(LimitKind::Memory);
    }
    None
}

/// The goal facts that are relaxed-unreachable from the initial state.
pub(crate) fn unreachable_goal(task: &Task) -> Unsolvable {
    let facts = crate::heuristics::relaxed::unreachable_goal_facts(task);
    Unsolvable::RelaxedUnreachable { facts }
}
