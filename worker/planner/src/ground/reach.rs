//! Relaxed reachability, as Fast Downward's translator computes it: a small Datalog program
//! whose rules are the actions (body: positive precondition atoms; head: the action
//! instance) and their effects (body: the instance and the effect condition's positive atoms;
//! head: the added atom), evaluated semi-naively to a fixpoint. Negative conditions and
//! deletes are ignored, so what is found over-approximates what can ever happen.

use std::ops::ControlFlow;

use rustc_hash::{FxHashMap, FxHashSet};

use super::bindings::{count, for_each_binding, objects_of};
use super::lifted::{Arg, Formula, LAtom, Lifted, Var};
use super::{GroundError, GroundGuard};

/// A ground atom: predicate and object arguments.
pub(crate) type GAtom = (u32, Vec<u32>);

/// A reachable action instance: action, precondition variant, and the objects bound to the
/// variant's variables.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Instance {
    pub(crate) action: u32,
    pub(crate) variant: u32,
    pub(crate) binding: Vec<u32>,
}

/// What relaxed reachability found.
pub(crate) struct Reachable {
    /// Reached atoms (of real predicates) and their indices.
    pub(crate) atoms: FxHashMap<GAtom, u32>,
    /// Reachable action instances, in discovery order.
    pub(crate) instances: Vec<Instance>,
}

enum Head {
    Action { action: u32, variant: u32 },
    Atom(LAtom),
}

struct Rule {
    action: u32,
    vars: Vec<Var>,
    body: Vec<LAtom>,
    eqs: Vec<(Arg, Arg, bool)>,
    head: Head,
}

/// The most bindings one rule may enumerate over unconstrained variables.
const MAX_ENUMERATION: u64 = 20_000_000;

struct Engine<'a, 'g> {
    lifted: &'a Lifted,
    /// The caller's limits, consulted as facts and instances are found.
    guard: &'a mut GroundGuard<'g>,
    rules: Vec<Rule>,
    facts: Vec<GAtom>,
    index: FxHashMap<GAtom, u32>,
    by_pred: Vec<Vec<u32>>,
    by_arg: FxHashMap<(u32, u32, u32), Vec<u32>>,
    triggers: Vec<Vec<(u32, u32)>>,
    instances: Vec<Instance>,
    seen_instances: FxHashSet<Instance>,
    /// Pseudo predicate `applicable_a` per action, if the action has rule-based effects.
    applicable_pred: Vec<Option<u32>>,
    n_real_preds: u32,
    /// Per action: effect items added directly when an instance is found.
    direct_effects: Vec<Vec<LAtom>>,
}

pub(crate) fn reachable<'a, 'g>(
    lifted: &'a Lifted,
    guard: &'a mut GroundGuard<'g>,
) -> Result<Reachable, GroundError> {
    let n_real = lifted.preds.len() as u32;
    let mut rules = Vec::new();
    let mut applicable_pred = vec![None; lifted.actions.len()];
    let mut direct_effects = vec![Vec::new(); lifted.actions.len()];
    let mut n_preds = n_real;
    for (ai, a) in lifted.actions.iter().enumerate() {
        let ai32 = ai as u32;
        for (vi, v) in a.variants.iter().enumerate() {
            let mut body = Vec::new();
            let mut eqs = Vec::new();
            for item in &v.items {
                match item {
                    Formula::Lit(atom, true) => body.push(atom.clone()),
                    Formula::Eq(x, y, pos) => eqs.push((*x, *y, *pos)),
                    _ => {}
                }
            }
            rules.push(Rule {
                action: ai32,
                vars: v.vars.clone(),
                body,
                eqs,
                head: Head::Action { action: ai32, variant: vi as u32 },
            });
        }
        let params: Vec<Arg> = (0..a.n_params as u32).map(Arg::Var).collect();
        for e in a.effects.iter().filter(|e| e.add) {
            if e.vars.is_empty() && e.cond == Formula::True {
                direct_effects[ai].push(e.atom.clone());
                continue;
            }
            let pseudo = *applicable_pred[ai].get_or_insert_with(|| {
                n_preds += 1;
                n_preds - 1
            });
            let mut body = vec![LAtom { pred: pseudo, args: params.clone() }];
            let mut eqs = Vec::new();
            collect_positive(&e.cond, &mut body, &mut eqs);
            let mut vars: Vec<Var> = (0..a.n_params as u32).collect();
            vars.extend(&e.vars);
            rules.push(Rule { action: ai32, vars, body, eqs, head: Head::Atom(e.atom.clone()) });
        }
    }
    let mut triggers = vec![Vec::new(); n_preds as usize];
    for (ri, r) in rules.iter().enumerate() {
        for (bi, b) in r.body.iter().enumerate() {
            triggers[b.pred as usize].push((ri as u32, bi as u32));
        }
    }
    let mut eng = Engine {
        lifted,
        guard,
        rules,
        facts: Vec::new(),
        index: FxHashMap::default(),
        by_pred: vec![Vec::new(); n_preds as usize],
        by_arg: FxHashMap::default(),
        triggers,
        instances: Vec::new(),
        seen_instances: FxHashSet::default(),
        applicable_pred,
        n_real_preds: n_real,
        direct_effects,
    };
    for (pred, args) in &lifted.init {
        eng.add_fact((*pred, args.clone()));
    }
    // Rules without body atoms fire once, over their variables' types.
    for ri in 0..eng.rules.len() {
        if eng.rules[ri].body.is_empty() {
            let n_vars = eng.n_vars(ri);
            let mut binding = vec![None; n_vars];
            eng.finish_binding(ri, &mut binding)?;
        }
    }
    let mut next = 0;
    while next < eng.facts.len() {
        let fid = next as u32;
        next += 1;
        let pred = eng.facts[fid as usize].0;
        let triggers = eng.triggers[pred as usize].clone();
        for (ri, bi) in triggers {
            let n_vars = eng.n_vars(ri as usize);
            let mut binding = vec![None; n_vars];
            let atom = eng.rules[ri as usize].body[bi as usize].clone();
            let args = eng.facts[fid as usize].1.clone();
            if !eng.unify(ri as usize, &atom, &args, &mut binding) {
                continue;
            }
            let mut done = vec![false; eng.rules[ri as usize].body.len()];
            done[bi as usize] = true;
            eng.join(ri as usize, &mut done, &mut binding, fid)?;
        }
        eng.check()?;
    }
    let n_real_preds = eng.n_real_preds;
    let atoms = eng
        .facts
        .into_iter()
        .filter(|(p, _)| *p < n_real_preds)
        .enumerate()
        .map(|(i, a)| (a, i as u32))
        .collect();
    Ok(Reachable { atoms, instances: eng.instances })
}

fn collect_positive(f: &Formula, body: &mut Vec<LAtom>, eqs: &mut Vec<(Arg, Arg, bool)>) {
    match f {
        Formula::Lit(a, true) => body.push(a.clone()),
        Formula::Eq(x, y, pos) => eqs.push((*x, *y, *pos)),
        Formula::And(parts) => {
            for p in parts {
                collect_positive(p, body, eqs);
            }
        }
        _ => {}
    }
}

impl Engine<'_, '_> {
    /// Asks the guard now (between facts of the fixpoint).
    fn check(&mut self) -> Result<(), GroundError> {
        self.guard.check(self.facts.len(), self.instances.len())
    }

    fn n_vars(&self, ri: usize) -> usize {
        self.lifted.actions[self.rules[ri].action as usize].var_types.len()
    }

    fn allowed(&self, action: u32, var: Var, obj: u32) -> bool {
        let types = &self.lifted.actions[action as usize].var_types[var as usize];
        types.iter().any(|t| self.lifted.in_type[t.0 as usize][obj as usize])
    }

    fn add_fact(&mut self, atom: GAtom) {
        if self.index.contains_key(&atom) {
            return;
        }
        let id = self.facts.len() as u32;
        self.by_pred[atom.0 as usize].push(id);
        for (pos, &obj) in atom.1.iter().enumerate() {
            self.by_arg.entry((atom.0, pos as u32, obj)).or_default().push(id);
        }
        self.index.insert(atom.clone(), id);
        self.facts.push(atom);
    }

    /// Binds the atom's variables to `args`; false if constants, repeated variables or types
    /// do not fit.
    fn unify(&self, ri: usize, atom: &LAtom, args: &[u32], binding: &mut [Option<u32>]) -> bool {
        if atom.args.len() != args.len() {
            return false;
        }
        let action = self.rules[ri].action;
        for (a, &obj) in atom.args.iter().zip(args) {
            match *a {
                Arg::Obj(o) => {
                    if o != obj {
                        return false;
                    }
                }
                Arg::Var(v) => match binding[v as usize] {
                    Some(b) if b != obj => return false,
                    Some(_) => {}
                    None => {
                        if !self.allowed(action, v, obj) {
                            return false;
                        }
                        binding[v as usize] = Some(obj);
                    }
                },
            }
        }
        true
    }

    fn join(
        &mut self,
        ri: usize,
        done: &mut [bool],
        binding: &mut Vec<Option<u32>>,
        limit: u32,
    ) -> Result<(), GroundError> {
        // The remaining atom with the most bound arguments goes next.
        let rule = &self.rules[ri];
        let mut best: Option<(usize, usize)> = None;
        for (bi, b) in rule.body.iter().enumerate() {
            if done[bi] {
                continue;
            }
            let bound = b
                .args
                .iter()
                .filter(|a| match a {
                    Arg::Obj(_) => true,
                    Arg::Var(v) => binding[*v as usize].is_some(),
                })
                .count();
            if best.is_none_or(|(_, n)| bound > n) {
                best = Some((bi, bound));
            }
        }
        let Some((bi, _)) = best else {
            return self.finish_binding(ri, binding);
        };
        let atom = rule.body[bi].clone();
        let mut key = None;
        for (pos, a) in atom.args.iter().enumerate() {
            let obj = match a {
                Arg::Obj(o) => Some(*o),
                Arg::Var(v) => binding[*v as usize],
            };
            if let Some(o) = obj {
                key = Some((atom.pred, pos as u32, o));
                break;
            }
        }
        let candidates: Vec<u32> = match key {
            Some(k) => self.by_arg.get(&k).cloned().unwrap_or_default(),
            None => self.by_pred[atom.pred as usize].clone(),
        };
        done[bi] = true;
        for fid in candidates {
            if fid > limit {
                break;
            }
            self.guard.tick(self.facts.len(), self.instances.len())?;
            let saved = binding.to_vec();
            let args = self.facts[fid as usize].1.clone();
            if self.unify(ri, &atom, &args, binding) {
                self.join(ri, done, binding, limit)?;
            }
            binding.copy_from_slice(&saved);
        }
        done[bi] = false;
        Ok(())
    }

    /// Enumerates the rule's variables not bound by its body over their types, checks its
    /// (in)equalities, and fires its head for every full binding.
    fn finish_binding(
        &mut self,
        ri: usize,
        binding: &mut [Option<u32>],
    ) -> Result<(), GroundError> {
        let lifted = self.lifted;
        let rule = &self.rules[ri];
        let action = rule.action;
        let free: Vec<Var> =
            rule.vars.iter().copied().filter(|v| binding[*v as usize].is_none()).collect();
        let var_types = &lifted.actions[action as usize].var_types;
        let domains: Vec<Vec<u32>> =
            free.iter().map(|&v| objects_of(lifted, &var_types[v as usize])).collect();
        let total = count(&domains);
        if total > MAX_ENUMERATION {
            return Err(GroundError::TooLarge {
                what: format!(
                    "action `{}` has {} parameters not constrained by any positive precondition, \
                     giving {total} combinations",
                    lifted.action_names[action as usize],
                    free.len()
                ),
            });
        }
        for_each_binding::<GroundError>(&free, &domains, binding, |binding| {
            self.fire(ri, binding);
            self.guard.tick(self.facts.len(), self.instances.len())?;
            Ok(ControlFlow::Continue(()))
        })?;
        Ok(())
    }

    fn value(binding: &[Option<u32>], a: Arg) -> Option<u32> {
        match a {
            Arg::Obj(o) => Some(o),
            Arg::Var(v) => binding[v as usize],
        }
    }

    fn fire(&mut self, ri: usize, binding: &[Option<u32>]) {
        let rule = &self.rules[ri];
        for &(x, y, pos) in &rule.eqs {
            if let (Some(a), Some(b)) = (Self::value(binding, x), Self::value(binding, y))
                && (a == b) != pos
            {
                return;
            }
        }
        match &rule.head {
            Head::Action { action, variant } => {
                let (action, variant) = (*action, *variant);
                let vars = &rule.vars;
                let inst = Instance {
                    action,
                    variant,
                    binding: vars.iter().map(|v| binding[*v as usize].unwrap_or(0)).collect(),
                };
                if self.seen_instances.contains(&inst) {
                    return;
                }
                self.seen_instances.insert(inst.clone());
                let n_params = self.lifted.actions[action as usize].n_params;
                let params: Vec<u32> = inst.binding[..n_params].to_vec();
                self.instances.push(inst);
                if let Some(pseudo) = self.applicable_pred[action as usize] {
                    self.add_fact((pseudo, params));
                }
                let direct = self.direct_effects[action as usize].clone();
                for atom in direct {
                    let args =
                        atom.args.iter().map(|a| Self::value(binding, *a).unwrap_or(0)).collect();
                    self.add_fact((atom.pred, args));
                }
            }
            Head::Atom(atom) => {
                let args: Vec<u32> =
                    atom.args.iter().map(|a| Self::value(binding, *a).unwrap_or(0)).collect();
                let pred = atom.pred;
                self.add_fact((pred, args));
            }
        }
    }
}
