//! Plan validation on the lifted task, independent of grounding: simulate the plan from the
//! initial state with PDDL's semantics (negation, equality, quantifiers, conditional effects
//! evaluated before any change, deletes before adds, action costs) and report the first
//! inapplicable step with exactly which literals are false, or the unmet goal literals.
//! Replaces VAL for the project.

use pddl::ast::{
    Atom, Condition, ConditionKind, Domain, Effect, EffectKind, InitEntry, NumExpr, Problem, Term,
};
use pddl::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location};
use pddl::span::LineIndex;
use pddl::types::{TypeId, TypeTable};
use pddl::{Plan, Texts};
use rustc_hash::{FxHashMap, FxHashSet};
use serde::Serialize;
use smol_str::SmolStr;

/// Why a plan is invalid.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// A step names an unknown action or object, has the wrong arity or a wrong type.
    Malformed,
    /// Step `step` (1-based) is not applicable.
    Precondition {
        /// The step, from 1.
        step: usize,
        /// The step as written, e.g. `(move kitchen lab)`.
        action: String,
        /// The literals that would have to change, e.g. `(connected kitchen lab)` (false but
        /// required) or `(not (holding cup))` (true but required false).
        unsatisfied: Vec<String>,
    },
    /// A step's effects cannot be computed (e.g. an action cost with no value).
    Effect {
        /// The step, from 1.
        step: usize,
        /// What went wrong.
        message: String,
    },
    /// The plan ends without reaching the goal.
    Goal {
        /// The goal literals that do not hold at the end.
        unsatisfied: Vec<String>,
    },
}

/// The outcome of validating a plan.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    /// Whether the plan is valid.
    pub valid: bool,
    /// Steps applied before stopping (all of them if the plan is valid).
    pub steps_applied: usize,
    /// The plan's cost: the sum of `(total-cost)` increases if the problem minimises it,
    /// else the number of steps.
    pub cost: f64,
    /// Why the plan is invalid, if it is.
    pub failure: Option<Failure>,
    /// The failure as diagnostics (with the plan-format errors, if any).
    pub diagnostics: Vec<Diagnostic>,
}

type GAtom = (u32, Vec<u32>);

/// Variables bound so far: name and object, innermost last.
type Env = Vec<(SmolStr, u32)>;

struct World {
    types: TypeTable,
    objects: Vec<SmolStr>,
    obj_index: FxHashMap<SmolStr, u32>,
    obj_types: Vec<Vec<TypeId>>,
    pred_index: FxHashMap<SmolStr, u32>,
    pred_names: Vec<SmolStr>,
    func_values: FxHashMap<(SmolStr, Vec<u32>), f64>,
    use_costs: bool,
    /// Derived predicates' rules, in the order of their strata.
    rules: Vec<pddl::ast::Derived>,
    /// For each predicate, whether it is derived.
    derived: Vec<bool>,
}

/// Validates `plan` for `problem` in `domain`. The domain and problem must be free of errors
/// (see [`pddl::analyze`]); the plan's own defects are reported here.
pub fn validate(domain: &Domain, problem: &Problem, plan: &Plan, texts: Texts<'_>) -> Validation {
    let mut diagnostics = pddl::check_plan(domain, problem, plan, texts);
    if pddl::has_errors(&diagnostics) {
        return Validation {
            valid: false,
            steps_applied: 0,
            cost: 0.0,
            failure: Some(Failure::Malformed),
            diagnostics,
        };
    }
    let world = World::new(domain, problem);
    let mut state: FxHashSet<GAtom> = FxHashSet::default();
    for a in problem.init_atoms() {
        if let Some(g) = world.ground_atom(a, &[]) {
            state.insert(g);
        }
    }
    world.derive(&mut state);
    let plan_lines = LineIndex::new(texts.plan);
    let domain_lines = LineIndex::new(texts.domain);
    let mut cost = 0.0;
    for (i, step) in plan.steps.iter().enumerate() {
        let n = i + 1;
        let Some(action) = domain.actions.iter().find(|a| a.name == step.action) else {
            // check_plan reported it; unreachable in practice.
            return invalid(Failure::Malformed, i, cost, diagnostics);
        };
        let mut env: Vec<(SmolStr, u32)> = Vec::new();
        for (p, arg) in action.params.iter().zip(&step.args) {
            let Some(&o) = world.obj_index.get(&arg.key()) else {
                return invalid(Failure::Malformed, i, cost, diagnostics);
            };
            env.push((p.name.key(), o));
        }
        let step_text = pddl::plan::step_text(step);
        if let Some(pre) = &action.precondition
            && !world.holds(pre, &mut env, &state)
        {
            let mut unsatisfied = Vec::new();
            world.explain(pre, &mut env, &state, true, &mut unsatisfied);
            let mut d = Diagnostic::error(
                DiagnosticKind::PreconditionFalse,
                Location::new(FileRole::Plan, &plan_lines, step.span),
                format!(
                    "step {n}: `{step_text}` is not applicable: its precondition does not hold"
                ),
            );
            for u in &unsatisfied {
                d.hints.push(format!("needed: {u}"));
            }
            let about = world.facts_about(&state, env.iter().map(|(_, o)| *o).collect());
            if !about.is_empty() {
                d.hints
                    .push(format!("true before step {n} about its arguments: {}", about.join(" ")));
            }
            d = d.with_note(
                Location::new(FileRole::Domain, &domain_lines, pre.span),
                format!("the precondition of `{}`", action.name),
            );
            diagnostics.push(d);
            let failure = Failure::Precondition { step: n, action: step_text, unsatisfied };
            return invalid(failure, i, cost, diagnostics);
        }
        let mut adds = Vec::new();
        let mut dels = Vec::new();
        let mut step_cost = 0.0;
        if let Some(eff) = &action.effect
            && let Err(message) =
                world.effects(eff, &mut env, &state, &mut adds, &mut dels, &mut step_cost)
        {
            let d = Diagnostic::error(
                DiagnosticKind::InvalidEffect,
                Location::new(FileRole::Plan, &plan_lines, step.span),
                format!("step {n}: `{step_text}`: {message}"),
            );
            diagnostics.push(d);
            return invalid(Failure::Effect { step: n, message }, i, cost, diagnostics);
        }
        for d in &dels {
            state.remove(d);
        }
        for a in adds {
            state.insert(a);
        }
        world.derive(&mut state);
        cost += if world.use_costs { step_cost } else { 1.0 };
    }
    if let Some(goal) = &problem.goal {
        let mut env = Vec::new();
        if !world.holds(goal, &mut env, &state) {
            let mut unsatisfied = Vec::new();
            world.explain(goal, &mut env, &state, true, &mut unsatisfied);
            let problem_lines = LineIndex::new(texts.problem);
            let mut d = Diagnostic::error(
                DiagnosticKind::GoalUnmet,
                Location::new(FileRole::Problem, &problem_lines, goal.span),
                format!("after all {} steps of the plan, the goal does not hold", plan.steps.len()),
            );
            for u in &unsatisfied {
                d.hints.push(format!("unmet: {u}"));
            }
            diagnostics.push(d);
            let n = plan.steps.len();
            return invalid(Failure::Goal { unsatisfied }, n, cost, diagnostics);
        }
    }
    Validation { valid: true, steps_applied: plan.steps.len(), cost, failure: None, diagnostics }
}

/// The state before one plan step, and what the step did to it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepTrace {
    /// The atoms true before the step, sorted.
    pub before: Vec<String>,
    /// The atoms the step made true (none if it was not applicable).
    pub added: Vec<String>,
    /// The atoms the step made false.
    pub deleted: Vec<String>,
    /// The precondition literals that were false (empty: the step was applicable).
    pub unsatisfied: Vec<String>,
}

/// A plan simulated step by step, for showing the state at any step: each applied step's
/// state and change, the first inapplicable step's false preconditions (the trace stops
/// there), and every top-level goal literal with whether it holds at the end.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Trace {
    /// One entry per step simulated (the last is the failing one, if any).
    pub steps: Vec<StepTrace>,
    /// The atoms true after the last applied step, sorted.
    pub end: Vec<String>,
    /// The goal's top-level literals and whether each holds at the end.
    pub goals: Vec<(String, bool)>,
}

/// Simulates `plan` like [`validate`] and keeps every state. The domain and problem must be
/// free of errors; a malformed step (unknown action or object) ends the trace before it.
pub fn trace(domain: &Domain, problem: &Problem, plan: &Plan) -> Trace {
    let world = World::new(domain, problem);
    let mut state: FxHashSet<GAtom> = FxHashSet::default();
    for a in problem.init_atoms() {
        if let Some(g) = world.ground_atom(a, &[]) {
            state.insert(g);
        }
    }
    world.derive(&mut state);
    let sorted = |state: &FxHashSet<GAtom>| {
        let mut v: Vec<String> = state.iter().map(|g| world.show(g)).collect();
        v.sort();
        v
    };
    let mut out = Trace::default();
    for step in &plan.steps {
        let Some(action) = domain.actions.iter().find(|a| a.name == step.action) else { break };
        let mut env: Env = Vec::new();
        let mut known = true;
        for (p, arg) in action.params.iter().zip(&step.args) {
            match world.obj_index.get(&arg.key()) {
                Some(&o) => env.push((p.name.key(), o)),
                None => known = false,
            }
        }
        if !known || action.params.len() != step.args.len() {
            break;
        }
        let mut entry = StepTrace {
            before: sorted(&state),
            added: Vec::new(),
            deleted: Vec::new(),
            unsatisfied: Vec::new(),
        };
        if let Some(pre) = &action.precondition
            && !world.holds(pre, &mut env, &state)
        {
            world.explain(pre, &mut env, &state, true, &mut entry.unsatisfied);
            out.steps.push(entry);
            break;
        }
        let (mut adds, mut dels, mut cost) = (Vec::new(), Vec::new(), 0.0);
        if let Some(eff) = &action.effect
            && world.effects(eff, &mut env, &state, &mut adds, &mut dels, &mut cost).is_err()
        {
            out.steps.push(entry);
            break;
        }
        let before = state.clone();
        for d in &dels {
            state.remove(d);
        }
        state.extend(adds);
        world.derive(&mut state);
        entry.added = state.difference(&before).map(|g| world.show(g)).collect();
        entry.deleted = before.difference(&state).map(|g| world.show(g)).collect();
        entry.added.sort();
        entry.deleted.sort();
        out.steps.push(entry);
    }
    out.end = sorted(&state);
    if let Some(goal) = &problem.goal {
        let parts: Vec<&Condition> = match &goal.kind {
            ConditionKind::And(parts) => parts.iter().collect(),
            _ => vec![goal],
        };
        for part in parts {
            let mut env = Vec::new();
            let holds = world.holds(part, &mut env, &state);
            out.goals.push((pddl::printer::print_condition(part), holds));
        }
    }
    out
}

/// The rules of derived predicates ordered by stratum: a rule comes after the rules of the
/// derived predicates its body needs false (and with those it needs true). Rules that cannot
/// be stratified keep their order (the grounder rejects them).
fn stratified(
    rules: &[pddl::ast::Derived],
    pred_index: &FxHashMap<SmolStr, u32>,
    derived: &[bool],
) -> Vec<pddl::ast::Derived> {
    fn walk(c: &Condition, pos: bool, out: &mut Vec<(SmolStr, bool)>) {
        match &c.kind {
            ConditionKind::Atom(a) => out.push((a.pred.key(), pos)),
            ConditionKind::Not(inner) => walk(inner, !pos, out),
            ConditionKind::And(ps) | ConditionKind::Or(ps) => {
                ps.iter().for_each(|p| walk(p, pos, out));
            }
            ConditionKind::Imply(a, b) => {
                walk(a, !pos, out);
                walk(b, pos, out);
            }
            ConditionKind::Exists(_, b) | ConditionKind::Forall(_, b) => walk(b, pos, out),
            ConditionKind::Equal(..) | ConditionKind::Compare(..) | ConditionKind::Error => {}
        }
    }
    let n = derived.len();
    let mut stratum = vec![0usize; n];
    let mut deps: Vec<(usize, usize, bool)> = Vec::new();
    for r in rules {
        let Some(&h) = pred_index.get(&r.name.key()) else { continue };
        let mut lits = Vec::new();
        walk(&r.body, true, &mut lits);
        for (p, pos) in lits {
            if let Some(&b) = pred_index.get(&p)
                && derived[b as usize]
            {
                deps.push((h as usize, b as usize, !pos));
            }
        }
    }
    for _ in 0..=n {
        let mut changed = false;
        for &(h, b, neg) in &deps {
            let need = stratum[b] + usize::from(neg);
            if stratum[h] < need && need <= n {
                stratum[h] = need;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut out: Vec<pddl::ast::Derived> = rules.to_vec();
    out.sort_by_key(|r| pred_index.get(&r.name.key()).map_or(0, |&p| stratum[p as usize]));
    out
}

fn invalid(
    failure: Failure,
    applied: usize,
    cost: f64,
    diagnostics: Vec<Diagnostic>,
) -> Validation {
    Validation { valid: false, steps_applied: applied, cost, failure: Some(failure), diagnostics }
}

impl World {
    fn new(domain: &Domain, problem: &Problem) -> World {
        let types = TypeTable::new(domain);
        let mut objects = Vec::new();
        let mut obj_index = FxHashMap::default();
        let mut obj_types = Vec::new();
        for o in domain.constants.iter().chain(&problem.objects) {
            let key = o.name.key();
            if obj_index.contains_key(&key) {
                continue;
            }
            obj_index.insert(key.clone(), objects.len() as u32);
            objects.push(key);
            obj_types.push(types.resolve(o.ty.as_ref()));
        }
        let mut pred_index = FxHashMap::default();
        let mut pred_names = Vec::new();
        for p in &domain.predicates {
            let key = p.name.key();
            if !pred_index.contains_key(&key) {
                pred_index.insert(key.clone(), pred_names.len() as u32);
                pred_names.push(key);
            }
        }
        let mut func_values = FxHashMap::default();
        for e in &problem.init {
            if let InitEntry::Assign(f, NumExpr::Number(v, _), _) = e {
                let args: Option<Vec<u32>> =
                    f.args.iter().map(|t| obj_index.get(&t.name().key()).copied()).collect();
                if let Some(args) = args {
                    func_values.insert((f.pred.key(), args), *v);
                }
            }
        }
        let use_costs = problem.metric.as_ref().is_some_and(
            |m| matches!(&m.expr, NumExpr::Fluent(a) if a.pred.is("total-cost") && a.args.is_empty()),
        );
        let mut derived = vec![false; pred_names.len()];
        for d in &domain.derived {
            if let Some(&p) = pred_index.get(&d.name.key()) {
                derived[p as usize] = true;
            }
        }
        let rules = stratified(&domain.derived, &pred_index, &derived);
        World {
            types,
            objects,
            obj_index,
            obj_types,
            pred_index,
            pred_names,
            func_values,
            use_costs,
            rules,
            derived,
        }
    }

    /// Sets the derived atoms of `state` from its basic ones: none, then the rules stratum by
    /// stratum to a fixpoint (a stratum's rules need false only atoms of lower strata).
    fn derive(&self, state: &mut FxHashSet<GAtom>) {
        if self.rules.is_empty() {
            return;
        }
        state.retain(|g| !self.derived[g.0 as usize]);
        loop {
            let mut new: Vec<GAtom> = Vec::new();
            for rule in &self.rules {
                let Some(&pred) = self.pred_index.get(&rule.name.key()) else { continue };
                let mut env: Env = Vec::new();
                self.for_each_binding(&rule.params, &mut env, &mut |env| {
                    let args: Vec<u32> = env.iter().map(|(_, o)| *o).collect();
                    let head = (pred, args);
                    if !state.contains(&head) && self.holds(&rule.body, env, state) {
                        new.push(head);
                    }
                    true
                });
                if !new.is_empty() {
                    break; // Lower strata first: start again from the first rule.
                }
            }
            if new.is_empty() {
                return;
            }
            state.extend(new);
        }
    }

    fn term(&self, t: &Term, env: &[(SmolStr, u32)]) -> Option<u32> {
        match t {
            Term::Var(n) => {
                let key = n.key();
                env.iter().rev().find(|(k, _)| *k == key).map(|(_, o)| *o)
            }
            Term::Const(n) => self.obj_index.get(&n.key()).copied(),
        }
    }

    fn ground_atom(&self, a: &Atom, env: &[(SmolStr, u32)]) -> Option<GAtom> {
        let pred = *self.pred_index.get(&a.pred.key())?;
        let args = a.args.iter().map(|t| self.term(t, env)).collect::<Option<Vec<_>>>()?;
        Some((pred, args))
    }

    fn show(&self, g: &GAtom) -> String {
        let mut s = format!("({}", self.pred_names[g.0 as usize]);
        for &o in &g.1 {
            s.push(' ');
            s.push_str(&self.objects[o as usize]);
        }
        s.push(')');
        s
    }

    fn show_atom(&self, a: &Atom, env: &[(SmolStr, u32)]) -> String {
        match self.ground_atom(a, env) {
            Some(g) => self.show(&g),
            None => a.to_string(),
        }
    }

    fn objects_of(&self, ty: Option<&pddl::ast::TypeRef>) -> Vec<u32> {
        let want = self.types.resolve(ty);
        (0..self.objects.len() as u32)
            .filter(|&o| self.types.object_fits(&self.obj_types[o as usize], &want))
            .collect()
    }

    /// Calls `f` for each binding of `vars` over their types; stops when `f` returns false.
    fn for_each_binding(
        &self,
        vars: &[pddl::ast::Typed],
        env: &mut Env,
        f: &mut dyn FnMut(&mut Env) -> bool,
    ) -> bool {
        let Some((first, rest)) = vars.split_first() else { return f(env) };
        for o in self.objects_of(first.ty.as_ref()) {
            env.push((first.name.key(), o));
            let go_on = self.for_each_binding(rest, env, f);
            env.pop();
            if !go_on {
                return false;
            }
        }
        true
    }

    fn holds(&self, c: &Condition, env: &mut Env, state: &FxHashSet<GAtom>) -> bool {
        match &c.kind {
            ConditionKind::Atom(a) => self.ground_atom(a, env).is_some_and(|g| state.contains(&g)),
            ConditionKind::Equal(a, b) => {
                self.term(a, env).is_some() && self.term(a, env) == self.term(b, env)
            }
            ConditionKind::Not(inner) => !self.holds(inner, env, state),
            ConditionKind::And(parts) => parts.iter().all(|p| self.holds(p, env, state)),
            ConditionKind::Or(parts) => parts.iter().any(|p| self.holds(p, env, state)),
            ConditionKind::Imply(a, b) => !self.holds(a, env, state) || self.holds(b, env, state),
            ConditionKind::Exists(vars, body) => {
                let mut found = false;
                self.for_each_binding(vars, env, &mut |e| {
                    found = self.holds(body, e, state);
                    !found
                });
                found
            }
            ConditionKind::Forall(vars, body) => {
                self.for_each_binding(vars, env, &mut |e| self.holds(body, e, state))
            }
            // Numeric conditions are not supported by the planner either; the checker allows
            // them syntactically, the validator treats them as false.
            ConditionKind::Compare(..) | ConditionKind::Error => false,
        }
    }

    /// Appends why `c` does not have truth value `want`.
    fn explain(
        &self,
        c: &Condition,
        env: &mut Env,
        state: &FxHashSet<GAtom>,
        want: bool,
        out: &mut Vec<String>,
    ) {
        match &c.kind {
            ConditionKind::Atom(a) => {
                let s = self.show_atom(a, env);
                out.push(if want { s } else { format!("(not {s})") });
            }
            ConditionKind::Equal(a, b) => {
                let show = |t: &Term| {
                    self.term(t, env)
                        .map_or_else(|| t.to_string(), |o| self.objects[o as usize].to_string())
                };
                let s = format!("(= {} {})", show(a), show(b));
                out.push(if want { s } else { format!("(not {s})") });
            }
            ConditionKind::Not(inner) => self.explain(inner, env, state, !want, out),
            ConditionKind::And(parts) if want => {
                for p in parts {
                    if !self.holds(p, env, state) {
                        self.explain(p, env, state, true, out);
                    }
                }
            }
            ConditionKind::Or(parts) if !want => {
                for p in parts {
                    if self.holds(p, env, state) {
                        self.explain(p, env, state, false, out);
                    }
                }
            }
            ConditionKind::And(parts) | ConditionKind::Or(parts) => {
                // An `and` that must be false, or an `or` that must be true: every part fails.
                let mut reasons = Vec::new();
                for p in parts {
                    self.explain(p, env, state, want, &mut reasons);
                }
                let head = if matches!(c.kind, ConditionKind::Or(_)) {
                    "one of"
                } else {
                    "one of the negations"
                };
                out.push(format!("{head}: {}", reasons.join(" | ")));
            }
            ConditionKind::Imply(a, b) => {
                if want {
                    self.explain(b, env, state, true, out);
                } else {
                    self.explain(a, env, state, true, out);
                    self.explain(b, env, state, false, out);
                }
            }
            ConditionKind::Exists(vars, body) | ConditionKind::Forall(vars, body) => {
                let universal = matches!(c.kind, ConditionKind::Forall(..)) == want;
                if universal {
                    // Some binding makes the body fail: show the first.
                    let mut first: Option<(String, Vec<String>)> = None;
                    self.for_each_binding(vars, env, &mut |e| {
                        if self.holds(body, e, state) == want {
                            return true;
                        }
                        let mut reasons = Vec::new();
                        self.explain(body, e, state, want, &mut reasons);
                        let binding: Vec<String> = e[e.len() - vars.len()..]
                            .iter()
                            .map(|(k, o)| format!("?{k} = {}", self.objects[*o as usize]))
                            .collect();
                        first = Some((binding.join(", "), reasons));
                        false
                    });
                    if let Some((binding, reasons)) = first {
                        out.push(format!("for {binding}: {}", reasons.join(" ")));
                    }
                } else {
                    let vs: Vec<String> = vars.iter().map(|v| format!("?{}", v.name)).collect();
                    let what = if want { "satisfies" } else { "violates" };
                    let shown = self.substitute(body, env);
                    out.push(format!(
                        "no binding of {} {what} {}",
                        vs.join(" "),
                        pddl::printer::print_condition(&shown)
                    ));
                }
            }
            ConditionKind::Compare(..) => out.push("a numeric comparison (not supported)".into()),
            ConditionKind::Error => out.push("an unreadable condition".into()),
        }
    }

    /// `c` with the variables bound in `env` replaced by their objects (for messages).
    fn substitute(&self, c: &Condition, env: &Env) -> Condition {
        let term = |t: &Term| match t {
            Term::Var(n) => match env.iter().rev().find(|(k, _)| *k == n.key()) {
                Some((_, o)) => {
                    Term::Const(pddl::Name::new(self.objects[*o as usize].as_str(), n.span))
                }
                None => t.clone(),
            },
            Term::Const(_) => t.clone(),
        };
        let atom = |a: &Atom| Atom {
            pred: a.pred.clone(),
            args: a.args.iter().map(term).collect(),
            span: a.span,
        };
        let kind = match &c.kind {
            ConditionKind::Atom(a) => ConditionKind::Atom(atom(a)),
            ConditionKind::Equal(a, b) => ConditionKind::Equal(term(a), term(b)),
            ConditionKind::Not(i) => ConditionKind::Not(Box::new(self.substitute(i, env))),
            ConditionKind::And(ps) => {
                ConditionKind::And(ps.iter().map(|p| self.substitute(p, env)).collect())
            }
            ConditionKind::Or(ps) => {
                ConditionKind::Or(ps.iter().map(|p| self.substitute(p, env)).collect())
            }
            ConditionKind::Imply(a, b) => ConditionKind::Imply(
                Box::new(self.substitute(a, env)),
                Box::new(self.substitute(b, env)),
            ),
            // Quantified variables shadow: leave nested quantifiers as written.
            other => other.clone(),
        };
        Condition { kind, span: c.span }
    }

    #[allow(clippy::too_many_arguments)]
    fn effects(
        &self,
        e: &Effect,
        env: &mut Env,
        state: &FxHashSet<GAtom>,
        adds: &mut Vec<GAtom>,
        dels: &mut Vec<GAtom>,
        cost: &mut f64,
    ) -> Result<(), String> {
        match &e.kind {
            EffectKind::And(parts) => {
                for p in parts {
                    self.effects(p, env, state, adds, dels, cost)?;
                }
            }
            EffectKind::Add(a) | EffectKind::Delete(a) => {
                let g = self.ground_atom(a, env).ok_or_else(|| format!("cannot ground {a}"))?;
                if matches!(e.kind, EffectKind::Add(_)) { adds.push(g) } else { dels.push(g) }
            }
            EffectKind::Forall(vars, body) => {
                let mut result = Ok(());
                self.for_each_binding(vars, env, &mut |en| {
                    result = self.effects(body, en, state, adds, dels, cost);
                    result.is_ok()
                });
                result?;
            }
            EffectKind::When(c, body) => {
                if self.holds(c, env, state) {
                    self.effects(body, env, state, adds, dels, cost)?;
                }
            }
            EffectKind::Numeric(_, target, value) => {
                if target.pred.is("total-cost") {
                    *cost += self.number(value, env)?;
                } else {
                    return Err(format!("numeric effects on `{}` are not supported", target.pred));
                }
            }
            EffectKind::Error => return Err("an unreadable effect".into()),
        }
        Ok(())
    }

    fn number(&self, e: &NumExpr, env: &[(SmolStr, u32)]) -> Result<f64, String> {
        match e {
            NumExpr::Number(v, _) => Ok(*v),
            NumExpr::Fluent(a) => {
                let args = a.args.iter().map(|t| self.term(t, env)).collect::<Option<Vec<_>>>();
                let key = (a.pred.key(), args.unwrap_or_default());
                self.func_values.get(&key).copied().ok_or_else(|| {
                    let names: Vec<&str> =
                        key.1.iter().map(|&o| self.objects[o as usize].as_str()).collect();
                    format!("`({} {})` has no value in `(:init`", a.pred, names.join(" "))
                })
            }
            NumExpr::Binary(op, a, b, _) => {
                let (x, y) = (self.number(a, env)?, self.number(b, env)?);
                Ok(match op {
                    pddl::ast::BinaryOp::Add => x + y,
                    pddl::ast::BinaryOp::Sub => x - y,
                    pddl::ast::BinaryOp::Mul => x * y,
                    pddl::ast::BinaryOp::Div => x / y,
                })
            }
            NumExpr::Neg(a, _) => Ok(-self.number(a, env)?),
            NumExpr::Error(_) => Err("an unreadable number".into()),
        }
    }

    /// True facts that mention one of `objects` (at most 12, sorted).
    fn facts_about(&self, state: &FxHashSet<GAtom>, objects: Vec<u32>) -> Vec<String> {
        let mut out: Vec<String> = state
            .iter()
            .filter(|g| g.1.iter().any(|o| objects.contains(o)))
            .map(|g| self.show(g))
            .collect();
        out.sort();
        out.truncate(12);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain d) (:requirements :strips :negative-preconditions)
      (:predicates (at ?x) (holding ?x) (free))
      (:action pick :parameters (?x) :precondition (and (at ?x) (free))
        :effect (and (holding ?x) (not (at ?x)) (not (free))))
      (:action drop :parameters (?x) :precondition (holding ?x)
        :effect (and (at ?x) (free) (not (holding ?x)))))";
    const PROBLEM: &str = "(define (problem p) (:domain d) (:objects a b)
      (:init (at a) (at b) (free)) (:goal (and (holding b) (at a))))";

    fn trace_of(plan: &str) -> Trace {
        let a = pddl::analyze(pddl::Input { domain: DOMAIN, problem: Some(PROBLEM), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        trace(&a.domain, a.problem.as_ref().expect("a problem"), &pddl::parse_plan(plan).value)
    }

    #[test]
    fn every_state_and_change_is_kept_and_the_goals_are_told() {
        let t = trace_of("(pick a)\n(drop a)\n(pick b)\n");
        assert_eq!(t.steps.len(), 3);
        assert_eq!(t.steps[0].before, ["(at a)", "(at b)", "(free)"]);
        assert_eq!(t.steps[0].added, ["(holding a)"]);
        assert_eq!(t.steps[0].deleted, ["(at a)", "(free)"]);
        assert_eq!(t.steps[1].added, ["(at a)", "(free)"]);
        assert!(t.steps.iter().all(|s| s.unsatisfied.is_empty()));
        assert_eq!(t.end, ["(at a)", "(holding b)"]);
        assert_eq!(t.goals, [("(holding b)".to_owned(), true), ("(at a)".to_owned(), true)]);
    }

    #[test]
    fn the_trace_stops_at_an_inapplicable_step_with_its_false_preconditions() {
        let t = trace_of("(pick a)\n(pick b)\n(drop b)\n");
        assert_eq!(t.steps.len(), 2);
        assert_eq!(t.steps[1].unsatisfied, ["(free)"]);
        assert!(t.steps[1].added.is_empty() && t.steps[1].deleted.is_empty());
        assert_eq!(t.goals, [("(holding b)".to_owned(), false), ("(at a)".to_owned(), false)]);
    }

    #[test]
    fn an_unknown_step_ends_the_trace_before_it() {
        assert!(trace_of("(fly a)\n").steps.is_empty());
        assert!(trace_of("(pick c)\n").steps.is_empty());
    }
}
