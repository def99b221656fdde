//! Reasonable orderings (Hoffmann, Porteous and Sebastia 2004; Fast Downward's
//! `lm_reasonable_orders_hps`): `a` is ordered reasonably before `b` when achieving `a`
//! interferes with `b` (would make it false) and `b` must hold at the end (a goal) or when
//! a landmark first achieved after both needs `b`. `a` interferes with `b` when they are
//! mutex, when every achiever of `a` deletes `b` or adds a fact mutex with it, or when a
//! greedy-necessary predecessor of `a` deletes `b` or is mutex with it.

use rustc_hash::FxHashSet;

use super::graph::{LandmarkGraph, Ordering};
use crate::heuristics::relaxed::RelaxedTask;
use crate::mutex::MutexGroups;
use crate::task::Task;

/// Adds the reasonable orderings between the graph's single-proposition landmarks.
pub(crate) fn add_reasonable_orders(
    task: &Task,
    relaxed: &RelaxedTask,
    achievers: &[Vec<u32>],
    mutexes: &MutexGroups,
    graph: &mut LandmarkGraph,
) {
    let n = graph.len();
    let simple: Vec<Option<u32>> =
        graph.nodes.iter().map(|l| (l.props.len() == 1).then(|| l.props[0])).collect();
    // For each single-proposition landmark, the propositions every achiever deletes and
    // the facts every achiever adds.
    let (deleted, added): (Vec<FxHashSet<u32>>, Vec<Vec<u32>>) = simple
        .iter()
        .map(|s| s.map_or_else(Default::default, |p| common_effects(task, relaxed, achievers, p)))
        .unzip();
    let mutex = |a: u32, b: u32| mutexes.are_mutex(a, b);
    // a interferes with b: achieving a makes b false, directly or through a landmark that
    // must hold when a is first achieved.
    let interferes = |a: usize, b: usize, graph: &LandmarkGraph| -> bool {
        let (Some(pa), Some(pb)) = (simple[a], simple[b]) else { return false };
        if a == b {
            return false;
        }
        mutex(pa, pb)
            || deleted[a].contains(&pb)
            || added[a].iter().any(|&e| e != pa && e != pb && mutex(e, pb))
            || graph.parents[a].iter().any(|&(x, kind)| {
                kind == Ordering::GreedyNecessary
                    && x as usize != b
                    && (deleted[x as usize].contains(&pb)
                        || simple[x as usize].is_some_and(|px| mutex(px, pb)))
            })
    };
    let mut orders: Vec<(u32, u32)> = Vec::new();
    let mut candidates: Vec<u32> = Vec::new();
    for b in 0..n {
        if simple[b].is_none() {
            continue;
        }
        candidates.clear();
        if graph.nodes[b].is_goal {
            // Every landmark may interfere with a goal.
            candidates.extend((0..n as u32).filter(|&a| simple[a as usize].is_some()));
        } else {
            // The landmarks that, like b, are ordered before one of b's greedy-necessary
            // children (naturally or more strongly), and their ancestors.
            for &(child, kind) in &graph.children[b] {
                if kind != Ordering::GreedyNecessary {
                    continue;
                }
                for &(a, kind) in &graph.parents[child as usize] {
                    if a as usize != b && kind >= Ordering::Natural {
                        candidates.push(a);
                    }
                }
            }
            let mut k = 0;
            let mut seen: FxHashSet<u32> = candidates.iter().copied().collect();
            while k < candidates.len() {
                let x = candidates[k] as usize;
                k += 1;
                for &(a, kind) in &graph.parents[x] {
                    if kind >= Ordering::Natural && seen.insert(a) {
                        candidates.push(a);
                    }
                }
            }
            candidates.retain(|&a| a as usize != b && simple[a as usize].is_some());
            candidates.sort_unstable();
            candidates.dedup();
        }
        for &a in &candidates {
            if interferes(a as usize, b, graph) {
                orders.push((a, b as u32));
            }
        }
    }
    for (a, b) in orders {
        graph.order(a, b, Ordering::Reasonable);
    }
}

/// The propositions that every operator achieving `p` makes false (unconditionally), and
/// the facts that every one adds unconditionally besides `p`.
fn common_effects(
    task: &Task,
    relaxed: &RelaxedTask,
    achievers: &[Vec<u32>],
    p: u32,
) -> (FxHashSet<u32>, Vec<u32>) {
    let mut deleted: Option<FxHashSet<u32>> = None;
    let mut added: Option<Vec<u32>> = None;
    for &r in &achievers[p as usize] {
        let Some(op) = task.ops.get(relaxed.ops[r as usize].op as usize) else {
            // A derived predicate's rule deletes and adds nothing else.
            return Default::default();
        };
        if relaxed.ops[r as usize].axiom {
            return Default::default();
        }
        let mut dels: FxHashSet<u32> =
            op.del.iter().copied().filter(|f| !op.add.contains(f)).collect();
        // Adding a fact makes its "is false" proposition false.
        for &f in &op.add {
            if let Some(neg) = relaxed.neg_prop[f as usize] {
                dels.insert(neg);
            }
        }
        deleted = Some(match deleted {
            None => dels,
            Some(c) => c.intersection(&dels).copied().collect(),
        });
        added = Some(match added {
            None => op.add.iter().copied().filter(|&f| f != p).collect(),
            Some(mut c) => {
                c.retain(|f| op.add.contains(f));
                c
            }
        });
        if deleted.as_ref().is_some_and(FxHashSet::is_empty)
            && added.as_ref().is_some_and(Vec::is_empty)
        {
            break;
        }
    }
    (deleted.unwrap_or_default(), added.unwrap_or_default())
}
