//! PDDL text of the learned model: the domain (types, predicates with their meaning,
//! actions) and the problem (objects, initial state, goal).

use std::collections::BTreeSet;
use std::fmt::Write as _;

use crate::entity::Universe;
use crate::fact::{Fact, FactSet};
use crate::schema::{Condition, Effect, Pattern, PredTable, Schema, Term};
use crate::types::{OBJECT, TypeId};

/// Writes PDDL for one learned model.
pub(crate) struct Printer<'a> {
    universe: &'a Universe,
    table: &'a PredTable,
    schemas: &'a [Schema],
    slot_types: Vec<[TypeId; 2]>,
    used: BTreeSet<u16>,
    params: Vec<Vec<String>>,
    free: Vec<String>,
}

fn patterns_of(s: &Schema) -> Vec<Pattern> {
    let mut out = Vec::new();
    for c in &s.pre {
        match c {
            Condition::Lit { pattern, .. }
            | Condition::NoneOf { pattern, .. }
            | Condition::Some { pattern } => out.push(*pattern),
            Condition::Implies { antecedent, consequent, .. } => {
                out.push(*antecedent);
                out.push(*consequent);
            }
        }
    }
    for e in &s.eff {
        match e {
            Effect::Add(p) | Effect::Del(p) | Effect::DelAll { pattern: p, .. } => out.push(*p),
        }
    }
    out
}

/// Parameter names from the types' initials (`?i - item`), numbered where they repeat.
fn param_names(universe: &Universe, s: &Schema) -> Vec<String> {
    let initial = |t: TypeId| {
        universe
            .types
            .name(t)
            .chars()
            .find(|c| c.is_ascii_alphabetic())
            .unwrap_or('x')
            .to_ascii_lowercase()
    };
    let letters: Vec<char> = s.params.iter().map(|&t| initial(t)).collect();
    letters
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let same = letters.iter().filter(|d| *d == c).count();
            if same > 1 {
                let nth = letters[..=i].iter().filter(|d| *d == c).count();
                format!("?{c}{nth}")
            } else {
                format!("?{c}")
            }
        })
        .collect()
}

impl<'a> Printer<'a> {
    /// A printer for `schemas` whose problem mentions the atoms `facts`.
    pub(crate) fn new<'f>(
        universe: &'a Universe,
        table: &'a PredTable,
        schemas: &'a [Schema],
        facts: impl Iterator<Item = &'f Fact>,
    ) -> Printer<'a> {
        let types = &universe.types;
        let mut slots: Vec<[Option<TypeId>; 2]> = vec![[None; 2]; table.entries.len()];
        let mut used = BTreeSet::new();
        let widen = |slots: &mut Vec<[Option<TypeId>; 2]>, pred: u16, slot: usize, t: TypeId| {
            if let Some(s) = slots.get_mut(usize::from(pred)).and_then(|s| s.get_mut(slot)) {
                *s = Some(s.map_or(t, |x| types.lca(x, t)));
            }
        };
        for f in facts {
            used.insert(f.pred);
            let arity = table.get(f.pred).map_or(0, |e| e.arity).min(2);
            for slot in 0..arity {
                let t = universe.entities.get(usize::from(f.args[slot])).map_or(OBJECT, |e| e.ty);
                widen(&mut slots, f.pred, slot, t);
            }
        }
        for s in schemas {
            for p in patterns_of(s) {
                used.insert(p.pred);
                for (slot, t) in p.terms().iter().enumerate() {
                    if let Term::Param(i) = t {
                        widen(
                            &mut slots,
                            p.pred,
                            slot,
                            s.params.get(usize::from(*i)).copied().unwrap_or(OBJECT),
                        );
                    }
                }
            }
        }
        // In an implication, the consequent's quantified slot takes the antecedent's type.
        for s in schemas {
            for c in &s.pre {
                if let Condition::Implies { antecedent, consequent, .. } = c {
                    let free = |p: &Pattern| p.terms().iter().position(|t| *t == Term::Free);
                    if let (Some(a), Some(b)) = (free(antecedent), free(consequent)) {
                        let t = slots[usize::from(antecedent.pred)][a].unwrap_or(OBJECT);
                        widen(&mut slots, consequent.pred, b, t);
                    }
                }
            }
        }
        let slot_types = slots.iter().map(|s| s.map(|t| t.unwrap_or(OBJECT))).collect();
        let params: Vec<Vec<String>> = schemas.iter().map(|s| param_names(universe, s)).collect();
        let free = params
            .iter()
            .map(|names| {
                let mut z = "?z".to_string();
                while names.contains(&z) {
                    z.push('z');
                }
                z
            })
            .collect();
        Printer { universe, table, schemas, slot_types, used, params, free }
    }

    fn pred_name(&self, pred: u16) -> &str {
        self.table.get(pred).map_or("?", |e| e.name.as_str())
    }

    fn slot_type(&self, pred: u16, slot: usize) -> TypeId {
        self.slot_types.get(usize::from(pred)).and_then(|s| s.get(slot)).copied().unwrap_or(OBJECT)
    }

    fn lifted(&self, k: usize, p: &Pattern) -> String {
        let mut s = format!("({}", self.pred_name(p.pred));
        for t in p.terms() {
            s.push(' ');
            match t {
                Term::Param(i) => {
                    s.push_str(self.params[k].get(usize::from(*i)).map_or("?x", String::as_str))
                }
                Term::Free => s.push_str(&self.free[k]),
            }
        }
        s.push(')');
        s
    }

    fn quantifier(&self, k: usize, p: &Pattern) -> String {
        let slot = p.terms().iter().position(|t| *t == Term::Free).unwrap_or(0);
        format!("({} - {})", self.free[k], self.universe.types.name(self.slot_type(p.pred, slot)))
    }

    /// The parameters `except` lists whose type can be the quantified variable's.
    fn guards(&self, k: usize, p: &Pattern, except: &[u8]) -> Vec<String> {
        let slot = p.terms().iter().position(|t| *t == Term::Free).unwrap_or(0);
        let zt = self.slot_type(p.pred, slot);
        except
            .iter()
            .filter(|&&i| {
                self.schemas[k]
                    .params
                    .get(usize::from(i))
                    .is_some_and(|&t| self.universe.types.overlap(t, zt))
            })
            .filter_map(|&i| self.params[k].get(usize::from(i)))
            .map(|name| format!("(= {} {name})", self.free[k]))
            .collect()
    }

    /// A precondition of schema `k`.
    pub(crate) fn condition(&self, k: usize, c: &Condition) -> String {
        match c {
            Condition::Lit { positive: true, pattern } => self.lifted(k, pattern),
            Condition::Lit { positive: false, pattern } => {
                format!("(not {})", self.lifted(k, pattern))
            }
            Condition::NoneOf { pattern, except } => {
                let q = self.quantifier(k, pattern);
                let body = format!("(not {})", self.lifted(k, pattern));
                let guards = self.guards(k, pattern, except);
                if guards.is_empty() {
                    format!("(forall {q} {body})")
                } else {
                    format!("(forall {q} (or {} {body}))", guards.join(" "))
                }
            }
            Condition::Some { pattern } => {
                format!("(exists {} {})", self.quantifier(k, pattern), self.lifted(k, pattern))
            }
            Condition::Implies { antecedent, positive, consequent } => {
                let q = self.quantifier(k, antecedent);
                let then = if *positive {
                    self.lifted(k, consequent)
                } else {
                    format!("(not {})", self.lifted(k, consequent))
                };
                format!("(forall {q} (imply {} {then}))", self.lifted(k, antecedent))
            }
        }
    }

    /// An effect of schema `k`.
    pub(crate) fn effect(&self, k: usize, e: &Effect) -> String {
        match e {
            Effect::Add(p) => self.lifted(k, p),
            Effect::Del(p) => format!("(not {})", self.lifted(k, p)),
            Effect::DelAll { pattern, except } => {
                let q = self.quantifier(k, pattern);
                let body = format!("(not {})", self.lifted(k, pattern));
                let guards: Vec<String> = self
                    .guards(k, pattern, except)
                    .into_iter()
                    .map(|g| format!("(not {g})"))
                    .collect();
                match guards.len() {
                    0 => format!("(forall {q} {body})"),
                    1 => format!("(forall {q} (when {} {body}))", guards[0]),
                    _ => format!("(forall {q} (when (and {}) {body}))", guards.join(" ")),
                }
            }
        }
    }

    /// A ground atom.
    pub(crate) fn fact(&self, f: &Fact) -> String {
        let arity = self.table.get(f.pred).map_or(0, |e| e.arity).min(2);
        let mut s = format!("({}", self.pred_name(f.pred));
        for &a in &f.args[..arity] {
            s.push(' ');
            s.push_str(self.universe.name(usize::from(a)));
        }
        s.push(')');
        s
    }

    /// A ground literal.
    pub(crate) fn literal(&self, f: &Fact, value: bool) -> String {
        if value { self.fact(f) } else { format!("(not {})", self.fact(f)) }
    }

    /// The schema's parameter list, `?i - item ?s - surface`.
    pub(crate) fn parameters(&self, k: usize) -> Vec<String> {
        self.schemas[k]
            .params
            .iter()
            .zip(&self.params[k])
            .map(|(&t, n)| format!("{n} - {}", self.universe.types.name(t)))
            .collect()
    }

    fn requirements(&self, goal: &[(Fact, bool)]) -> Vec<&'static str> {
        let mut negative = goal.iter().any(|(_, v)| !v);
        let (mut universal, mut disjunctive, mut equality, mut conditional) =
            (false, false, false, false);
        let mut existential = false;
        for (k, s) in self.schemas.iter().enumerate() {
            for c in &s.pre {
                match c {
                    Condition::Lit { positive, .. } => negative |= !positive,
                    Condition::NoneOf { pattern, except } => {
                        negative = true;
                        universal = true;
                        if !self.guards(k, pattern, except).is_empty() {
                            disjunctive = true;
                            equality = true;
                        }
                    }
                    Condition::Some { .. } => existential = true,
                    Condition::Implies { positive, .. } => {
                        universal = true;
                        disjunctive = true;
                        negative |= !positive;
                    }
                }
            }
            for e in &s.eff {
                if let Effect::DelAll { pattern, except } = e {
                    conditional = true;
                    equality |= !self.guards(k, pattern, except).is_empty();
                }
            }
        }
        let mut out = vec![":typing"];
        for (on, name) in [
            (negative, ":negative-preconditions"),
            (disjunctive, ":disjunctive-preconditions"),
            (equality, ":equality"),
            (existential, ":existential-preconditions"),
            (universal, ":universal-preconditions"),
            (conditional, ":conditional-effects"),
        ] {
            if on {
                out.push(name);
            }
        }
        out
    }

    fn type_declarations(&self) -> String {
        let types = &self.universe.types;
        let mut used: BTreeSet<TypeId> = BTreeSet::new();
        let mark = |t: TypeId, used: &mut BTreeSet<TypeId>| {
            let mut x = Some(t);
            while let Some(y) = x {
                used.insert(y);
                x = types.parent(y);
            }
        };
        for e in &self.universe.entities {
            mark(e.ty, &mut used);
        }
        for s in self.schemas {
            for &t in &s.params {
                mark(t, &mut used);
            }
        }
        for p in &self.used {
            for &t in self.slot_types.get(usize::from(*p)).into_iter().flatten() {
                mark(t, &mut used);
            }
        }
        // Children grouped under their parent, the deepest groups first.
        let mut groups: Vec<String> = Vec::new();
        for parent in (0..types.len()).rev() {
            let children: Vec<&str> = (0..types.len())
                .filter(|&c| c != OBJECT && used.contains(&c) && types.parent(c) == Some(parent))
                .map(|c| types.name(c))
                .collect();
            if !children.is_empty() {
                groups.push(format!("{} - {}", children.join(" "), types.name(parent)));
            }
        }
        groups.join("\n          ")
    }

    /// The domain file.
    pub(crate) fn domain(&self, name: &str, header: &[String], goal: &[(Fact, bool)]) -> String {
        let mut out = String::new();
        for h in header {
            let _ = writeln!(out, "; {h}");
        }
        let _ = writeln!(out, "(define (domain {name})");
        let _ = writeln!(out, "  (:requirements {})", self.requirements(goal).join(" "));
        let types = self.type_declarations();
        if !types.is_empty() {
            let _ = writeln!(out, "  (:types {types})");
        }
        let _ = writeln!(out, "  (:predicates");
        for &p in &self.used {
            let Some(entry) = self.table.get(p) else { continue };
            let mut decl = format!("({}", entry.name);
            for slot in 0..entry.arity.min(2) {
                let var = if slot == 0 { "?a" } else { "?b" };
                let _ =
                    write!(decl, " {var} - {}", self.universe.types.name(self.slot_type(p, slot)));
            }
            decl.push(')');
            let meaning = match (entry.geo, entry.memory_of) {
                (Some(g), _) => g.meaning().to_string(),
                (None, Some(k)) => format!(
                    "memory: `{}` was done with these arguments",
                    self.schemas.get(k).map_or("?", |s| s.name.as_str())
                ),
                (None, None) => String::new(),
            };
            let _ = writeln!(out, "    {decl:<44} ; {meaning}");
        }
        let _ = writeln!(out, "  )");
        for (k, s) in self.schemas.iter().enumerate() {
            let _ = writeln!(out, "  (:action {}", s.name);
            let _ = writeln!(out, "    :parameters ({})", self.parameters(k).join(" "));
            if !s.pre.is_empty() {
                let _ = writeln!(out, "    :precondition (and");
                for c in &s.pre {
                    let _ = writeln!(out, "      {}", self.condition(k, c));
                }
                let _ = writeln!(out, "    )");
            }
            let _ = writeln!(out, "    :effect (and");
            for e in &s.eff {
                let _ = writeln!(out, "      {}", self.effect(k, e));
            }
            let _ = writeln!(out, "    )");
            let _ = writeln!(out, "  )");
        }
        out.push_str(")\n");
        out
    }

    /// The problem file.
    pub(crate) fn problem(
        &self,
        name: &str,
        domain: &str,
        header: &[String],
        init: &FactSet,
        goal: &[(Fact, bool)],
    ) -> String {
        let mut out = String::new();
        for h in header {
            let _ = writeln!(out, "; {h}");
        }
        let _ = writeln!(out, "(define (problem {name})");
        let _ = writeln!(out, "  (:domain {domain})");
        let mut by_type: Vec<(TypeId, Vec<&str>)> = Vec::new();
        for e in &self.universe.entities {
            match by_type.iter_mut().find(|(t, _)| *t == e.ty) {
                Some((_, names)) => names.push(&e.name),
                None => by_type.push((e.ty, vec![&e.name])),
            }
        }
        let objects: Vec<String> = by_type
            .iter()
            .map(|(t, names)| format!("{} - {}", names.join(" "), self.universe.types.name(*t)))
            .collect();
        let _ = writeln!(out, "  (:objects {})", objects.join("\n             "));
        let _ = writeln!(out, "  (:init");
        for f in init {
            let _ = writeln!(out, "    {}", self.fact(f));
        }
        let _ = writeln!(out, "  )");
        let _ = writeln!(out, "  (:goal (and");
        for (f, v) in goal {
            let _ = writeln!(out, "    {}", self.literal(f, *v));
        }
        let _ = writeln!(out, "  ))");
        out.push_str(")\n");
        out
    }
}
