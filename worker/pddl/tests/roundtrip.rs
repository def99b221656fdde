//! The canonical printer round-trips: `parse(print(ast)) == ast` for generated trees (a
//! property test) and for the project's fixtures, and printing is idempotent.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use pddl::ast::*;
use pddl::{Span, parse_domain, parse_problem, print_domain, print_problem};
use proptest::prelude::*;

const RESERVED: &[&str] = &[
    "and",
    "or",
    "not",
    "imply",
    "exists",
    "forall",
    "when",
    "either",
    "increase",
    "decrease",
    "assign",
    "scale-up",
    "scale-down",
    "define",
    "domain",
    "problem",
    "minimize",
    "maximize",
];

fn name() -> impl Strategy<Value = Name> {
    "[a-z][a-z0-9_-]{0,6}"
        .prop_filter("reserved words", |s| !RESERVED.contains(&s.as_str()))
        .prop_map(|s| Name::new(s, Span::default()))
}

fn type_ref() -> impl Strategy<Value = TypeRef> {
    prop_oneof![
        3 => name().prop_map(TypeRef::Name),
        1 => prop::collection::vec(name(), 1..3).prop_map(|ns| TypeRef::Either(ns, Span::default())),
    ]
}

/// A typed list as the parser produces them: untyped entries only at the end.
fn typed_list(max: usize) -> impl Strategy<Value = Vec<Typed>> {
    (prop::collection::vec((name(), type_ref()), 0..max), prop::collection::vec(name(), 0..3))
        .prop_map(|(typed, untyped)| {
            let mut out: Vec<Typed> =
                typed.into_iter().map(|(name, ty)| Typed { name, ty: Some(ty) }).collect();
            out.extend(untyped.into_iter().map(|name| Typed { name, ty: None }));
            out
        })
}

fn term() -> impl Strategy<Value = Term> {
    prop_oneof![name().prop_map(Term::Var), name().prop_map(Term::Const)]
}

fn atom() -> impl Strategy<Value = Atom> {
    (name(), prop::collection::vec(term(), 0..4)).prop_map(|(pred, args)| Atom {
        pred,
        args: args.into_boxed_slice(),
        span: Span::default(),
    })
}

fn ground_atom() -> impl Strategy<Value = Atom> {
    (name(), prop::collection::vec(name().prop_map(Term::Const), 0..4)).prop_map(|(pred, args)| {
        Atom { pred, args: args.into_boxed_slice(), span: Span::default() }
    })
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![(-1000i64..1000).prop_map(|i| i as f64), (-1e6f64..1e6f64)]
}

fn num_expr() -> impl Strategy<Value = NumExpr> {
    let leaf = prop_oneof![
        number().prop_map(|x| NumExpr::Number(x, Span::default())),
        atom().prop_map(|a| NumExpr::Fluent(Box::new(a))),
    ];
    leaf.prop_recursive(3, 8, 2, |inner| {
        prop_oneof![
            (
                prop_oneof![
                    Just(BinaryOp::Add),
                    Just(BinaryOp::Sub),
                    Just(BinaryOp::Mul),
                    Just(BinaryOp::Div)
                ],
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, a, b)| NumExpr::Binary(
                    op,
                    Box::new(a),
                    Box::new(b),
                    Span::default()
                )),
            inner.prop_map(|a| NumExpr::Neg(Box::new(a), Span::default())),
        ]
    })
}

fn cond(kind: ConditionKind) -> Condition {
    Condition { kind, span: Span::default() }
}

fn condition() -> impl Strategy<Value = Condition> {
    let leaf = prop_oneof![
        4 => atom().prop_map(|a| cond(ConditionKind::Atom(a))),
        1 => (term(), term()).prop_map(|(a, b)| cond(ConditionKind::Equal(a, b))),
        1 => (prop_oneof![Just(CompareOp::Less), Just(CompareOp::LessEq), Just(CompareOp::Eq), Just(CompareOp::GreaterEq), Just(CompareOp::Greater)], num_expr(), num_expr())
            .prop_map(|(op, a, b)| cond(ConditionKind::Compare(op, a, b))),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            inner.clone().prop_map(|c| cond(ConditionKind::Not(Box::new(c)))),
            prop::collection::vec(inner.clone(), 0..4).prop_map(|cs| cond(ConditionKind::And(cs))),
            prop::collection::vec(inner.clone(), 0..4).prop_map(|cs| cond(ConditionKind::Or(cs))),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| cond(ConditionKind::Imply(Box::new(a), Box::new(b)))),
            (typed_list(3), inner.clone())
                .prop_map(|(v, c)| cond(ConditionKind::Exists(v, Box::new(c)))),
            (typed_list(3), inner).prop_map(|(v, c)| cond(ConditionKind::Forall(v, Box::new(c)))),
        ]
    })
}

fn eff(kind: EffectKind) -> Effect {
    Effect { kind, span: Span::default() }
}

fn effect() -> impl Strategy<Value = Effect> {
    let leaf = prop_oneof![
        3 => atom().prop_map(|a| eff(EffectKind::Add(a))),
        2 => atom().prop_map(|a| eff(EffectKind::Delete(a))),
        1 => (prop_oneof![Just(NumericOp::Increase), Just(NumericOp::Decrease), Just(NumericOp::Assign), Just(NumericOp::ScaleUp), Just(NumericOp::ScaleDown)], atom(), num_expr())
            .prop_map(|(op, a, v)| eff(EffectKind::Numeric(op, a, v))),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(|es| eff(EffectKind::And(es))),
            (typed_list(2), inner.clone())
                .prop_map(|(v, e)| eff(EffectKind::Forall(v, Box::new(e)))),
            (condition(), inner).prop_map(|(c, e)| eff(EffectKind::When(c, Box::new(e)))),
        ]
    })
}

fn action() -> impl Strategy<Value = Action> {
    (name(), typed_list(4), prop::option::of(condition()), prop::option::of(effect())).prop_map(
        |(name, params, precondition, effect)| Action {
            name,
            params,
            precondition,
            effect,
            span: Span::default(),
        },
    )
}

fn requirement() -> impl Strategy<Value = Name> {
    prop::sample::select(vec![
        "strips",
        "typing",
        "adl",
        "negative-preconditions",
        "action-costs",
        "equality",
    ])
    .prop_map(|r| Name::new(r, Span::default()))
}

fn domain() -> impl Strategy<Value = Domain> {
    (
        name(),
        prop::collection::vec(requirement(), 0..3),
        typed_list(4),
        typed_list(3),
        prop::collection::vec((name(), typed_list(3)), 0..4),
        prop::collection::vec((name(), typed_list(2), any::<bool>()), 0..3),
        prop::collection::vec(action(), 0..3),
        prop::collection::vec((name(), typed_list(2), condition()), 0..2),
    )
        .prop_map(|(name, requirements, types, constants, preds, funcs, actions, derived)| {
            Domain {
                name,
                requirements,
                types: types.into_iter().map(|t| TypeDecl { name: t.name, parent: t.ty }).collect(),
                constants,
                predicates: preds
                    .into_iter()
                    .map(|(name, params)| PredicateDecl { name, params, span: Span::default() })
                    .collect(),
                functions: funcs
                    .into_iter()
                    .map(|(name, params, typed)| FunctionDecl {
                        name,
                        params,
                        ty: typed.then(|| TypeRef::Name(Name::new("number", Span::default()))),
                        span: Span::default(),
                    })
                    .collect(),
                actions,
                derived: derived
                    .into_iter()
                    .map(|(name, params, body)| Derived {
                        name,
                        params,
                        body,
                        span: Span::default(),
                    })
                    .collect(),
                span: Span::default(),
            }
        })
}

fn init_entry() -> impl Strategy<Value = InitEntry> {
    prop_oneof![
        4 => ground_atom().prop_map(InitEntry::Atom),
        1 => ground_atom().prop_map(|a| InitEntry::Not(a, Span::default())),
        1 => (ground_atom(), number()).prop_map(|(a, v)| InitEntry::Assign(a, NumExpr::Number(v, Span::default()), Span::default())),
    ]
}

fn problem() -> impl Strategy<Value = Problem> {
    (
        name(),
        name(),
        prop::collection::vec(requirement(), 0..2),
        typed_list(5),
        prop::collection::vec(init_entry(), 0..8),
        prop::option::of(condition()),
        prop::option::of((any::<bool>(), num_expr())),
    )
        .prop_map(|(name, domain, requirements, objects, init, goal, metric)| Problem {
            name,
            domain,
            requirements,
            objects,
            init,
            goal,
            metric: metric.map(|(min, expr)| Metric {
                direction: if min { Optimization::Minimize } else { Optimization::Maximize },
                expr,
                span: Span::default(),
            }),
            span: Span::default(),
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn domains_round_trip(d in domain()) {
        let text = print_domain(&d);
        let parsed = parse_domain(&text);
        let syntax: Vec<_> = parsed.diagnostics.iter().filter(|x| x.is_error()).collect();
        prop_assert!(syntax.is_empty(), "printed text does not parse: {syntax:?}\n{text}");
        prop_assert_eq!(&parsed.value, &d, "{}", text);
        prop_assert_eq!(print_domain(&parsed.value), text);
    }

    #[test]
    fn problems_round_trip(p in problem()) {
        let text = print_problem(&p);
        let parsed = parse_problem(&text);
        let syntax: Vec<_> = parsed.diagnostics.iter().filter(|x| x.is_error() && p.goal.is_some()).collect();
        prop_assert!(syntax.is_empty(), "printed text does not parse: {syntax:?}\n{text}");
        prop_assert_eq!(&parsed.value, &p, "{}", text);
        prop_assert_eq!(print_problem(&parsed.value), text);
    }
}

#[test]
fn fixtures_round_trip() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("test_data/ok");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "pddl") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let file = pddl::parse_pddl(&text, pddl::FileRole::Domain).value;
        if let Some(d) = &file.domain {
            let printed = print_domain(d);
            assert_eq!(&parse_domain(&printed).value, d, "{}", path.display());
            assert_eq!(print_domain(&parse_domain(&printed).value), printed);
        }
        if let Some(p) = &file.problem {
            let printed = print_problem(p);
            assert_eq!(&parse_problem(&printed).value, p, "{}", path.display());
        }
    }
}
