//! Lowering a checked domain and problem to a lifted form for grounding: objects and types
//! as indices, conditions in negation normal form with numbered variables, action
//! preconditions split into disjunction-free variants, effects flattened to literals.

use pddl::ast::{
    Atom, BinaryOp, Condition, ConditionKind, Domain, Effect, EffectKind, InitEntry, NumExpr,
    NumericOp, Problem, Term, Typed,
};
use pddl::diagnostic::FileRole;
use pddl::types::{TypeId, TypeTable};
use pddl::{Name, Span};
use rustc_hash::FxHashMap;
use smol_str::SmolStr;

use super::GroundError;

/// A variable of an action (parameters first, then quantified variables).
pub(crate) type Var = u32;

/// An argument: a variable or an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Arg {
    Var(Var),
    Obj(u32),
}

/// A lifted atom over predicate indices.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct LAtom {
    pub(crate) pred: u32,
    pub(crate) args: Vec<Arg>,
}

/// A condition in negation normal form.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Formula {
    True,
    False,
    /// An atom, positive or negated.
    Lit(LAtom, bool),
    /// Equality of two arguments, or its negation.
    Eq(Arg, Arg, bool),
    And(Vec<Formula>),
    Or(Vec<Formula>),
    Exists(Vec<Var>, Box<Formula>),
    Forall(Vec<Var>, Box<Formula>),
}

/// One disjunct of an action's precondition: a conjunction over the action's parameters and
/// the existential variables hoisted into it.
#[derive(Clone, Debug)]
pub(crate) struct Variant {
    /// Variables this variant binds: the action's parameters, then hoisted ones.
    pub(crate) vars: Vec<Var>,
    /// The conjuncts (literals, equalities, and quantified or disjunctive parts).
    pub(crate) items: Vec<Formula>,
}

/// One effect literal, under its `forall` variables and `when` condition.
#[derive(Clone, Debug)]
pub(crate) struct EffectItem {
    pub(crate) vars: Vec<Var>,
    pub(crate) cond: Formula,
    pub(crate) atom: LAtom,
    pub(crate) add: bool,
}

/// A numeric expression for action costs.
#[derive(Clone, Debug)]
pub(crate) enum CostExpr {
    Number(f64),
    Fluent(u32, Vec<Arg>, Span),
    Binary(BinaryOp, Box<CostExpr>, Box<CostExpr>),
    Neg(Box<CostExpr>),
}

/// An action schema, lowered.
#[derive(Clone, Debug)]
pub(crate) struct LiftedAction {
    pub(crate) n_params: usize,
    pub(crate) var_types: Vec<Vec<TypeId>>,
    pub(crate) variants: Vec<Variant>,
    pub(crate) effects: Vec<EffectItem>,
    /// The `(increase (total-cost) ...)` amounts.
    pub(crate) cost: Vec<CostExpr>,
    /// Where the action's effect is (for cost errors).
    pub(crate) cost_span: Span,
}

/// A domain and problem, lowered.
pub(crate) struct Lifted {
    pub(crate) objects: Vec<SmolStr>,
    /// For each type, the objects that belong to it, ascending.
    pub(crate) type_objects: Vec<Vec<u32>>,
    /// For each type, membership of each object.
    pub(crate) in_type: Vec<Vec<bool>>,
    pub(crate) preds: Vec<(SmolStr, usize)>,
    pub(crate) function_names: Vec<SmolStr>,
    /// The actions, then one rule per `(:derived ...)` (from index `n_actions`).
    pub(crate) actions: Vec<LiftedAction>,
    pub(crate) action_names: Vec<SmolStr>,
    /// How many of `actions` are actions (the rest are derived predicates' rules).
    pub(crate) n_actions: usize,
    /// For each predicate, whether it is derived.
    pub(crate) derived: Vec<bool>,
    /// For each predicate, its stratum (derived ones are evaluated stratum by stratum).
    pub(crate) strata: Vec<u32>,
    pub(crate) init: Vec<(u32, Vec<u32>)>,
    pub(crate) init_values: FxHashMap<(u32, Vec<u32>), f64>,
    pub(crate) goal: Formula,
    /// Variables of the goal's quantifiers, with their types.
    pub(crate) goal_var_types: Vec<Vec<TypeId>>,
    pub(crate) use_costs: bool,
}

/// Strata of the predicates for derived rules `rules`: a rule's head is in a stratum at
/// least its positive derived body atoms' and above its negated ones'. `None` when no such
/// numbering exists (a predicate depends on its own negation).
fn stratify(rules: &[LiftedAction], derived: &[bool], n_preds: usize) -> Option<Vec<u32>> {
    let mut stratum = vec![0u32; n_preds];
    let mut deps: Vec<(u32, u32, bool)> = Vec::new(); // (head, body pred, negated)
    for r in rules {
        let Some(head) = r.effects.first().map(|e| e.atom.pred) else { continue };
        for v in &r.variants {
            for f in &v.items {
                literals(f, &mut |p, pos| {
                    if derived[p as usize] {
                        deps.push((head, p, !pos));
                    }
                });
            }
        }
    }
    deps.sort_unstable();
    deps.dedup();
    for _ in 0..=n_preds {
        let mut changed = false;
        for &(h, b, neg) in &deps {
            let need = stratum[b as usize] + u32::from(neg);
            if stratum[h as usize] < need {
                stratum[h as usize] = need;
                changed = true;
            }
        }
        if !changed {
            return Some(stratum);
        }
        if stratum.iter().any(|&s| s as usize > n_preds) {
            return None;
        }
    }
    None
}

/// Calls `f(predicate, positive)` for every literal of a formula in negation normal form.
fn literals(f: &Formula, out: &mut impl FnMut(u32, bool)) {
    match f {
        Formula::Lit(a, pos) => out(a.pred, *pos),
        Formula::And(ps) | Formula::Or(ps) => ps.iter().for_each(|p| literals(p, out)),
        Formula::Exists(_, b) | Formula::Forall(_, b) => literals(b, out),
        Formula::True | Formula::False | Formula::Eq(..) => {}
    }
}

/// Maximum number of precondition variants per action before giving up on splitting.
const MAX_VARIANTS: usize = 256;

struct Lowering<'a> {
    types: &'a TypeTable,
    obj_index: FxHashMap<SmolStr, u32>,
    pred_index: FxHashMap<SmolStr, u32>,
    func_index: FxHashMap<SmolStr, u32>,
    var_types: Vec<Vec<TypeId>>,
    scope: Vec<(SmolStr, Var)>,
    file: FileRole,
}

pub(crate) fn lower(domain: &Domain, problem: &Problem) -> Result<Lifted, GroundError> {
    let types = TypeTable::new(domain);
    let mut objects: Vec<SmolStr> = Vec::new();
    let mut obj_types: Vec<Vec<TypeId>> = Vec::new();
    let mut obj_index: FxHashMap<SmolStr, u32> = FxHashMap::default();
    for o in domain.constants.iter().chain(&problem.objects) {
        let key = o.name.key();
        if obj_index.contains_key(&key) {
            continue;
        }
        obj_index.insert(key.clone(), objects.len() as u32);
        objects.push(key);
        obj_types.push(types.resolve(o.ty.as_ref()));
    }
    let n_types = types.len();
    let mut in_type = vec![vec![false; objects.len()]; n_types];
    for (t, members) in in_type.iter_mut().enumerate() {
        let t_id = TypeId(t as u32);
        for (obj, tys) in obj_types.iter().enumerate() {
            members[obj] = tys.iter().any(|&ot| types.is_subtype(ot, t_id));
        }
    }
    let type_objects: Vec<Vec<u32>> = in_type
        .iter()
        .map(|m| m.iter().enumerate().filter(|(_, b)| **b).map(|(i, _)| i as u32).collect())
        .collect();
    let mut pred_index = FxHashMap::default();
    let mut preds = Vec::new();
    for p in &domain.predicates {
        let key = p.name.key();
        if pred_index.contains_key(&key) {
            continue;
        }
        pred_index.insert(key.clone(), preds.len() as u32);
        preds.push((key, p.params.len()));
    }
    let mut func_index = FxHashMap::default();
    let mut function_names = Vec::new();
    for f in &domain.functions {
        let key = f.name.key();
        if !func_index.contains_key(&key) {
            func_index.insert(key.clone(), function_names.len() as u32);
            function_names.push(key);
        }
    }
    let use_costs = problem.metric.as_ref().is_some_and(
        |m| matches!(&m.expr, NumExpr::Fluent(a) if a.pred.is("total-cost") && a.args.is_empty()),
    );
    if let Some(m) = &problem.metric {
        if !use_costs {
            return Err(GroundError::Unsupported {
                feature: "metrics other than `(total-cost)`".into(),
                file: FileRole::Problem,
                span: m.span,
            });
        }
        if m.direction == pddl::ast::Optimization::Maximize {
            return Err(GroundError::Unsupported {
                feature: "maximising `(total-cost)`".into(),
                file: FileRole::Problem,
                span: m.span,
            });
        }
    }
    let mut low = Lowering {
        types: &types,
        obj_index,
        pred_index,
        func_index,
        var_types: Vec::new(),
        scope: Vec::new(),
        file: FileRole::Domain,
    };
    let mut actions = Vec::new();
    let mut action_names = Vec::new();
    for a in &domain.actions {
        action_names.push(a.name.key());
        actions.push(low.action(a)?);
    }
    // Derived predicates' rules, after the actions: each an action whose parameters are the
    // head's, whose precondition is the body and whose one effect adds the head.
    let n_actions = actions.len();
    let mut derived = vec![false; preds.len()];
    for d in &domain.derived {
        let pred = low.pred(&d.name)?;
        derived[pred as usize] = true;
        action_names.push(d.name.key());
        actions.push(low.derived_rule(d, pred)?);
    }
    let strata = stratify(&actions[n_actions..], &derived, preds.len()).ok_or_else(|| {
        GroundError::Unsupported {
            feature: "derived predicates that depend on their own negation (not stratifiable)"
                .into(),
            file: FileRole::Domain,
            span: domain.derived.first().map_or(Span::at(0), |d| d.span),
        }
    })?;
    low.file = FileRole::Problem;
    let mut init = Vec::new();
    let mut init_values = FxHashMap::default();
    for e in &problem.init {
        match e {
            InitEntry::Atom(a) => {
                let pred = low.pred(&a.pred)?;
                let args = a.args.iter().map(|t| low.object(t)).collect::<Result<Vec<_>, _>>()?;
                init.push((pred, args));
            }
            InitEntry::Assign(f, NumExpr::Number(v, _), _) => {
                let Some(&func) = low.func_index.get(&f.pred.key()) else {
                    return Err(unresolved("function", &f.pred, FileRole::Problem));
                };
                let args = f.args.iter().map(|t| low.object(t)).collect::<Result<Vec<_>, _>>()?;
                init_values.insert((func, args), *v);
            }
            InitEntry::Not(..) => {}
            InitEntry::Assign(_, _, span) | InitEntry::Error(span) => {
                return Err(GroundError::Unresolved {
                    what: "an unreadable initial fact".into(),
                    file: FileRole::Problem,
                    span: *span,
                });
            }
        }
    }
    low.var_types.clear();
    low.scope.clear();
    let goal = match &problem.goal {
        Some(g) => low.formula(g, true)?,
        None => Formula::True,
    };
    let goal_var_types = std::mem::take(&mut low.var_types);
    drop(low);
    Ok(Lifted {
        objects,
        type_objects,
        in_type,
        preds,
        function_names,
        actions,
        action_names,
        n_actions,
        derived,
        strata,
        init,
        init_values,
        goal: simplify(goal),
        goal_var_types,
        use_costs,
    })
}

fn unresolved(what: &str, name: &Name, file: FileRole) -> GroundError {
    GroundError::Unresolved { what: format!("{what} `{name}`"), file, span: name.span }
}

impl Lowering<'_> {
    fn pred(&self, name: &Name) -> Result<u32, GroundError> {
        self.pred_index
            .get(&name.key())
            .copied()
            .ok_or_else(|| unresolved("predicate", name, self.file))
    }

    fn object(&self, t: &Term) -> Result<u32, GroundError> {
        match t {
            Term::Const(n) => self
                .obj_index
                .get(&n.key())
                .copied()
                .ok_or_else(|| unresolved("object", n, self.file)),
            Term::Var(n) => Err(unresolved("variable", n, self.file)),
        }
    }

    fn arg(&self, t: &Term) -> Result<Arg, GroundError> {
        match t {
            Term::Var(n) => {
                let key = n.key();
                self.scope
                    .iter()
                    .rev()
                    .find(|(k, _)| *k == key)
                    .map(|(_, v)| Arg::Var(*v))
                    .ok_or_else(|| unresolved("variable", n, self.file))
            }
            Term::Const(_) => self.object(t).map(Arg::Obj),
        }
    }

    fn atom(&self, a: &Atom) -> Result<LAtom, GroundError> {
        let pred = self.pred(&a.pred)?;
        let args = a.args.iter().map(|t| self.arg(t)).collect::<Result<Vec<_>, _>>()?;
        Ok(LAtom { pred, args })
    }

    fn bind(&mut self, vars: &[Typed]) -> Vec<Var> {
        let mut out = Vec::with_capacity(vars.len());
        for v in vars {
            let id = self.var_types.len() as Var;
            self.var_types.push(self.types.resolve(v.ty.as_ref()));
            self.scope.push((v.name.key(), id));
            out.push(id);
        }
        out
    }

    fn action(&mut self, a: &pddl::ast::Action) -> Result<LiftedAction, GroundError> {
        self.var_types.clear();
        self.scope.clear();
        let params = self.bind(&a.params);
        let pre = match &a.precondition {
            Some(c) => simplify(self.formula(c, true)?),
            None => Formula::True,
        };
        let mut effects = Vec::new();
        let mut cost = Vec::new();
        if let Some(e) = &a.effect {
            self.effect(e, &[], &Formula::True, &mut effects, &mut cost)?;
        }
        let variants = split_variants(&pre, &params);
        Ok(LiftedAction {
            n_params: params.len(),
            var_types: std::mem::take(&mut self.var_types),
            variants,
            effects,
            cost,
            cost_span: a.effect.as_ref().map_or(a.span, |e| e.span),
        })
    }

    /// A derived predicate's rule as an action adding its head.
    fn derived_rule(
        &mut self,
        d: &pddl::ast::Derived,
        pred: u32,
    ) -> Result<LiftedAction, GroundError> {
        self.var_types.clear();
        self.scope.clear();
        let params = self.bind(&d.params);
        let body = simplify(self.formula(&d.body, true)?);
        let head = LAtom { pred, args: params.iter().map(|&v| Arg::Var(v)).collect() };
        let variants = split_variants(&body, &params);
        Ok(LiftedAction {
            n_params: params.len(),
            var_types: std::mem::take(&mut self.var_types),
            variants,
            effects: vec![EffectItem {
                vars: Vec::new(),
                cond: Formula::True,
                atom: head,
                add: true,
            }],
            cost: Vec::new(),
            cost_span: d.span,
        })
    }

    /// Lowers a condition to negation normal form (`positive == false` negates it).
    fn formula(&mut self, c: &Condition, positive: bool) -> Result<Formula, GroundError> {
        Ok(match &c.kind {
            ConditionKind::Atom(a) => Formula::Lit(self.atom(a)?, positive),
            ConditionKind::Equal(a, b) => Formula::Eq(self.arg(a)?, self.arg(b)?, positive),
            ConditionKind::Not(inner) => self.formula(inner, !positive)?,
            ConditionKind::And(parts) | ConditionKind::Or(parts) => {
                let lowered = parts
                    .iter()
                    .map(|p| self.formula(p, positive))
                    .collect::<Result<Vec<_>, _>>()?;
                let is_and = matches!(c.kind, ConditionKind::And(_));
                if is_and == positive { Formula::And(lowered) } else { Formula::Or(lowered) }
            }
            ConditionKind::Imply(a, b) => {
                let na = self.formula(a, !positive)?;
                let pb = self.formula(b, positive)?;
                if positive { Formula::Or(vec![na, pb]) } else { Formula::And(vec![na, pb]) }
            }
            ConditionKind::Exists(vars, body) | ConditionKind::Forall(vars, body) => {
                let mark = self.scope.len();
                let vs = self.bind(vars);
                let inner = self.formula(body, positive)?;
                self.scope.truncate(mark);
                let is_exists = matches!(c.kind, ConditionKind::Exists(..));
                if is_exists == positive {
                    Formula::Exists(vs, Box::new(inner))
                } else {
                    Formula::Forall(vs, Box::new(inner))
                }
            }
            ConditionKind::Compare(..) => {
                return Err(GroundError::Unsupported {
                    feature: "numeric conditions".into(),
                    file: self.file,
                    span: c.span,
                });
            }
            ConditionKind::Error => {
                return Err(GroundError::Unresolved {
                    what: "an unreadable condition".into(),
                    file: self.file,
                    span: c.span,
                });
            }
        })
    }

    fn effect(
        &mut self,
        e: &Effect,
        vars: &[Var],
        cond: &Formula,
        out: &mut Vec<EffectItem>,
        cost: &mut Vec<CostExpr>,
    ) -> Result<(), GroundError> {
        match &e.kind {
            EffectKind::And(parts) => {
                for p in parts {
                    self.effect(p, vars, cond, out, cost)?;
                }
            }
            EffectKind::Add(a) | EffectKind::Delete(a) => {
                let atom = self.atom(a)?;
                let add = matches!(e.kind, EffectKind::Add(_));
                out.push(EffectItem { vars: vars.to_vec(), cond: cond.clone(), atom, add });
            }
            EffectKind::Forall(vs, body) => {
                let mark = self.scope.len();
                let mut all = vars.to_vec();
                all.extend(self.bind(vs));
                self.effect(body, &all, cond, out, cost)?;
                self.scope.truncate(mark);
            }
            EffectKind::When(c, body) => {
                let inner = self.formula(c, true)?;
                let both = simplify(Formula::And(vec![cond.clone(), inner]));
                self.effect(body, vars, &both, out, cost)?;
            }
            EffectKind::Numeric(op, target, value) => {
                if !target.pred.is("total-cost") {
                    return Err(GroundError::Unsupported {
                        feature: format!(
                            "numeric effects on `{}` (only `(total-cost)` is supported)",
                            target.pred
                        ),
                        file: FileRole::Domain,
                        span: e.span,
                    });
                }
                if *op != NumericOp::Increase || !vars.is_empty() || *cond != Formula::True {
                    return Err(GroundError::Unsupported {
                        feature: "`(total-cost)` changes other than an unconditional `increase`"
                            .into(),
                        file: FileRole::Domain,
                        span: e.span,
                    });
                }
                cost.push(self.cost_expr(value)?);
            }
            EffectKind::Error => {
                return Err(GroundError::Unresolved {
                    what: "an unreadable effect".into(),
                    file: FileRole::Domain,
                    span: e.span,
                });
            }
        }
        Ok(())
    }

    fn cost_expr(&self, e: &NumExpr) -> Result<CostExpr, GroundError> {
        Ok(match e {
            NumExpr::Number(v, _) => CostExpr::Number(*v),
            NumExpr::Fluent(a) => {
                let Some(&f) = self.func_index.get(&a.pred.key()) else {
                    return Err(unresolved("function", &a.pred, FileRole::Domain));
                };
                let args = a.args.iter().map(|t| self.arg(t)).collect::<Result<Vec<_>, _>>()?;
                CostExpr::Fluent(f, args, a.span)
            }
            NumExpr::Binary(op, a, b, _) => {
                CostExpr::Binary(*op, Box::new(self.cost_expr(a)?), Box::new(self.cost_expr(b)?))
            }
            NumExpr::Neg(a, _) => CostExpr::Neg(Box::new(self.cost_expr(a)?)),
            NumExpr::Error(span) => {
                return Err(GroundError::Unresolved {
                    what: "an unreadable numeric expression".into(),
                    file: FileRole::Domain,
                    span: *span,
                });
            }
        })
    }
}

/// Flattens nested conjunctions and disjunctions and folds constants.
pub(crate) fn simplify(f: Formula) -> Formula {
    match f {
        Formula::And(parts) => {
            let mut out = Vec::with_capacity(parts.len());
            for p in parts {
                match simplify(p) {
                    Formula::True => {}
                    Formula::False => return Formula::False,
                    Formula::And(inner) => out.extend(inner),
                    other => out.push(other),
                }
            }
            match out.len() {
                0 => Formula::True,
                1 => out.pop().unwrap_or(Formula::True),
                _ => Formula::And(out),
            }
        }
        Formula::Or(parts) => {
            let mut out = Vec::with_capacity(parts.len());
            for p in parts {
                match simplify(p) {
                    Formula::False => {}
                    Formula::True => return Formula::True,
                    Formula::Or(inner) => out.extend(inner),
                    other => out.push(other),
                }
            }
            match out.len() {
                0 => Formula::False,
                1 => out.pop().unwrap_or(Formula::False),
                _ => Formula::Or(out),
            }
        }
        Formula::Exists(vs, body) => match simplify(*body) {
            b @ (Formula::True | Formula::False) if vs.is_empty() => b,
            b => Formula::Exists(vs, Box::new(b)),
        },
        Formula::Forall(vs, body) => match simplify(*body) {
            Formula::True => Formula::True,
            b => Formula::Forall(vs, Box::new(b)),
        },
        Formula::Eq(Arg::Obj(a), Arg::Obj(b), pos) => {
            if (a == b) == pos {
                Formula::True
            } else {
                Formula::False
            }
        }
        Formula::Eq(Arg::Var(a), Arg::Var(b), pos) if a == b => {
            if pos {
                Formula::True
            } else {
                Formula::False
            }
        }
        other => other,
    }
}

/// Splits a precondition into disjunction-free variants (distributing conjunctions over
/// disjunctions and hoisting top-level existentials), unless that makes too many.
fn split_variants(pre: &Formula, params: &[Var]) -> Vec<Variant> {
    match dnf_top(pre) {
        Some(disjuncts) => disjuncts
            .into_iter()
            .map(|(hoisted, items)| {
                let mut vars = params.to_vec();
                vars.extend(hoisted);
                Variant { vars, items }
            })
            .collect(),
        None => vec![Variant { vars: params.to_vec(), items: vec![pre.clone()] }],
    }
}

type Disjunct = (Vec<Var>, Vec<Formula>);

fn dnf_top(f: &Formula) -> Option<Vec<Disjunct>> {
    Some(match f {
        Formula::True => vec![(Vec::new(), Vec::new())],
        Formula::False => Vec::new(),
        Formula::And(parts) => {
            let mut acc: Vec<Disjunct> = vec![(Vec::new(), Vec::new())];
            for p in parts {
                let sub = dnf_top(p)?;
                if acc.len() * sub.len() > MAX_VARIANTS {
                    return None;
                }
                let mut next = Vec::with_capacity(acc.len() * sub.len());
                for (av, ai) in &acc {
                    for (sv, si) in &sub {
                        let mut v = av.clone();
                        v.extend(sv);
                        let mut i = ai.clone();
                        i.extend(si.iter().cloned());
                        next.push((v, i));
                    }
                }
                acc = next;
            }
            acc
        }
        Formula::Or(parts) => {
            let mut acc = Vec::new();
            for p in parts {
                acc.extend(dnf_top(p)?);
                if acc.len() > MAX_VARIANTS {
                    return None;
                }
            }
            acc
        }
        Formula::Exists(vs, body) => {
            let mut sub = dnf_top(body)?;
            for (v, _) in &mut sub {
                v.splice(0..0, vs.iter().copied());
            }
            sub
        }
        other => vec![(Vec::new(), vec![other.clone()])],
    })
}
