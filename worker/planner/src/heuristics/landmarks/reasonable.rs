//! Reasonable orderings (Hoffmann, Porteous and Sebastia 2004; Fast Downward's
//! `lm_reasonable_orders_hps`): `a` is ordered reasonably before `b` when achieving `a`
//! interferes with `b` (would delete it) and `b` must hold at the end (a goal) or when a
//! landmark first achieved after both needs `b`. Interference is known here from what every
//! achiever of `a` deletes, or every achiever of a landmark `a` needs greedily; without
//! mutex groups, those are the interferences found.

use rustc_hash::FxHashSet;

use super::graph::{LandmarkGraph, Ordering};
use crate::heuristics::relaxed::RelaxedTask;
use crate::task::Task;

/// Adds the reasonable orderings between the graph's single-proposition landmarks.
pub(crate) fn add_reasonable_orders(
    task: &Task,
    relaxed: &RelaxedTask,
    achievers: &[Vec<u32>],
    graph: &mut LandmarkGraph,
) {
    let n = graph.len();
    let simple: Vec<Option<u32>> =
        graph.nodes.iter().map(|l| (l.props.len() == 1).then(|| l.props[0])).collect();
    // For each single-proposition landmark, the propositions every achiever deletes.
    let deleted: Vec<FxHashSet<u32>> = simple
        .iter()
        .map(|s| s.map_or_else(FxHashSet::default, |p| deleted_by_all(task, relaxed, achievers, p)))
        .collect();
    // For each proposition, the landmarks whose achievers all delete it.
    let mut deleters: rustc_hash::FxHashMap<u32, Vec<u32>> = rustc_hash::FxHashMap::default();
    for (a, d) in deleted.iter().enumerate() {
        for &p in d {
            deleters.entry(p).or_default().push(a as u32);
        }
    }
    // a interferes with b: achieving a makes b false, directly or through a landmark that
    // must hold when a is first achieved.
    let interferes = |a: usize, b: usize, graph: &LandmarkGraph| -> bool {
        let Some(pb) = simple[b] else { return false };
        if a == b || simple[a].is_none() {
            return false;
        }
        deleted[a].contains(&pb)
            || graph.parents[a].iter().any(|&(x, kind)| {
                kind == Ordering::GreedyNecessary
                    && x as usize != b
                    && deleted[x as usize].contains(&pb)
            })
    };
    let mut orders: Vec<(u32, u32)> = Vec::new();
    for b in 0..n {
        if simple[b].is_none() {
            continue;
        }
        if graph.nodes[b].is_goal {
            // The landmarks that interfere with b: those whose achievers all delete it, and
            // those with such a greedy-necessary parent (found from b's side, not by testing
            // every landmark).
            let pb = simple[b].unwrap_or(0);
            let mut candidates: Vec<u32> = Vec::new();
            for &x in deleters.get(&pb).map_or(&[][..], Vec::as_slice) {
                candidates.push(x);
                if x as usize != b {
                    candidates.extend(
                        graph.children[x as usize]
                            .iter()
                            .filter(|c| c.1 == Ordering::GreedyNecessary)
                            .map(|c| c.0),
                    );
                }
            }
            candidates.sort_unstable();
            candidates.dedup();
            for a in candidates {
                if interferes(a as usize, b, graph) {
                    orders.push((a, b as u32));
                }
            }
        } else {
            // Landmarks that, like b, are needed before one of b's greedy-necessary children.
            let mut candidates: Vec<u32> = Vec::new();
            for &(child, kind) in &graph.children[b] {
                if kind != Ordering::GreedyNecessary {
                    continue;
                }
                for &(a, _) in &graph.parents[child as usize] {
                    if a as usize != b && simple[a as usize].is_some() {
                        candidates.push(a);
                    }
                }
            }
            candidates.sort_unstable();
            candidates.dedup();
            for a in candidates {
                if interferes(a as usize, b, graph) {
                    orders.push((a, b as u32));
                }
            }
        }
    }
    for (a, b) in orders {
        graph.order(a, b, Ordering::Reasonable);
    }
}

/// The propositions that every operator achieving `p` makes false (unconditionally).
fn deleted_by_all(
    task: &Task,
    relaxed: &RelaxedTask,
    achievers: &[Vec<u32>],
    p: u32,
) -> FxHashSet<u32> {
    let mut common: Option<FxHashSet<u32>> = None;
    for &r in &achievers[p as usize] {
        let Some(op) = task.ops.get(relaxed.ops[r as usize].op as usize) else {
            return FxHashSet::default(); // A derived predicate's rule deletes nothing.
        };
        let mut dels: FxHashSet<u32> =
            op.del.iter().copied().filter(|f| !op.add.contains(f)).collect();
        // Adding a fact makes its "is false" proposition false.
        for &f in &op.add {
            if let Some(neg) = relaxed.neg_prop[f as usize] {
                dels.insert(neg);
            }
        }
        common = Some(match common {
            None => dels,
            Some(c) => c.intersection(&dels).copied().collect(),
        });
        if common.as_ref().is_some_and(FxHashSet::is_empty) {
            break;
        }
    }
    common.unwrap_or_default()
}
