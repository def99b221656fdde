//! The NL2PLAN baseline driven by scripted replies (test data): its five model stages with
//! their answer-criticise-revise loops (the model's own feedback and our automatic checks:
//! missing actions, undeclared predicates, problem errors), the iteration cap, the plan on
//! the assembled files, and replay byte for byte (the built-in provider declining it is in
//! the evaluate crate's tests).

#![cfg(not(target_arch = "wasm32"))] // Native tests; the pipeline's wasm tests are in web.rs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::Demo;
use pipeline::baselines::nl2plan::{ITERATIONS, Nl2PlanStage, Nl2PlanStep};
use pipeline::{
    CancelToken, Config, Input, Method, NoFrames, Question, ReplayProvider, RunRecord,
    ScriptedProvider, run,
};
use pipeline::{Event, Stage};

const OK: &str = "{\"mismatches\": []}";
const ACTIONS: [&str; 10] = [
    "move_to", "grasp", "release", "place", "pull_out", "insert", "inspect", "unscrew", "screw",
    "pour",
];

fn block_on<F: Future>(future: F) -> F::Output {
    run::ready::now(future).expect("the provider answers at once")
}

fn fixture() -> (grading::Task, Demo) {
    let task = grading::builtin_task("check-oil").unwrap();
    let demo = record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap().demo;
    (task, demo)
}

fn config() -> Config {
    Config { method: Method::Nl2Plan, ..Config::default() }
}

fn go(task: &grading::Task, demo: &Demo, replies: Vec<(&str, String)>) -> (RunRecord, usize) {
    let provider = ScriptedProvider::new(replies);
    let input = Input::new(demo, Some(&task.scenario));
    let record =
        block_on(run(&input, &provider, &NoFrames, &config(), &CancelToken::new(), &mut |_| {}));
    (record, provider.remaining())
}

/// A text-only reader's schema for each action of the library.
fn schema(action: &str) -> String {
    let s = match action {
        "move_to" => {
            "(:predicates (near ?x - object)) (:action move_to :parameters (?x - object) :precondition (and) :effect (near ?x))"
        }
        "grasp" => {
            "(:predicates (holding ?i - item) (hand_empty)) (:action grasp :parameters (?i - item) :precondition (and (near ?i) (hand_empty)) :effect (and (holding ?i) (not (hand_empty))))"
        }
        "release" => {
            "(:action release :parameters (?i - item) :precondition (holding ?i) :effect (and (hand_empty) (not (holding ?i))))"
        }
        "place" => {
            "(:predicates (on ?i - item ?p - place)) (:action place :parameters (?i - item ?p - place) :precondition (holding ?i) :effect (and (on ?i ?p) (hand_empty) (not (holding ?i))))"
        }
        "pull_out" => {
            "(:predicates (seated ?i - item) (pulled ?i - item)) (:action pull_out :parameters (?i - item) :precondition (and (holding ?i) (seated ?i)) :effect (and (pulled ?i) (not (seated ?i))))"
        }
        "insert" => {
            "(:predicates (in ?i - item ?p - place) (inspected ?i - item)) (:action insert :parameters (?i - item ?p - place) :precondition (and (holding ?i) (pulled ?i) (inspected ?i)) :effect (and (in ?i ?p) (hand_empty) (not (holding ?i))))"
        }
        "inspect" => {
            "(:action inspect :parameters (?i - item) :precondition (and (holding ?i) (pulled ?i)) :effect (inspected ?i))"
        }
        "unscrew" => {
            "(:predicates (loose ?i - item)) (:action unscrew :parameters (?i - item) :precondition (holding ?i) :effect (loose ?i))"
        }
        "screw" => {
            "(:predicates (fastened ?i - item ?p - place)) (:action screw :parameters (?i - item ?p - place) :precondition (holding ?i) :effect (fastened ?i ?p))"
        }
        _ => {
            "(:predicates (poured ?i - item ?p - place)) (:action pour :parameters (?i - item ?p - place) :precondition (holding ?i) :effect (poured ?i ?p))"
        }
    };
    format!("```pddl\n{s}\n```")
}

const TASK: &str = "```pddl\n(define (problem check) (:domain nl2plan)\n  (:objects dipstick - item dipstick_tube - place)\n  (:init (hand_empty) (seated dipstick))\n  (:goal (and (inspected dipstick) (in dipstick dipstick_tube))))\n```";

fn actions_json(names: &[&str]) -> String {
    let entries: Vec<String> =
        names.iter().map(|n| format!("\"{n}\": \"what {n} does\"")).collect();
    format!("{{{}}}", entries.join(", "))
}

/// A run with one revision in every kind of loop: the model's feedback (types), our
/// checker (hierarchy: an undeclared parent; grasp: an undeclared predicate), a missing
/// action (action extraction).
fn replies() -> Vec<(&'static str, String)> {
    let mut r = vec![
        ("nl2plan_types", "{\"item\": \"a thing the gripper moves\"}".to_string()),
        ("nl2plan_feedback", "{\"mismatches\": [\"no type for the places things go\"]}".into()),
        ("nl2plan_types", "{\"item\": \"a movable thing\", \"place\": \"where things go\"}".into()),
        ("nl2plan_feedback", OK.into()),
        ("nl2plan_hierarchy", "```pddl\n(:types item place - thing thing - item)\n```".into()),
        ("nl2plan_hierarchy", "```pddl\n(:types item place - object)\n```".into()),
        ("nl2plan_feedback", OK.into()),
        ("nl2plan_actions", actions_json(&ACTIONS[..9])),
        ("nl2plan_actions", actions_json(&ACTIONS)),
        ("nl2plan_feedback", OK.into()),
    ];
    for a in ACTIONS {
        if a == "grasp" {
            let broken = schema(a).replace(
                "(:predicates (holding ?i - item) (hand_empty))",
                "(:predicates (holding ?i - item))",
            );
            r.push(("nl2plan_action", broken));
        }
        r.push(("nl2plan_action", schema(a)));
        r.push(("nl2plan_feedback", OK.into()));
    }
    r.push(("nl2plan_task", TASK.into()));
    r.push(("nl2plan_feedback", OK.into()));
    r
}

fn questions(r: &RunRecord) -> Vec<&Question> {
    r.events
        .iter()
        .filter_map(|e| if let Event::Asked { question, .. } = e { Some(question) } else { None })
        .collect()
}

fn revisions(r: &RunRecord) -> Vec<(String, Vec<String>)> {
    questions(r)
        .into_iter()
        .filter_map(|q| match q {
            Question::Nl2Plan { nl2plan, step: Nl2PlanStep::Revise { feedback, .. }, .. } => {
                Some((nl2plan.name().to_string(), feedback.clone()))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn nl2plan_builds_the_files_stage_by_stage_and_plans_on_them() {
    let (task, demo) = fixture();
    let (r, left) = go(&task, &demo, replies());
    assert_eq!(left, 0, "every scripted reply is asked for");
    assert_eq!(r.result.stopped, None);
    assert_eq!(r.method, Method::Nl2Plan);
    assert_eq!(
        r.result.plan, task.grading.spec.expert_plan,
        "the planner's plan on NL2PLAN's files"
    );
    let revised = revisions(&r);
    assert_eq!(revised.len(), 4, "{revised:?}");
    assert_eq!(
        revised[0],
        ("nl2plan_types".into(), vec!["no type for the places things go".into()])
    );
    assert_eq!(revised[1].0, "nl2plan_hierarchy");
    assert!(revised[1].1[0].contains("cycle"), "our checker names the cycle: {revised:?}");
    assert_eq!(revised[2].0, "nl2plan_actions");
    assert!(revised[2].1[0].contains("`pour` is missing"), "{revised:?}");
    assert_eq!(revised[3].0, "nl2plan_action");
    assert!(revised[3].1[0].contains("hand_empty"), "{revised:?}");
    // Text only: no question carries a frame, and the later stages see the earlier results.
    let task_q = questions(&r)
        .into_iter()
        .find(|q| matches!(q, Question::Nl2Plan { nl2plan: Nl2PlanStage::Task, .. }))
        .unwrap();
    let Question::Nl2Plan { known, .. } = task_q else { unreachable!() };
    assert!(known.iter().any(|k| k.name == "domain" && k.text.contains("(:action pour")));
    let files = r.result.files.as_ref().unwrap();
    assert!(files.domain.starts_with("(define (domain nl2plan)"));
    for stage in [
        Stage::Nl2PlanTypes,
        Stage::Nl2PlanHierarchy,
        Stage::Nl2PlanActions,
        Stage::Nl2PlanAction,
        Stage::Nl2PlanTask,
        Stage::Syntax,
        Stage::Feasibility,
    ] {
        assert!(
            r.events.iter().any(
                |e| matches!(e, Event::StageFinished { stage: s, passed: true, .. } if *s == stage)
            ),
            "{stage:?} did not pass"
        );
    }
    // No PDDL-ART check runs: no cross-check, execution or correction.
    assert!(
        !r.events.iter().any(|e| matches!(e, Event::Executed { .. } | Event::Correction { .. }))
    );
}

#[test]
fn each_stage_stops_after_its_iteration_limit() {
    let (task, demo) = fixture();
    let complaint = "{\"mismatches\": [\"still not right\"]}".to_string();
    let mut script = vec![("nl2plan_types", "{\"item\": \"x\"}".to_string())];
    for _ in 0..ITERATIONS {
        script.push(("nl2plan_feedback", complaint.clone()));
        script.push(("nl2plan_types", "{\"item\": \"x\"}".to_string()));
    }
    // Nothing more is scripted: the hierarchy question finds the script exhausted.
    let (r, left) = go(&task, &demo, script);
    assert_eq!(left, 0);
    let types_questions = questions(&r)
        .iter()
        .filter(|q| matches!(q, Question::Nl2Plan { nl2plan: Nl2PlanStage::Types, .. }))
        .count();
    assert_eq!(types_questions, 1 + 2 * ITERATIONS);
    assert!(r.events.iter().any(|e| matches!(
        e,
        Event::StageFinished { stage: Stage::Nl2PlanTypes, passed: true, .. }
    )));
    assert!(
        r.result.stopped.as_deref().unwrap().contains("hierarchy construction"),
        "{:?}",
        r.result.stopped
    );
}

#[test]
fn unusable_replies_are_revised_and_a_wrong_task_leaves_no_plan() {
    let (task, demo) = fixture();
    let mut script = replies();
    // The first types answer is not JSON: the revision is told why.
    script.insert(0, ("nl2plan_types", "Types: item and place.".to_string()));
    // The goal is the initial state's opposite of what the actions can reach.
    let last = script.len() - 2;
    script[last].1 = TASK.replace(
        "(inspected dipstick) (in dipstick dipstick_tube)",
        "(seated dipstick) (not (hand_empty)) (hand_empty)",
    );
    let (r, _) = go(&task, &demo, script);
    let revised = revisions(&r);
    assert!(revised[0].1[0].contains("no JSON object"), "{revised:?}");
    assert!(r.events.iter().any(|e| matches!(e, Event::UnusableReply { .. })));
    assert!(r.result.plan.is_empty());
    assert!(r.events.iter().any(|e| matches!(
        e,
        Event::StageFinished { stage: Stage::Feasibility, passed: false, .. }
    )));
}

#[test]
fn an_nl2plan_record_replays_byte_for_byte() {
    let (task, demo) = fixture();
    let (r, _) = go(&task, &demo, replies());
    let json = r.to_json();
    let back: RunRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let replay = ReplayProvider::new(&back);
    let input = Input::new(&demo, Some(&task.scenario));
    let again =
        block_on(run(&input, &replay, &NoFrames, &config(), &CancelToken::new(), &mut |_| {}));
    assert_eq!(again.to_json(), json);
}

/// The replies above as a scripted-provider file (`pddl-art run --provider scripted:FILE`),
/// used by the CLI test and `proxy/tests/run-through-proxy.sh`; `UPDATE_GOLDEN=1` rewrites it.
#[test]
fn the_fixture_file_holds_these_replies() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/nl2plan-check-oil.json");
    let items: Vec<serde_json::Value> = replies()
        .into_iter()
        .map(|(stage, reply)| serde_json::json!({"stage": stage, "reply": reply}))
        .collect();
    let text = serde_json::to_string_pretty(&items).unwrap() + "\n";
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &text).unwrap();
    }
    let stored = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        stored == text,
        "{} differs from the replies (UPDATE_GOLDEN=1 rewrites it)",
        path.display()
    );
}
