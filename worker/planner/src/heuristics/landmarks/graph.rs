//! The landmark graph: landmarks (a proposition, or a disjunction of a few) that every plan
//! makes true at some point, and orderings between them.

use crate::search::state::holds;

use super::super::relaxed::RelaxedTask;

/// A landmark's index in its graph.
pub type LandmarkId = u32;

/// How strongly one landmark is ordered before another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Ordering {
    /// Reasonable: achieving the later one first would only have it deleted again.
    Reasonable,
    /// Natural: the earlier one is true at some point before the later one first is.
    Natural,
    /// Greedy-necessary: the earlier one is true whenever the later one first becomes true.
    GreedyNecessary,
}

/// A landmark: one of `props` becomes true in every plan (one proposition, or a
/// disjunction).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Landmark {
    /// Relaxed propositions, ascending (more than one: disjunctive).
    pub props: Vec<u32>,
    /// Whether it is part of the goal.
    pub is_goal: bool,
}

/// Landmarks and their orderings.
#[derive(Clone, Debug, Default)]
pub struct LandmarkGraph {
    /// The landmarks.
    pub nodes: Vec<Landmark>,
    /// For each landmark, the landmarks ordered before it, with how.
    pub parents: Vec<Vec<(LandmarkId, Ordering)>>,
    /// For each landmark, the landmarks ordered after it, with how.
    pub children: Vec<Vec<(LandmarkId, Ordering)>>,
}

impl LandmarkGraph {
    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Adds a landmark and returns its id.
    pub(crate) fn add(&mut self, props: Vec<u32>, is_goal: bool) -> LandmarkId {
        self.nodes.push(Landmark { props, is_goal });
        self.parents.push(Vec::new());
        self.children.push(Vec::new());
        (self.nodes.len() - 1) as LandmarkId
    }

    /// Orders `from` before `to`; an ordering that exists already is kept at the stronger
    /// kind.
    pub(crate) fn order(&mut self, from: LandmarkId, to: LandmarkId, kind: Ordering) {
        if from == to {
            return;
        }
        if let Some(e) = self.children[from as usize].iter_mut().find(|e| e.0 == to) {
            if kind > e.1 {
                e.1 = kind;
                if let Some(p) = self.parents[to as usize].iter_mut().find(|p| p.0 == from) {
                    p.1 = kind;
                }
            }
            return;
        }
        self.children[from as usize].push((to, kind));
        self.parents[to as usize].push((from, kind));
    }

    fn remove_order(&mut self, from: LandmarkId, to: LandmarkId) {
        self.children[from as usize].retain(|e| e.0 != to);
        self.parents[to as usize].retain(|e| e.0 != from);
    }

    /// For each landmark, the landmarks at the other end of its `kind` orderings in `lists`
    /// (its [`LandmarkGraph::parents`] or [`LandmarkGraph::children`]).
    pub(crate) fn of_kind(lists: &[Vec<(LandmarkId, Ordering)>], kind: Ordering) -> Vec<Vec<u32>> {
        lists.iter().map(|l| l.iter().filter(|e| e.1 == kind).map(|e| e.0).collect()).collect()
    }

    /// Number of orderings.
    pub fn n_orderings(&self) -> usize {
        self.children.iter().map(Vec::len).sum()
    }

    /// Whether landmark `id` holds in `state` (a packed fact set; propositions beyond the
    /// facts are "fact is false" propositions).
    #[inline]
    pub fn holds(&self, relaxed: &RelaxedTask, id: LandmarkId, state: &[u64]) -> bool {
        self.nodes[id as usize].props.iter().any(|&p| prop_holds(relaxed, p, state))
    }

    /// Removes orderings until the graph has no cycle: on each cycle found, the weakest of
    /// its orderings (the last of equals), so that every landmark can be accepted.
    pub(crate) fn break_cycles(&mut self) {
        loop {
            let Some(cycle) = self.find_cycle() else { return };
            // cycle: landmark ids a0 -> a1 -> ... -> a0
            let mut weakest = (0usize, Ordering::GreedyNecessary);
            let mut first = true;
            for i in 0..cycle.len() {
                let (a, b) = (cycle[i], cycle[(i + 1) % cycle.len()]);
                let kind = self.children[a as usize]
                    .iter()
                    .find(|e| e.0 == b)
                    .map_or(Ordering::Reasonable, |e| e.1);
                if first || kind <= weakest.1 {
                    weakest = (i, kind);
                    first = false;
                }
            }
            let i = weakest.0;
            self.remove_order(cycle[i], cycle[(i + 1) % cycle.len()]);
        }
    }

    /// A cycle as the landmarks on it, in order, if there is one (deterministic: the first
    /// found by depth-first search from the lowest ids).
    fn find_cycle(&self) -> Option<Vec<LandmarkId>> {
        // 0 unvisited, 1 on the stack, 2 done.
        let n = self.nodes.len();
        let mut mark = vec![0u8; n];
        let mut path: Vec<LandmarkId> = Vec::new();
        let mut iters: Vec<usize> = Vec::new();
        for root in 0..n {
            if mark[root] != 0 {
                continue;
            }
            mark[root] = 1;
            path.push(root as LandmarkId);
            iters.push(0);
            while let Some(&node) = path.last() {
                let k = iters.last().copied().unwrap_or(0);
                let children = &self.children[node as usize];
                if k < children.len() {
                    if let Some(it) = iters.last_mut() {
                        *it += 1;
                    }
                    let c = children[k].0;
                    match mark[c as usize] {
                        0 => {
                            mark[c as usize] = 1;
                            path.push(c);
                            iters.push(0);
                        }
                        1 => {
                            let start = path.iter().position(|&x| x == c).unwrap_or(0);
                            return Some(path[start..].to_vec());
                        }
                        _ => {}
                    }
                } else {
                    mark[node as usize] = 2;
                    path.pop();
                    iters.pop();
                }
            }
        }
        None
    }
}

/// Whether relaxed proposition `p` holds in `state`.
#[inline]
pub fn prop_holds(relaxed: &RelaxedTask, p: u32, state: &[u64]) -> bool {
    if (p as usize) < relaxed.n_facts {
        holds(state, p)
    } else {
        // A "fact is false" proposition.
        let fact = relaxed.negated_facts[p as usize - relaxed.n_facts].0;
        !holds(state, fact)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycles_lose_their_weakest_ordering() {
        let mut g = LandmarkGraph::default();
        let a = g.add(vec![0], false);
        let b = g.add(vec![1], false);
        let c = g.add(vec![2], true);
        g.order(a, b, Ordering::GreedyNecessary);
        g.order(b, c, Ordering::GreedyNecessary);
        g.order(c, a, Ordering::Reasonable);
        g.order(a, c, Ordering::Reasonable);
        g.break_cycles();
        assert!(g.find_cycle().is_none());
        // The greedy-necessary chain survives; the reasonable c -> a does not.
        assert_eq!(g.children[a as usize].len(), 2);
        assert!(g.children[c as usize].is_empty());
        // A repeated ordering keeps the stronger kind.
        g.order(a, c, Ordering::GreedyNecessary);
        assert!(g.children[a as usize].contains(&(c, Ordering::GreedyNecessary)));
        assert!(g.parents[c as usize].contains(&(a, Ordering::GreedyNecessary)));
        assert_eq!(g.n_orderings(), 3);
    }
}
