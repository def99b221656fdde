//! Finding the operators applicable in a state without testing every operator: a decision
//! tree over positive preconditions (as Fast Downward's successor generator, over facts).
//! Each operator's positive preconditions, ascending, are a path from the root; a node
//! tests one fact, and the operators whose path ends there need only their negative
//! preconditions checked. Operators that share preconditions share the tests.

use super::state::holds;
use crate::task::{OpId, Task};

/// A node: operators whose positive preconditions are the facts on the path to it, and the
/// children, each under the fact it tests (ascending).
#[derive(Default)]
struct Node {
    ops: Vec<OpId>,
    /// Indices into `SuccessorGenerator::nodes`: `(fact, child)`.
    children: Vec<(u32, u32)>,
}

/// The decision tree.
pub struct SuccessorGenerator {
    nodes: Vec<Node>,
    /// Whether any operator has negative preconditions (else they are not checked).
    negative: bool,
    /// Scratch of [`SuccessorGenerator::applicable`], kept between calls: the state's true
    /// facts and the nodes to visit.
    true_facts: Vec<u32>,
    stack: Vec<u32>,
}

impl SuccessorGenerator {
    /// Builds the tree for `task`.
    pub fn new(task: &Task) -> SuccessorGenerator {
        let mut nodes = vec![Node::default()];
        for (i, op) in task.ops.iter().enumerate() {
            let mut pre = op.pre_pos.clone();
            pre.sort_unstable();
            pre.dedup();
            let mut at = 0usize;
            for f in pre {
                at = match nodes[at].children.binary_search_by_key(&f, |c| c.0) {
                    Ok(k) => nodes[at].children[k].1 as usize,
                    Err(k) => {
                        let id = nodes.len() as u32;
                        nodes.push(Node::default());
                        nodes[at].children.insert(k, (f, id));
                        id as usize
                    }
                };
            }
            nodes[at].ops.push(i as OpId);
        }
        let negative = task.ops.iter().any(|o| !o.pre_neg.is_empty());
        SuccessorGenerator { nodes, negative, true_facts: Vec::new(), stack: Vec::new() }
    }

    /// Appends the operators applicable in `state` to `out`, in ascending order.
    pub fn applicable(&mut self, task: &Task, state: &[u64], out: &mut Vec<OpId>) {
        out.clear();
        let SuccessorGenerator { nodes, negative, true_facts, stack } = self;
        // The true facts, ascending: a node with many children looks up these instead of
        // testing each child's fact.
        true_facts.clear();
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                true_facts.push((w as u32) * 64 + bits.trailing_zeros());
                bits &= bits - 1;
            }
        }
        stack.clear();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &nodes[n as usize];
            if *negative {
                out.extend(
                    node.ops.iter().copied().filter(|&o| {
                        task.ops[o as usize].pre_neg.iter().all(|&f| !holds(state, f))
                    }),
                );
            } else {
                out.extend_from_slice(&node.ops);
            }
            let children = &node.children;
            if children.len() <= 2 * true_facts.len() {
                for &(f, child) in children {
                    if holds(state, f) {
                        stack.push(child);
                    }
                }
            } else {
                let first = children.first().map_or(0, |c| c.0);
                let from = true_facts.partition_point(|&f| f < first);
                for &f in &true_facts[from..] {
                    if let Ok(k) = children.binary_search_by_key(&f, |c| c.0) {
                        stack.push(children[k].1);
                    }
                }
            }
        }
        out.sort_unstable();
        debug_assert!(out.iter().all(|&o| super::state::applicable(&task.ops[o as usize], state)));
    }
}
