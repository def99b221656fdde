//! Instantiating the reachable action instances into ground operators: quantifiers expanded,
//! static atoms evaluated against the initial state, unreachable atoms folded to false,
//! what remains put in disjunctive normal form (one operator per disjunct), costs evaluated.

use std::ops::ControlFlow;

use rustc_hash::{FxHashMap, FxHashSet};

use super::bindings::{for_each_binding, objects_of};
use super::lifted::{Arg, CostExpr, Formula, Lifted};
use super::reach::{GAtom, Reachable};
use super::{GroundError, GroundGuard};
use crate::task::{Axiom, CondEffect, FactId, GroundStats, Operator, Task};
use pddl::ast::BinaryOp;
use pddl::types::TypeId;

/// A ground condition.
#[derive(Clone, Debug, PartialEq)]
enum G {
    True,
    False,
    Lit(FactId, bool),
    And(Vec<G>),
    Or(Vec<G>),
}

/// A conjunction of literals: (true facts, false facts), each sorted.
type Conj = (Vec<FactId>, Vec<FactId>);

/// The most disjuncts one ground condition may have.
const MAX_DISJUNCTS: usize = 4096;

struct Grounder<'a, 'g> {
    lifted: &'a Lifted,
    reach: &'a Reachable,
    /// The caller's limits, consulted as quantifiers are expanded.
    guard: &'a mut GroundGuard<'g>,
    /// Parts of ground conditions built for the instance being instantiated.
    parts: u64,
    /// What the operators kept so far take, roughly, in bytes.
    op_bytes: u64,
    fluent: Vec<bool>,
    init: FxHashSet<GAtom>,
    /// Reached atom index to task fact.
    fact_of: FxHashMap<u32, FactId>,
    facts: Vec<GAtom>,
    /// Added atoms that relaxed reachability did not list (defensive; should not occur).
    extra: FxHashMap<GAtom, FactId>,
    unreachable_goal: Vec<String>,
}

pub(crate) fn instantiate(
    lifted: &Lifted,
    reach: &Reachable,
    guard: &mut GroundGuard<'_>,
) -> Result<Task, GroundError> {
    let mut fluent = vec![false; lifted.preds.len()];
    for a in &lifted.actions {
        for e in &a.effects {
            fluent[e.atom.pred as usize] = true;
        }
    }
    let init: FxHashSet<GAtom> = lifted.init.iter().cloned().collect();
    let mut g = Grounder {
        lifted,
        reach,
        guard,
        parts: 0,
        op_bytes: 0,
        fluent,
        init,
        fact_of: FxHashMap::default(),
        facts: Vec::new(),
        extra: FxHashMap::default(),
        unreachable_goal: Vec::new(),
    };
    // Facts in order of discovery, for determinism.
    let mut reached: Vec<(&GAtom, u32)> = reach.atoms.iter().map(|(a, &i)| (a, i)).collect();
    reached.sort_unstable_by_key(|(_, i)| *i);
    for (atom, idx) in reached {
        if g.fluent[atom.0 as usize] {
            g.fact_of.insert(idx, g.facts.len() as FactId);
            g.facts.push(atom.clone());
        }
    }
    let static_facts = reach.atoms.keys().filter(|a| !g.fluent[a.0 as usize]).count();
    let mut ops: Vec<Operator> = Vec::new();
    let mut seen: FxHashSet<Operator> = FxHashSet::default();
    let mut axioms: Vec<Axiom> = Vec::new();
    let mut seen_axioms: FxHashSet<Axiom> = FxHashSet::default();
    for inst in &reach.instances {
        let action = &lifted.actions[inst.action as usize];
        let variant = &action.variants[inst.variant as usize];
        let mut env: Vec<Option<u32>> = vec![None; action.var_types.len()];
        for (v, &o) in variant.vars.iter().zip(&inst.binding) {
            env[*v as usize] = Some(o);
        }
        g.parts = 0;
        g.step()?;
        let pre = g.ground_all(&variant.items, &mut env, &action.var_types)?;
        let disjuncts = dnf(&pre)?;
        if disjuncts.is_empty() {
            continue;
        }
        if inst.action as usize >= lifted.n_actions {
            // A derived predicate's rule: its head, one axiom per disjunct of its body.
            let Some(e) = action.effects.first() else { continue };
            let args: Vec<u32> = e.atom.args.iter().map(|a| Grounder::value(&env, *a)).collect();
            let Some(head) = g.effect_fact((e.atom.pred, args), true) else { continue };
            let stratum = lifted.strata[e.atom.pred as usize];
            for (pos, neg) in disjuncts {
                if pos.binary_search(&head).is_ok() {
                    continue; // Derives what it needs: adds nothing.
                }
                let ax = Axiom { head, pos, neg, stratum };
                if seen_axioms.insert(ax.clone()) {
                    g.op_bytes += 4 * (ax.pos.len() + ax.neg.len()) as u64 + 64;
                    axioms.push(ax);
                }
            }
            continue;
        }
        let mut add = Vec::new();
        let mut del = Vec::new();
        let mut cond: Vec<CondEffect> = Vec::new();
        for e in &action.effects {
            g.ground_effect(e, &mut env, &action.var_types, &mut add, &mut del, &mut cond)?;
        }
        let cost = if lifted.use_costs { g.cost(&action.cost, &env, action.cost_span)? } else { 1 };
        let args: Vec<u32> = inst.binding[..action.n_params].to_vec();
        for (pre_pos, pre_neg) in disjuncts {
            let Some(op) =
                make_operator(inst.action, &args, pre_pos, pre_neg, &add, &del, &cond, cost)
            else {
                continue;
            };
            if seen.insert(op.clone()) {
                g.op_bytes += operator_bytes(&op);
                ops.push(op);
            }
        }
    }
    g.parts = 0;
    let mut goal_env: Vec<Option<u32>> = vec![None; lifted.goal_var_types.len()];
    let goal = g.ground(&lifted.goal, &mut goal_env, &lifted.goal_var_types, true)?;
    let goal_disjuncts = dnf(&goal)?;
    let init_facts: Vec<FactId> = {
        let mut v: Vec<FactId> = g
            .facts
            .iter()
            .enumerate()
            .filter(|(_, a)| g.init.contains(*a))
            .map(|(i, _)| i as FactId)
            .collect();
        v.sort_unstable();
        v
    };
    let mut fact_names: Vec<String> = g.facts.iter().map(|a| atom_name(lifted, a)).collect();
    let (goal_pos, goal_neg, goal_false) = match goal_disjuncts.len() {
        0 => (Vec::new(), Vec::new(), true),
        1 => {
            let (p, n) = goal_disjuncts.into_iter().next().unwrap_or_default();
            (p, n, false)
        }
        _ => {
            // A disjunctive goal: an artificial fact, reached by one zero-cost artificial
            // operator per disjunct.
            let goal_fact = fact_names.len() as FactId;
            fact_names.push("(goal-reached)".to_string());
            for (p, n) in goal_disjuncts {
                ops.push(Operator {
                    action: u32::MAX,
                    args: Vec::new(),
                    pre_pos: p,
                    pre_neg: n,
                    add: vec![goal_fact],
                    del: Vec::new(),
                    cond: Vec::new(),
                    cost: 0,
                    artificial: true,
                });
            }
            (vec![goal_fact], Vec::new(), false)
        }
    };
    axioms.sort_by_key(|a| a.stratum);
    let derived: Vec<bool> = (0..fact_names.len())
        .map(|f| g.facts.get(f).is_some_and(|a| lifted.derived[a.0 as usize]))
        .collect();
    let stats = GroundStats {
        facts: fact_names.len(),
        operators: ops.len(),
        static_facts,
        action_instances: reach.instances.len(),
    };
    Ok(Task {
        facts: fact_names,
        objects: lifted.objects.iter().map(|o| o.to_string()).collect(),
        actions: lifted.action_names.iter().map(|a| a.to_string()).collect(),
        ops,
        axioms,
        derived,
        init: init_facts,
        goal_pos,
        goal_neg,
        goal_false,
        unreachable_goal: g.unreachable_goal,
        uses_costs: lifted.use_costs,
        stats,
    })
}

fn atom_name(lifted: &Lifted, a: &GAtom) -> String {
    let mut s = String::from("(");
    s.push_str(&lifted.preds[a.0 as usize].0);
    for &o in &a.1 {
        s.push(' ');
        s.push_str(&lifted.objects[o as usize]);
    }
    s.push(')');
    s
}

#[allow(clippy::too_many_arguments)]
fn make_operator(
    action: u32,
    args: &[u32],
    pre_pos: Vec<FactId>,
    pre_neg: Vec<FactId>,
    add: &[FactId],
    del: &[FactId],
    cond: &[CondEffect],
    cost: u32,
) -> Option<Operator> {
    let mut add: Vec<FactId> = add.to_vec();
    let mut del: Vec<FactId> = del.to_vec();
    add.sort_unstable();
    add.dedup();
    del.sort_unstable();
    del.dedup();
    // An atom both deleted and added stays true; deleting what must be false is a no-op;
    // adding what must be true is one unless it is also deleted.
    del.retain(|f| add.binary_search(f).is_err() && pre_neg.binary_search(f).is_err());
    add.retain(|f| pre_pos.binary_search(f).is_err());
    let mut conds: Vec<CondEffect> = Vec::new();
    for c in cond {
        // Drop conditions the precondition decides.
        if c.cond_pos.iter().any(|f| pre_neg.binary_search(f).is_ok())
            || c.cond_neg.iter().any(|f| pre_pos.binary_search(f).is_ok())
        {
            continue;
        }
        let cond_pos: Vec<FactId> =
            c.cond_pos.iter().copied().filter(|f| pre_pos.binary_search(f).is_err()).collect();
        let cond_neg: Vec<FactId> =
            c.cond_neg.iter().copied().filter(|f| pre_neg.binary_search(f).is_err()).collect();
        if cond_pos.is_empty() && cond_neg.is_empty() {
            // Now unconditional.
            for &f in &c.add {
                if add.binary_search(&f).is_err() && pre_pos.binary_search(&f).is_err() {
                    add.push(f);
                    add.sort_unstable();
                }
                if let Ok(i) = del.binary_search(&f) {
                    del.remove(i);
                }
            }
            for &f in &c.del {
                if add.binary_search(&f).is_err()
                    && pre_neg.binary_search(&f).is_err()
                    && del.binary_search(&f).is_err()
                {
                    del.push(f);
                    del.sort_unstable();
                }
            }
            continue;
        }
        let mut c_add = c.add.clone();
        c_add.retain(|f| add.binary_search(f).is_err());
        let mut c_del = c.del.clone();
        c_del.retain(|f| add.binary_search(f).is_err() && del.binary_search(f).is_err());
        if c_add.is_empty() && c_del.is_empty() {
            continue;
        }
        match conds.iter_mut().find(|e| e.cond_pos == cond_pos && e.cond_neg == cond_neg) {
            Some(e) => {
                e.add.extend(c_add);
                e.add.sort_unstable();
                e.add.dedup();
                e.del.extend(c_del);
                e.del.sort_unstable();
                e.del.dedup();
            }
            None => conds.push(CondEffect { cond_pos, cond_neg, add: c_add, del: c_del }),
        }
    }
    if add.is_empty() && del.is_empty() && conds.is_empty() {
        return None;
    }
    Some(Operator {
        action,
        args: args.to_vec(),
        pre_pos,
        pre_neg,
        add,
        del,
        cond: conds,
        cost,
        artificial: false,
    })
}

/// What an operator takes in the task, roughly: its lists (twice: the operator and its
/// duplicate check) and fixed parts.
fn operator_bytes(op: &Operator) -> u64 {
    let facts = op.pre_pos.len() + op.pre_neg.len() + op.add.len() + op.del.len();
    let cond: usize = op
        .cond
        .iter()
        .map(|c| c.cond_pos.len() + c.cond_neg.len() + c.add.len() + c.del.len())
        .sum();
    2 * (4 * (facts + cond) as u64 + 160)
}

/// Bytes one part of a ground condition takes while it is built, roughly.
const BYTES_PER_PART: u64 = 32;

impl Grounder<'_, '_> {
    /// One step of quantifier expansion: the caller's limits consulted every few thousand,
    /// with what instantiation holds (the operators so far and the condition being built).
    fn step(&mut self) -> Result<(), GroundError> {
        self.parts += 1;
        let bytes = self.op_bytes + self.parts * BYTES_PER_PART;
        self.guard.tick_bytes(bytes, || "while its operators are instantiated".to_owned())
    }

    fn value(env: &[Option<u32>], a: Arg) -> u32 {
        match a {
            Arg::Obj(o) => o,
            Arg::Var(v) => env[v as usize].unwrap_or(0),
        }
    }

    fn ground_all(
        &mut self,
        items: &[Formula],
        env: &mut [Option<u32>],
        types: &[Vec<TypeId>],
    ) -> Result<G, GroundError> {
        let mut parts = Vec::with_capacity(items.len());
        for f in items {
            match self.ground(f, env, types, false)? {
                G::True => {}
                G::False => return Ok(G::False),
                other => parts.push(other),
            }
        }
        Ok(match parts.len() {
            0 => G::True,
            1 => parts.pop().unwrap_or(G::True),
            _ => G::And(parts),
        })
    }

    /// Grounds a formula under `env`. With `record_unreachable`, positive atoms that are not
    /// reachable are remembered (for explaining an unreachable goal).
    fn ground(
        &mut self,
        f: &Formula,
        env: &mut [Option<u32>],
        types: &[Vec<TypeId>],
        record_unreachable: bool,
    ) -> Result<G, GroundError> {
        self.step()?;
        Ok(match f {
            Formula::True => G::True,
            Formula::False => G::False,
            Formula::Lit(atom, pos) => {
                let args: Vec<u32> = atom.args.iter().map(|a| Self::value(env, *a)).collect();
                let ga = (atom.pred, args);
                if !self.fluent[atom.pred as usize] {
                    if self.init.contains(&ga) == *pos {
                        G::True
                    } else {
                        if record_unreachable && *pos {
                            self.unreachable_goal.push(atom_name(self.lifted, &ga));
                        }
                        G::False
                    }
                } else {
                    match self.reach.atoms.get(&ga).and_then(|i| self.fact_of.get(i)) {
                        Some(&fid) => G::Lit(fid, *pos),
                        None => {
                            if *pos {
                                if record_unreachable {
                                    self.unreachable_goal.push(atom_name(self.lifted, &ga));
                                }
                                G::False
                            } else {
                                G::True
                            }
                        }
                    }
                }
            }
            Formula::Eq(a, b, pos) => {
                if (Self::value(env, *a) == Self::value(env, *b)) == *pos {
                    G::True
                } else {
                    G::False
                }
            }
            Formula::And(parts) => {
                let mut out = Vec::with_capacity(parts.len());
                for p in parts {
                    match self.ground(p, env, types, record_unreachable)? {
                        G::True => {}
                        G::False => return Ok(G::False),
                        other => out.push(other),
                    }
                }
                match out.len() {
                    0 => G::True,
                    1 => out.pop().unwrap_or(G::True),
                    _ => G::And(out),
                }
            }
            Formula::Or(parts) => {
                let mut out = Vec::with_capacity(parts.len());
                for p in parts {
                    match self.ground(p, env, types, record_unreachable)? {
                        G::False => {}
                        G::True => return Ok(G::True),
                        other => out.push(other),
                    }
                }
                match out.len() {
                    0 => G::False,
                    1 => out.pop().unwrap_or(G::False),
                    _ => G::Or(out),
                }
            }
            Formula::Exists(vars, body) | Formula::Forall(vars, body) => {
                let is_exists = matches!(f, Formula::Exists(..));
                let domains: Vec<Vec<u32>> =
                    vars.iter().map(|v| objects_of(self.lifted, &types[*v as usize])).collect();
                let mut out = Vec::new();
                // A witness (exists) or a counterexample (forall) decides it.
                let decided = for_each_binding::<GroundError>(vars, &domains, env, |env| {
                    Ok(match (self.ground(body, env, types, record_unreachable)?, is_exists) {
                        (G::True, true) | (G::False, false) => ControlFlow::Break(()),
                        (G::True, false) | (G::False, true) => ControlFlow::Continue(()),
                        (other, _) => {
                            out.push(other);
                            ControlFlow::Continue(())
                        }
                    })
                })?;
                if decided {
                    return Ok(if is_exists { G::True } else { G::False });
                }
                match (out.len(), is_exists) {
                    (0, true) => G::False,
                    (0, false) => G::True,
                    (1, _) => out.pop().unwrap_or(G::True),
                    (_, true) => G::Or(out),
                    (_, false) => G::And(out),
                }
            }
        })
    }

    fn ground_effect(
        &mut self,
        e: &super::lifted::EffectItem,
        env: &mut [Option<u32>],
        types: &[Vec<TypeId>],
        add: &mut Vec<FactId>,
        del: &mut Vec<FactId>,
        cond: &mut Vec<CondEffect>,
    ) -> Result<(), GroundError> {
        let domains: Vec<Vec<u32>> =
            e.vars.iter().map(|v| objects_of(self.lifted, &types[*v as usize])).collect();
        for_each_binding::<GroundError>(&e.vars, &domains, env, |env| {
            self.step()?;
            let c = self.ground(&e.cond, env, types, false)?;
            let disjuncts = dnf(&c)?;
            if disjuncts.is_empty() {
                return Ok(ControlFlow::Continue(()));
            }
            let args: Vec<u32> = e.atom.args.iter().map(|a| Self::value(env, *a)).collect();
            let Some(fact) = self.effect_fact((e.atom.pred, args), e.add) else {
                return Ok(ControlFlow::Continue(()));
            };
            for (cp, cn) in disjuncts {
                if cp.is_empty() && cn.is_empty() {
                    if e.add {
                        add.push(fact)
                    } else {
                        del.push(fact)
                    }
                    continue;
                }
                let slot = match cond.iter().position(|c| c.cond_pos == cp && c.cond_neg == cn) {
                    Some(i) => i,
                    None => {
                        cond.push(CondEffect {
                            cond_pos: cp,
                            cond_neg: cn,
                            add: Vec::new(),
                            del: Vec::new(),
                        });
                        cond.len() - 1
                    }
                };
                if e.add { cond[slot].add.push(fact) } else { cond[slot].del.push(fact) }
            }
            Ok(ControlFlow::Continue(()))
        })?;
        Ok(())
    }

    /// The task fact of an atom an effect adds or deletes: the reached atom's, or a new fact
    /// for an added atom relaxed reachability did not list; `None` for deleting such an atom.
    fn effect_fact(&mut self, ga: GAtom, add: bool) -> Option<FactId> {
        match self.reach.atoms.get(&ga).and_then(|i| self.fact_of.get(i)) {
            Some(&f) => Some(f),
            None => match self.extra.get(&ga) {
                Some(&f) => Some(f),
                None if add => {
                    let id = self.facts.len() as FactId;
                    self.extra.insert(ga.clone(), id);
                    self.facts.push(ga);
                    Some(id)
                }
                None => None,
            },
        }
    }

    fn cost(
        &self,
        exprs: &[CostExpr],
        env: &[Option<u32>],
        span: pddl::Span,
    ) -> Result<u32, GroundError> {
        let mut total = 0.0;
        for e in exprs {
            total += self.eval_cost(e, env)?;
        }
        if total < 0.0 || total.fract() != 0.0 || total > f64::from(u32::MAX / 4) {
            return Err(GroundError::InvalidCost {
                message: format!("an action costs {total}: costs must be whole numbers from 0 up"),
                span,
            });
        }
        Ok(total as u32)
    }

    fn eval_cost(&self, e: &CostExpr, env: &[Option<u32>]) -> Result<f64, GroundError> {
        Ok(match e {
            CostExpr::Number(v) => *v,
            CostExpr::Fluent(f, args, span) => {
                let args: Vec<u32> = args.iter().map(|a| Self::value(env, *a)).collect();
                match self.lifted.init_values.get(&(*f, args.clone())) {
                    Some(v) => *v,
                    None => {
                        let names: Vec<&str> = args
                            .iter()
                            .map(|&o| self.lifted.objects[o as usize].as_str())
                            .collect();
                        return Err(GroundError::InvalidCost {
                            message: format!(
                                "function term `({} {})` used as an action cost has no value in `(:init`",
                                self.lifted_function_name(*f),
                                names.join(" ")
                            ),
                            span: *span,
                        });
                    }
                }
            }
            CostExpr::Binary(op, a, b) => {
                let (x, y) = (self.eval_cost(a, env)?, self.eval_cost(b, env)?);
                match op {
                    BinaryOp::Add => x + y,
                    BinaryOp::Sub => x - y,
                    BinaryOp::Mul => x * y,
                    BinaryOp::Div => x / y,
                }
            }
            CostExpr::Neg(a) => -self.eval_cost(a, env)?,
        })
    }

    fn lifted_function_name(&self, f: u32) -> String {
        self.lifted
            .function_names
            .get(f as usize)
            .map_or_else(|| format!("function#{f}"), |s| s.to_string())
    }
}

/// Disjunctive normal form; contradictory conjunctions dropped, duplicates merged.
fn dnf(g: &G) -> Result<Vec<Conj>, GroundError> {
    let mut out = match g {
        G::True => vec![(Vec::new(), Vec::new())],
        G::False => Vec::new(),
        G::Lit(f, true) => vec![(vec![*f], Vec::new())],
        G::Lit(f, false) => vec![(Vec::new(), vec![*f])],
        G::Or(parts) => {
            let mut acc = Vec::new();
            for p in parts {
                acc.extend(dnf(p)?);
                if acc.len() > MAX_DISJUNCTS {
                    return Err(too_many());
                }
            }
            acc
        }
        G::And(parts) => {
            let mut acc: Vec<Conj> = vec![(Vec::new(), Vec::new())];
            for p in parts {
                let sub = dnf(p)?;
                if acc.len().saturating_mul(sub.len()) > MAX_DISJUNCTS {
                    return Err(too_many());
                }
                let mut next = Vec::with_capacity(acc.len() * sub.len());
                for (ap, an) in &acc {
                    for (sp, sn) in &sub {
                        let mut p = ap.clone();
                        p.extend(sp);
                        let mut n = an.clone();
                        n.extend(sn);
                        next.push((p, n));
                    }
                }
                acc = next;
            }
            acc
        }
    };
    for (p, n) in &mut out {
        p.sort_unstable();
        p.dedup();
        n.sort_unstable();
        n.dedup();
    }
    out.retain(|(p, n)| !p.iter().any(|f| n.binary_search(f).is_ok()));
    out.sort();
    out.dedup();
    Ok(out)
}

fn too_many() -> GroundError {
    GroundError::TooLarge {
        what: format!("a condition has more than {MAX_DISJUNCTS} disjuncts after grounding"),
    }
}
