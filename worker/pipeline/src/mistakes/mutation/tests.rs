//! The operators on a small domain: each applies, undoes exactly and is deterministic.

use super::*;

const DOMAIN: &str = "(define (domain d)
  (:requirements :typing)
  (:types rod tube - object)
  (:predicates
    (hand_empty)               ; the gripper is empty
    (holding ?r - rod)
    (in ?r - rod ?t - tube)
    (done_look ?r - rod)       ; memory
  )
  (:action grasp
    :parameters (?r - rod ?t - tube)
    :precondition (and
      (hand_empty)
      (in ?r ?t)
    )
    :effect (and
      (not (hand_empty))
      (holding ?r)
      (not (in ?r ?t))
    )
  )
  (:action look
    :parameters (?r - rod)
    :precondition (holding ?r)
    :effect (done_look ?r))
  (:action drop
    :parameters (?r - rod)
    :precondition (holding ?r)
    :effect (and (not (holding ?r)) (hand_empty)))
)
";
const PROBLEM: &str = "(define (problem p)
  (:domain d)
  (:objects a b - rod t - tube)
  (:init
    (hand_empty)
    (in a t)
  )
  (:goal (and
    (holding a)
    (done_look a)
  ))
)
";

fn pair() -> PddlPair {
    PddlPair { domain: DOMAIN.into(), problem: PROBLEM.into() }
}

#[test]
fn every_operator_applies_and_undoes_exactly() {
    for op in Operator::ALL {
        for seed in 0..5 {
            let (m, rec) =
                apply(op, &pair(), seed).unwrap_or_else(|| panic!("{op} does not apply"));
            assert_ne!(m, pair(), "{op}");
            assert_eq!(rec.undo(&m), Some(pair()), "{op}: {}", rec.description);
            assert_eq!(apply(op, &pair(), seed), Some((m, rec)), "{op} is deterministic");
        }
    }
}

#[test]
fn conjuncts_leave_with_their_line() {
    let (m, rec) =
        apply(Operator::MissingInitAtom, &pair(), 0).unwrap_or_else(|| panic!("no mutation"));
    let removed = &rec.atoms[0];
    assert!(!m.problem.contains(&format!("    {removed}\n")), "{}", m.problem);
    assert_eq!(m.problem.lines().count(), PROBLEM.lines().count() - 1);
    assert!(pddl::parse_problem(&m.problem).diagnostics.is_empty());
}

#[test]
fn a_memory_predicate_goes_with_its_effect() {
    let (m, rec) = apply(Operator::MissingMemoryPredicate, &pair(), 0)
        .unwrap_or_else(|| panic!("no mutation"));
    assert_eq!(rec.predicates, ["done_look"]);
    assert_eq!(rec.related_actions, ["look"]);
    assert!(!m.problem.contains("done_look") && m.domain.contains(":effect (and)"), "{}", m.domain);
    assert!(!pddl::parse_domain(&m.domain).has_errors());
}

#[test]
fn mistakes_are_what_they_say() {
    let (m, rec) =
        apply(Operator::UndeclaredPredicate, &pair(), 1).unwrap_or_else(|| panic!("no mutation"));
    let wrong = rec.introduced.clone().unwrap_or_default();
    let used = |t: &str| t.contains(&format!("({wrong} ")) || t.contains(&format!("({wrong})"));
    assert!(used(&m.domain) && !used(DOMAIN), "{wrong}");
    let analysis =
        pddl::analyze(pddl::Input { domain: &m.domain, problem: Some(&m.problem), plan: None });
    assert!(analysis.has_errors());
    let (m, _) = apply(Operator::SyntaxSlip, &pair(), 2).unwrap_or_else(|| panic!("no mutation"));
    let parens = |t: &str| t.matches('(').count() as i64 - t.matches(')').count() as i64;
    assert_eq!(parens(&m.domain) + parens(&m.problem), 1);
    let (m, rec) =
        apply(Operator::TrivialGoal, &pair(), 3).unwrap_or_else(|| panic!("no mutation"));
    assert!(
        m.problem.contains(&format!("(:goal {})", rec.introduced.unwrap_or_default())),
        "{}",
        m.problem
    );
    assert_eq!(Operator::from_name("wrong-arity"), Some(Operator::WrongArity));
    for seed in 0..5 {
        let (m, rec) = apply(Operator::SwappedArguments, &pair(), seed)
            .unwrap_or_else(|| panic!("no mutation"));
        let (was, now) = (&rec.atoms[0], rec.introduced.clone().unwrap_or_default());
        let mut a: Vec<&str> = was.trim_matches(['(', ')']).split(' ').collect();
        let mut b: Vec<&str> = now.trim_matches(['(', ')']).split(' ').collect();
        assert_eq!(a[0], b[0], "{}", rec.description);
        assert_ne!(a, b, "{}", rec.description);
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "the same arguments in another order: {}", rec.description);
        assert!(m.domain.contains(&now) && m.problem == PROBLEM, "{}", m.domain);
    }
}

#[test]
fn operators_that_do_not_apply_say_so() {
    let bare = PddlPair {
        domain: "(define (domain d) (:predicates (p)))".into(),
        problem: "(define (problem x) (:domain d) (:init) (:goal (p)))".into(),
    };
    assert_eq!(apply(Operator::MissingInitAtom, &bare, 0), None);
    assert_eq!(apply(Operator::DropPrecondition, &bare, 0), None);
    assert_eq!(apply(Operator::WrongType, &bare, 0), None);
    assert!(applicable(&bare).contains(&Operator::SyntaxSlip));
}
