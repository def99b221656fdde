//! The LM-cut heuristic (Helmert and Domshlak 2009), following Fast Downward's
//! `lm_cut_landmarks.cc`: compute h_max with supporters, cut the justification graph between
//! the state and the zone of zero-cost paths to the goal, add the cheapest cut cost, lower
//! the cut's costs, update h_max incrementally, repeat until the goal costs nothing. Ties
//! between supporters of zero-cost operators are broken as Fast Downward does (border, then
//! goal zone). Admissible; conditional effects enter at cost 0 (a relaxation of the
//! relaxation).
//!
//! Layout: the graph (operators' preconditions and effects, propositions' consumers and
//! achievers) is immutable and flat; per-evaluation data sits in two small arrays of
//! structs. Zone marks carry a round number, so nothing is reset between cuts.

use super::queue::Queue;
use super::relaxed::{CostModel, RelaxedTask};
use crate::task::Task;

const INF: u32 = u32::MAX;
const NONE: u32 = u32::MAX;

/// Immutable structure of the relaxed task.
struct Graph {
    /// Per operator: preconditions `pre[pre_start..pre_end]`, effects likewise, base cost.
    op_pre: Vec<(u32, u32)>,
    op_eff: Vec<(u32, u32)>,
    base_cost: Vec<u32>,
    pre: Vec<u32>,
    eff: Vec<u32>,
    /// Per proposition: the operators that need it, and those that achieve it.
    consumers: Vec<(u32, u32)>,
    consumer: Vec<u32>,
    achievers: Vec<(u32, u32)>,
    achiever: Vec<u32>,
    artificial_pre: u32,
    artificial_goal: u32,
}

/// Per-evaluation operator data, one array per field (the explorations each touch few).
struct OpState {
    cost: Vec<u32>,
    unsat: Vec<u32>,
    supporter: Vec<u32>,
    supporter_cost: Vec<u32>,
}

/// Per-evaluation proposition data.
struct PropState {
    hmax: Vec<u32>,
    /// `2·round` in the goal zone, `2·round + 1` before it, this round.
    zone: Vec<u32>,
}

/// The LM-cut heuristic for one task.
pub struct LmCut {
    relaxed: RelaxedTask,
    g: Graph,
    ops: OpState,
    props: PropState,
    queue: Queue,
    init_props: Vec<u32>,
    stack: Vec<u32>,
    frames: Vec<(u32, u32)>,
    cut: Vec<u32>,
    round: u32,
}

impl LmCut {
    /// The heuristic for `task` (real costs).
    pub fn new(task: &Task) -> LmCut {
        let relaxed = RelaxedTask::new(task, CostModel::RealAdmissible);
        let n_props = relaxed.n_props + 2;
        let artificial_pre = relaxed.n_props as u32;
        let artificial_goal = artificial_pre + 1;
        let mut op_pre = Vec::new();
        let mut op_eff = Vec::new();
        let mut pre = Vec::new();
        let mut eff = Vec::new();
        let mut base_cost = Vec::new();
        let mut push_op = |p: &[u32], e: &[u32], c: u32| {
            let s = pre.len() as u32;
            if p.is_empty() {
                pre.push(artificial_pre);
            } else {
                pre.extend_from_slice(p);
            }
            op_pre.push((s, pre.len() as u32));
            let s = eff.len() as u32;
            eff.extend_from_slice(e);
            op_eff.push((s, eff.len() as u32));
            base_cost.push(c);
        };
        for op in &relaxed.ops {
            let mut p = op.pre.clone();
            p.sort_unstable();
            p.dedup();
            let mut e = op.eff.clone();
            e.sort_unstable();
            e.dedup();
            push_op(&p, &e, op.cost);
        }
        let mut goal = relaxed.goal.clone();
        goal.sort_unstable();
        goal.dedup();
        push_op(&goal, &[artificial_goal], 0);
        let n_ops = base_cost.len();
        let (consumers, consumer) = invert(n_props, &op_pre, &pre);
        let (achievers, achiever) = invert(n_props, &op_eff, &eff);
        let g = Graph {
            op_pre,
            op_eff,
            base_cost,
            pre,
            eff,
            consumers,
            consumer,
            achievers,
            achiever,
            artificial_pre,
            artificial_goal,
        };
        LmCut {
            relaxed,
            g,
            ops: OpState {
                cost: vec![0; n_ops],
                unsat: vec![0; n_ops],
                supporter: vec![NONE; n_ops],
                supporter_cost: vec![INF; n_ops],
            },
            props: PropState { hmax: vec![INF; n_props], zone: vec![0; n_props] },
            queue: Queue::default(),
            init_props: Vec::new(),
            stack: Vec::new(),
            frames: Vec::new(),
            cut: Vec::new(),
            round: 0,
        }
    }

    /// The LM-cut value of `state`, or `None` for a dead end.
    pub fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.init_props.clear();
        let init = &mut self.init_props;
        self.relaxed.for_each_true(state, |p| init.push(p));
        self.init_props.push(self.g.artificial_pre);
        first_exploration(
            &self.g,
            &mut self.ops,
            &mut self.props,
            &mut self.queue,
            &self.init_props,
        );
        let goal = self.g.artificial_goal as usize;
        if self.props.hmax[goal] == INF {
            return None;
        }
        let mut h: u64 = 0;
        while self.props.hmax[goal] != 0 {
            self.next_round();
            let zone = 2 * self.round;
            mark_goal_plateau(&self.g, &mut self.ops, &mut self.props, &mut self.frames, zone);
            second_exploration(
                &self.g,
                &self.ops,
                &mut self.props,
                &mut self.stack,
                &self.init_props,
                zone,
                &mut self.cut,
            );
            let Some(cut_cost) = self.cut.iter().map(|&o| self.ops.cost[o as usize]).min() else {
                // Cannot happen while h_max is consistent; stop rather than loop.
                break;
            };
            for &o in &self.cut {
                self.ops.cost[o as usize] -= cut_cost;
            }
            h += u64::from(cut_cost);
            incremental_exploration(
                &self.g,
                &mut self.ops,
                &mut self.props,
                &mut self.queue,
                &self.cut,
            );
            self.cut.clear();
        }
        Some(h)
    }

    fn next_round(&mut self) {
        self.round += 1;
        if self.round >= u32::MAX / 2 - 1 {
            self.round = 1;
            self.props.zone.iter_mut().for_each(|z| *z = 0);
        }
    }
}

#[inline]
fn enqueue(hmax: &mut [u32], queue: &mut Queue, prop: u32, cost: u32) {
    let h = &mut hmax[prop as usize];
    if *h > cost {
        *h = cost;
        queue.push(cost, prop);
    }
}

fn first_exploration(
    g: &Graph,
    ops: &mut OpState,
    props: &mut PropState,
    queue: &mut Queue,
    init: &[u32],
) {
    let hmax = &mut props.hmax[..];
    hmax.iter_mut().for_each(|h| *h = INF);
    ops.cost.copy_from_slice(&g.base_cost);
    for (u, &(s, e)) in ops.unsat.iter_mut().zip(&g.op_pre) {
        *u = e - s;
    }
    ops.supporter.iter_mut().for_each(|s| *s = NONE);
    ops.supporter_cost.iter_mut().for_each(|s| *s = INF);
    queue.clear();
    for &p in init {
        enqueue(hmax, queue, p, 0);
    }
    let (consumers, consumer, op_eff, eff) =
        (&g.consumers[..], &g.consumer[..], &g.op_eff[..], &g.eff[..]);
    let (cost, unsat, supporter, supporter_cost) =
        (&ops.cost[..], &mut ops.unsat[..], &mut ops.supporter[..], &mut ops.supporter_cost[..]);
    while let Some((c, p)) = queue.pop() {
        if hmax[p as usize] < c {
            continue;
        }
        let (s, e) = consumers[p as usize];
        for &o in &consumer[s as usize..e as usize] {
            let o = o as usize;
            unsat[o] -= 1;
            if unsat[o] == 0 {
                supporter[o] = p;
                supporter_cost[o] = c;
                let target = c.saturating_add(cost[o]);
                let (es, ee) = op_eff[o];
                for &q in &eff[es as usize..ee as usize] {
                    enqueue(hmax, queue, q, target);
                }
            }
        }
    }
}

fn incremental_exploration(
    g: &Graph,
    ops: &mut OpState,
    props: &mut PropState,
    queue: &mut Queue,
    cut: &[u32],
) {
    queue.clear();
    let (consumers, consumer, op_eff, eff, op_pre, pre) =
        (&g.consumers[..], &g.consumer[..], &g.op_eff[..], &g.eff[..], &g.op_pre[..], &g.pre[..]);
    let hmax = &mut props.hmax[..];
    let (cost, supporter, supporter_cost) =
        (&ops.cost[..], &mut ops.supporter[..], &mut ops.supporter_cost[..]);
    for &o in cut {
        let o = o as usize;
        let target = supporter_cost[o].saturating_add(cost[o]);
        let (es, ee) = op_eff[o];
        for &q in &eff[es as usize..ee as usize] {
            enqueue(hmax, queue, q, target);
        }
    }
    while let Some((c, p)) = queue.pop() {
        if hmax[p as usize] < c {
            continue;
        }
        let (s, e) = consumers[p as usize];
        for &o in &consumer[s as usize..e as usize] {
            let o = o as usize;
            if supporter[o] != p || supporter_cost[o] <= c {
                continue;
            }
            // The supporter became cheaper: the most expensive precondition supports now.
            let mut sup = p;
            let mut sup_cost = c;
            let (ps, pe) = op_pre[o];
            for &q in &pre[ps as usize..pe as usize] {
                let qc = hmax[q as usize];
                if qc > sup_cost {
                    sup = q;
                    sup_cost = qc;
                }
            }
            supporter[o] = sup;
            let old = supporter_cost[o];
            supporter_cost[o] = sup_cost;
            if sup_cost != old {
                let target = sup_cost.saturating_add(cost[o]);
                let (es, ee) = op_eff[o];
                for &q in &eff[es as usize..ee as usize] {
                    enqueue(hmax, queue, q, target);
                }
            }
        }
    }
}

/// Marks the goal zone: the propositions from which the goal is reached by operators that
/// cost nothing now, following h_max supporters (depth first, as Fast Downward's recursion).
/// A zero-cost operator's supporter is re-chosen among its equally expensive preconditions,
/// preferring one that only costly operators achieve (the zone's border), then one already
/// in the zone: this keeps later cuts apart.
fn mark_goal_plateau(
    g: &Graph,
    ops: &mut OpState,
    props: &mut PropState,
    frames: &mut Vec<(u32, u32)>,
    zone: u32,
) {
    frames.clear();
    let goal = g.artificial_goal;
    props.zone[goal as usize] = zone;
    frames.push((goal, g.achievers[goal as usize].0));
    while let Some(frame) = frames.last_mut() {
        let (p, next) = *frame;
        if next >= g.achievers[p as usize].1 {
            frames.pop();
            continue;
        }
        frame.1 += 1;
        let o = g.achiever[next as usize] as usize;
        if ops.cost[o] != 0 {
            continue;
        }
        break_supporter_ties(g, ops, props, o, zone);
        let sup = ops.supporter[o];
        if sup != NONE && props.zone[sup as usize] != zone {
            props.zone[sup as usize] = zone;
            frames.push((sup, g.achievers[sup as usize].0));
        }
    }
}

fn break_supporter_ties(g: &Graph, ops: &mut OpState, props: &PropState, o: usize, zone: u32) {
    let (ps, pe) = g.op_pre[o];
    let sup_cost = ops.supporter_cost[o];
    for &q in &g.pre[ps as usize..pe as usize] {
        if props.hmax[q as usize] != sup_cost {
            continue;
        }
        let (es, ee) = g.achievers[q as usize];
        let border =
            g.achiever[es as usize..ee as usize].iter().all(|&a| ops.cost[a as usize] != 0);
        if border || props.zone[q as usize] == zone {
            ops.supporter[o] = q;
            break;
        }
    }
}

/// Collects the cut: operators reached from the state without entering the goal zone whose
/// effects enter it.
fn second_exploration(
    g: &Graph,
    ops: &OpState,
    props: &mut PropState,
    stack: &mut Vec<u32>,
    init: &[u32],
    zone: u32,
    cut: &mut Vec<u32>,
) {
    let before = zone + 1;
    let zones = &mut props.zone[..];
    stack.clear();
    for &p in init {
        zones[p as usize] = before;
        stack.push(p);
    }
    let (consumers, consumer, op_eff, eff) =
        (&g.consumers[..], &g.consumer[..], &g.op_eff[..], &g.eff[..]);
    let supporter = &ops.supporter[..];
    while let Some(p) = stack.pop() {
        let (s, e) = consumers[p as usize];
        for &o in &consumer[s as usize..e as usize] {
            if supporter[o as usize] != p {
                continue;
            }
            let (es, ee) = op_eff[o as usize];
            let effects = &eff[es as usize..ee as usize];
            if effects.iter().any(|&q| zones[q as usize] == zone) {
                cut.push(o);
            } else {
                for &q in effects {
                    let z = &mut zones[q as usize];
                    if *z != before {
                        *z = before;
                        stack.push(q);
                    }
                }
            }
        }
    }
}

/// For each proposition, the operators listing it (CSR form).
fn invert(n_props: usize, ranges: &[(u32, u32)], items: &[u32]) -> (Vec<(u32, u32)>, Vec<u32>) {
    let mut count = vec![0u32; n_props];
    for &(s, e) in ranges {
        for &p in &items[s as usize..e as usize] {
            count[p as usize] += 1;
        }
    }
    let mut start = vec![0u32; n_props + 1];
    for p in 0..n_props {
        start[p + 1] = start[p] + count[p];
    }
    let mut fill = start.clone();
    let mut out = vec![0u32; start[n_props] as usize];
    for (o, &(s, e)) in ranges.iter().enumerate() {
        for &p in &items[s as usize..e as usize] {
            out[fill[p as usize] as usize] = o as u32;
            fill[p as usize] += 1;
        }
    }
    let r = (0..n_props).map(|p| (start[p], start[p + 1])).collect();
    (r, out)
}
