//! The canonical printer: domains and problems as standard PDDL that Fast Downward and VAL
//! read unchanged, and that parses back to the same tree (`parse(print(ast)) == ast`).
//!
//! Lists that fit in the line are printed on one line; longer ones break after their head
//! with one child per line, indented by two spaces.

use crate::ast::{
    Atom, Condition, ConditionKind, Domain, Effect, EffectKind, InitEntry, Name, NumExpr,
    Optimization, Problem, Term, TypeRef, Typed,
};

const WIDTH: usize = 96;

/// A document: words and lists.
enum Doc {
    Text(String),
    /// A parenthesised list; the first `inline` items stay on the opening line when broken.
    List {
        items: Vec<Doc>,
        inline: usize,
    },
}

impl Doc {
    fn text(s: impl Into<String>) -> Doc {
        Doc::Text(s.into())
    }

    fn list(items: Vec<Doc>) -> Doc {
        Doc::List { items, inline: 1 }
    }

    fn list_inline(items: Vec<Doc>, inline: usize) -> Doc {
        Doc::List { items, inline }
    }

    fn flat_len(&self) -> usize {
        match self {
            Doc::Text(s) => s.len(),
            Doc::List { items, .. } => {
                2 + items.iter().map(Doc::flat_len).sum::<usize>() + items.len().saturating_sub(1)
            }
        }
    }

    fn write_flat(&self, out: &mut String) {
        match self {
            Doc::Text(s) => out.push_str(s),
            Doc::List { items, .. } => {
                out.push('(');
                for (i, it) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    it.write_flat(out);
                }
                out.push(')');
            }
        }
    }

    fn write(&self, out: &mut String, indent: usize) {
        let col = out.len() - out.rfind('\n').map_or(0, |i| i + 1);
        if col + self.flat_len() <= WIDTH {
            self.write_flat(out);
            return;
        }
        match self {
            Doc::Text(s) => out.push_str(s),
            Doc::List { items, inline } => {
                out.push('(');
                let inline = (*inline).min(items.len());
                for (i, it) in items[..inline].iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    it.write(out, indent + 2);
                }
                for it in &items[inline..] {
                    out.push('\n');
                    out.push_str(&" ".repeat(indent + 2));
                    it.write(out, indent + 2);
                }
                out.push(')');
            }
        }
    }
}

fn var(n: &Name) -> String {
    format!("?{n}")
}

fn number(x: f64) -> String {
    crate::plan::format_number(x)
}

fn type_doc(t: &TypeRef) -> Doc {
    match t {
        TypeRef::Name(n) => Doc::text(n.to_string()),
        TypeRef::Either(ns, _) => {
            let mut items = vec![Doc::text("either")];
            items.extend(ns.iter().map(|n| Doc::text(n.to_string())));
            Doc::list(items)
        }
    }
}

/// A typed list as words: `a b - t c`. An untyped entry before a typed one is written
/// `- object` (the same meaning; a bare name there would take the later type).
fn typed_words(list: &[Typed], is_var: bool) -> Vec<Doc> {
    let mut out = Vec::new();
    let last_typed = list.iter().rposition(|t| t.ty.is_some());
    let mut i = 0;
    while i < list.len() {
        let ty = &list[i].ty;
        let mut j = i;
        while j < list.len() && list[j].ty == *ty && (ty.is_some() || Some(j) > last_typed) {
            j += 1;
        }
        if j == i {
            j = i + 1;
        }
        for t in &list[i..j] {
            out.push(Doc::text(if is_var { var(&t.name) } else { t.name.to_string() }));
        }
        match ty {
            Some(ty) => {
                out.push(Doc::text("-"));
                out.push(type_doc(ty));
            }
            None if Some(j) <= last_typed.map(|l| l + 1) && last_typed.is_some_and(|l| j <= l) => {
                out.push(Doc::text("-"));
                out.push(Doc::text("object"));
            }
            None => {}
        }
        i = j;
    }
    out
}

fn term(t: &Term) -> Doc {
    Doc::text(t.to_string())
}

fn atom(a: &Atom) -> Doc {
    let mut items = vec![Doc::text(a.pred.to_string())];
    items.extend(a.args.iter().map(term));
    Doc::list_inline(items, usize::MAX)
}

fn num(e: &NumExpr) -> Doc {
    match e {
        NumExpr::Number(x, _) => Doc::text(number(*x)),
        NumExpr::Fluent(a) => atom(a),
        NumExpr::Binary(op, a, b, _) => Doc::list(vec![Doc::text(op.symbol()), num(a), num(b)]),
        NumExpr::Neg(a, _) => Doc::list(vec![Doc::text("-"), num(a)]),
        NumExpr::Error(_) => Doc::text("0"),
    }
}

fn condition(c: &Condition) -> Doc {
    match &c.kind {
        ConditionKind::Atom(a) => atom(a),
        ConditionKind::Equal(a, b) => Doc::list_inline(vec![Doc::text("="), term(a), term(b)], 3),
        ConditionKind::Not(inner) => Doc::list_inline(vec![Doc::text("not"), condition(inner)], 2),
        ConditionKind::And(parts) if parts.is_empty() => Doc::list(vec![Doc::text("and")]),
        ConditionKind::And(parts) => junction("and", parts),
        ConditionKind::Or(parts) => junction("or", parts),
        ConditionKind::Imply(a, b) => {
            Doc::list(vec![Doc::text("imply"), condition(a), condition(b)])
        }
        ConditionKind::Exists(vars, body) => quantifier("exists", vars, condition(body)),
        ConditionKind::Forall(vars, body) => quantifier("forall", vars, condition(body)),
        ConditionKind::Compare(op, a, b) => Doc::list(vec![Doc::text(op.symbol()), num(a), num(b)]),
        // Unreadable input has no faithful print; `(and)` keeps the output well-formed.
        ConditionKind::Error => Doc::list(vec![Doc::text("and")]),
    }
}

fn junction(head: &str, parts: &[Condition]) -> Doc {
    let mut items = vec![Doc::text(head)];
    items.extend(parts.iter().map(condition));
    Doc::list(items)
}

fn quantifier(head: &str, vars: &[Typed], body: Doc) -> Doc {
    Doc::list_inline(
        vec![Doc::text(head), Doc::list_inline(typed_words(vars, true), usize::MAX), body],
        2,
    )
}

fn effect(e: &Effect) -> Doc {
    match &e.kind {
        EffectKind::And(parts) => {
            let mut items = vec![Doc::text("and")];
            items.extend(parts.iter().map(effect));
            Doc::list(items)
        }
        EffectKind::Add(a) => atom(a),
        EffectKind::Delete(a) => Doc::list_inline(vec![Doc::text("not"), atom(a)], 2),
        EffectKind::Forall(vars, body) => quantifier("forall", vars, effect(body)),
        EffectKind::When(c, body) => Doc::list(vec![Doc::text("when"), condition(c), effect(body)]),
        EffectKind::Numeric(op, target, value) => {
            Doc::list_inline(vec![Doc::text(op.keyword()), atom(target), num(value)], 3)
        }
        EffectKind::Error => Doc::list(vec![Doc::text("and")]),
    }
}

fn section(out: &mut String, head: &str, items: Vec<Doc>, one_per_line: bool) {
    out.push_str("  ");
    if one_per_line {
        out.push('(');
        out.push_str(head);
        for it in items {
            out.push_str("\n    ");
            it.write(out, 4);
        }
        out.push_str(")\n");
    } else {
        let mut all = vec![Doc::text(head)];
        all.extend(items);
        Doc::list_inline(all, 1).write(out, 2);
        out.push('\n');
    }
}

/// Prints a domain in canonical form.
pub fn print_domain(d: &Domain) -> String {
    let mut out = format!("(define (domain {})\n", d.name);
    if !d.requirements.is_empty() {
        let items = d.requirements.iter().map(|r| Doc::text(format!(":{}", r.key()))).collect();
        section(&mut out, ":requirements", items, false);
    }
    if !d.types.is_empty() {
        let as_typed: Vec<Typed> =
            d.types.iter().map(|t| Typed { name: t.name.clone(), ty: t.parent.clone() }).collect();
        section(&mut out, ":types", typed_words(&as_typed, false), false);
    }
    if !d.constants.is_empty() {
        section(&mut out, ":constants", typed_words(&d.constants, false), false);
    }
    if !d.predicates.is_empty() {
        let items = d
            .predicates
            .iter()
            .map(|p| {
                let mut items = vec![Doc::text(p.name.to_string())];
                items.extend(typed_words(&p.params, true));
                Doc::list_inline(items, usize::MAX)
            })
            .collect();
        section(&mut out, ":predicates", items, true);
    }
    if !d.functions.is_empty() {
        out.push_str("  (:functions");
        for f in &d.functions {
            out.push_str("\n    ");
            let mut items = vec![Doc::text(f.name.to_string())];
            items.extend(typed_words(&f.params, true));
            Doc::list_inline(items, usize::MAX).write(&mut out, 4);
            if let Some(ty) = &f.ty {
                out.push_str(" - ");
                type_doc(ty).write(&mut out, 4);
            }
        }
        out.push_str(")\n");
    }
    for a in &d.actions {
        out.push_str(&format!("  (:action {}\n", a.name));
        out.push_str("    :parameters ");
        Doc::list_inline(typed_words(&a.params, true), usize::MAX).write(&mut out, 4);
        if let Some(pre) = &a.precondition {
            out.push_str("\n    :precondition ");
            condition(pre).write(&mut out, 4);
        }
        if let Some(eff) = &a.effect {
            out.push_str("\n    :effect ");
            effect(eff).write(&mut out, 4);
        }
        out.push_str(")\n");
    }
    for dp in &d.derived {
        out.push_str("  (:derived ");
        let mut head = vec![Doc::text(dp.name.to_string())];
        head.extend(typed_words(&dp.params, true));
        Doc::list_inline(head, usize::MAX).write(&mut out, 4);
        out.push_str("\n    ");
        condition(&dp.body).write(&mut out, 4);
        out.push_str(")\n");
    }
    out.push_str(")\n");
    out
}

/// Prints a problem in canonical form.
pub fn print_problem(p: &Problem) -> String {
    let mut out = format!("(define (problem {})\n  (:domain {})\n", p.name, p.domain);
    if !p.requirements.is_empty() {
        let items = p.requirements.iter().map(|r| Doc::text(format!(":{}", r.key()))).collect();
        section(&mut out, ":requirements", items, false);
    }
    if !p.objects.is_empty() {
        section(&mut out, ":objects", typed_words(&p.objects, false), false);
    }
    let init: Vec<Doc> = p
        .init
        .iter()
        .filter_map(|e| match e {
            InitEntry::Atom(a) => Some(atom(a)),
            InitEntry::Not(a, _) => Some(Doc::list_inline(vec![Doc::text("not"), atom(a)], 2)),
            InitEntry::Assign(f, v, _) => {
                Some(Doc::list_inline(vec![Doc::text("="), atom(f), num(v)], 3))
            }
            InitEntry::Error(_) => None,
        })
        .collect();
    section(&mut out, ":init", init, true);
    if let Some(goal) = &p.goal {
        out.push_str("  (:goal ");
        condition(goal).write(&mut out, 2);
        out.push_str(")\n");
    }
    if let Some(m) = &p.metric {
        let dir = match m.direction {
            Optimization::Minimize => "minimize",
            Optimization::Maximize => "maximize",
        };
        out.push_str(&format!("  (:metric {dir} "));
        num(&m.expr).write(&mut out, 2);
        out.push_str(")\n");
    }
    out.push_str(")\n");
    out
}

/// A condition on one line, e.g. for messages.
pub fn print_condition(c: &Condition) -> String {
    let mut out = String::new();
    condition(c).write_flat(&mut out);
    out
}
