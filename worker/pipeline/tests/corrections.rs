//! Every correction path of Algorithm 1, driven by scripted replies (test data): a draft
//! with a syntax error, an unsolvable draft, a trivial draft, an initial-state mismatch, a
//! plan that does not do the task, a plan that fails on the robot, a predicate mismatch
//! against the demonstration, an unusable reply; plus the happy path, replay byte for byte,
//! cancellation, and the ablations.

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::Demo;
use pipeline::providers::scripted::SCRIPTED_LABEL;
use pipeline::{
    CancelToken, Config, Input, Method, NoFrames, ReplayProvider, RunRecord, ScriptedProvider,
    TaskText, run,
};
use pipeline::{Event, Stage};
use record::Style;

const DOMAIN: &str = include_str!("../../../assets/pddl/engine/domain.pddl");
const PROBLEM: &str = include_str!("../../../assets/pddl/engine/check-oil.pddl");
const EXPERT: [&str; 5] = [
    "(move_to dipstick)",
    "(grasp dipstick)",
    "(pull_out dipstick)",
    "(inspect dipstick)",
    "(insert dipstick dipstick_tube)",
];

fn block_on<F: Future>(future: F) -> F::Output {
    run::ready::now(future).expect("the provider answers at once")
}

fn fenced(domain: &str, problem: &str) -> String {
    format!("Here are the files.\n```pddl\n{domain}\n```\n```pddl\n{problem}\n```\n")
}

fn good() -> String {
    fenced(DOMAIN, PROBLEM)
}

const OK: &str = "{\"mismatches\": []}";
/// A predicate table that judges nothing: no mismatch.
const NO_ROWS: &str = "{\"atoms\": []}";
/// A predicate table with one mismatch.
const HOLDING_DIFFERS: &str = "{\"atoms\": [{\"atom\": \"(holding dipstick)\", \"when\": \"after\", \"demo\": false, \"execution\": true}]}";

struct Fixture {
    task: grading::Task,
    demo: Demo,
}

fn fixture() -> Fixture {
    let task = grading::builtin_task("check-oil").unwrap();
    let rec = record::record(&task, 1, &Style::human()).unwrap();
    let d = record::draft(&task, &rec, 2.0);
    let png = render::Image::filled(8, 6, [40, 40, 40, 255]).to_png().unwrap();
    let frames = vec![png; d.frame_samples.len()];
    let demo = d.finish(frames).unwrap().demo;
    Fixture { task, demo }
}

fn task_text(f: &Fixture) -> TaskText {
    TaskText::of_demo(&f.demo)
}

fn go(f: &Fixture, replies: Vec<(&str, String)>, config: &Config) -> (RunRecord, usize) {
    let provider = ScriptedProvider::new(replies);
    let input = Input {
        task: task_text(f),
        demo: &f.demo,
        scenario: Some(&f.task.scenario),
        start_from: None,
    };
    let mut seen = 0;
    let mut sink = |_: &Event| seen += 1;
    let record =
        block_on(run(&input, &provider, &NoFrames, config, &CancelToken::new(), &mut sink));
    assert_eq!(seen, record.events.len(), "every event reaches the sink");
    (record, provider.remaining())
}

/// The replies of a clean run after the draft: initial state, plan vs task, five actions.
fn clean_checks() -> Vec<(&'static str, String)> {
    let mut r = vec![("initial_state", OK.to_string()), ("plan_semantics", OK.to_string())];
    r.extend((0..5).map(|_| ("evaluate_predicates", NO_ROWS.to_string())));
    r
}

fn corrections(r: &RunRecord) -> Vec<Stage> {
    r.events
        .iter()
        .filter_map(|e| if let Event::Correction { check, .. } = e { Some(*check) } else { None })
        .collect()
}

fn passed(r: &RunRecord, stage: Stage) -> bool {
    r.events
        .iter()
        .any(|e| matches!(e, Event::StageFinished { stage: s, passed: true, .. } if *s == stage))
}

fn expert() -> Vec<String> {
    EXPERT.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_correct_draft_passes_every_check() {
    let f = fixture();
    let mut replies = vec![("generate", good())];
    replies.extend(clean_checks());
    let (r, left) = go(&f, replies, &Config::default());
    assert_eq!(left, 0);
    assert_eq!(r.provider, SCRIPTED_LABEL);
    assert!(r.provider.contains("test data"));
    assert_eq!(r.result.plan, expert());
    assert_eq!(r.result.version, Some(0));
    assert!(corrections(&r).is_empty());
    for stage in [
        Stage::Syntax,
        Stage::Feasibility,
        Stage::InitialState,
        Stage::PlanSemantics,
        Stage::Execution,
        Stage::CrossValidation,
    ] {
        assert!(passed(&r, stage), "{stage:?} did not pass");
    }
    let segments = r.events.iter().filter(|e| matches!(e, Event::Segment { .. })).count();
    assert_eq!(segments, 5);
    // The predicate question of step 2 lists grasp's grounded preconditions and effects.
    let q = r
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Asked {
                question:
                    pipeline::Question::EvaluatePredicates { action, preconditions, effects, .. },
                ..
            } => Some((action.clone(), preconditions.clone(), effects.clone())),
            _ => None,
        })
        .nth(1)
        .unwrap();
    assert_eq!(q.0, "(grasp dipstick)");
    assert!(q.1.contains(&"(at dipstick)".to_string()), "{q:?}");
    assert!(q.2.contains(&"(holding dipstick)".to_string()), "{q:?}");
    assert!(q.2.contains(&"(not (hand-empty))".to_string()), "{q:?}");
}

#[test]
fn a_syntax_error_is_corrected_from_the_diagnostics() {
    let f = fixture();
    let broken = DOMAIN.replace("(inspected ?d))", "(inspectd ?d))");
    let mut replies =
        vec![("generate", fenced(&broken, PROBLEM)), ("correct", fenced(DOMAIN, PROBLEM))];
    replies.extend(clean_checks());
    let (r, left) = go(&f, replies, &Config::default());
    assert_eq!(left, 0);
    assert_eq!(corrections(&r), [Stage::Syntax]);
    let feedback = r
        .events
        .iter()
        .find_map(|e| match e {
            Event::Asked { question: pipeline::Question::Correct { feedback, .. }, .. } => {
                Some(feedback.clone())
            }
            _ => None,
        })
        .unwrap();
    // Lines count from the `(define` the reply held.
    assert!(
        feedback.text().contains("domain.pddl:54:14: error: undeclared predicate `inspectd`"),
        "{feedback}"
    );
    assert!(feedback.text().contains("inspectd"), "{feedback}");
    // The new version records what it corrects and its diff.
    let v1 = r.events.iter().find_map(|e| match e {
        Event::Version { version } if version.number == 1 => Some(version.clone()),
        _ => None,
    });
    let v1 = v1.unwrap();
    assert_eq!(v1.corrects, Some(Stage::Syntax));
    assert_eq!(v1.diff.len(), 2);
    assert_eq!(r.result.plan, expert());
}

#[test]
fn an_unsolvable_draft_is_corrected_from_the_planner_verdict() {
    let f = fixture();
    let broken = DOMAIN
        .replace(":effect (and (holding ?p) (not (hand-empty))))", ":effect (not (hand-empty)))");
    assert_ne!(broken, DOMAIN);
    let mut replies = vec![("generate", fenced(&broken, PROBLEM)), ("correct", good())];
    replies.extend(clean_checks());
    let (r, _) = go(&f, replies, &Config::default());
    assert_eq!(corrections(&r), [Stage::Feasibility]);
    let feedback = correct_feedback(&r, 0);
    assert!(feedback.starts_with("The planner found no plan (⊥): unsolvable"), "{feedback}");
    assert_eq!(r.result.plan, expert());
}

#[test]
fn a_trivial_goal_is_an_error() {
    let f = fixture();
    let trivial = PROBLEM.replace(
        "(:goal (and (inspected dipstick) (in-tube dipstick dipstick_tube)))",
        "(:goal (in-tube dipstick dipstick_tube))",
    );
    assert_ne!(trivial, PROBLEM);
    let mut replies = vec![("generate", fenced(DOMAIN, &trivial)), ("correct", good())];
    replies.extend(clean_checks());
    let (r, _) = go(&f, replies, &Config::default());
    assert_eq!(corrections(&r), [Stage::Feasibility]);
    assert!(correct_feedback(&r, 0).starts_with("The planner returned the empty plan"));
    assert_eq!(r.result.plan, expert());
}

fn correct_feedback(r: &RunRecord, k: usize) -> String {
    r.events
        .iter()
        .filter_map(|e| match e {
            Event::Asked { question: pipeline::Question::Correct { feedback, .. }, .. } => {
                Some(feedback.text())
            }
            _ => None,
        })
        .nth(k)
        .unwrap()
}

#[test]
fn cross_check_mismatches_are_corrected() {
    let f = fixture();
    let mismatch =
        "{\"mismatches\": [\"(hand-empty) is true in the first frame but missing\"]}".to_string();
    let replies = vec![
        ("generate", good()),
        ("initial_state", mismatch),
        ("correct", good()),
        ("plan_semantics", "{\"mismatches\": [\"the dipstick is never inspected\"]}".into()),
        ("correct", good()),
    ];
    let mut replies = replies;
    replies.extend((0..5).map(|_| ("evaluate_predicates", NO_ROWS.to_string())));
    let (r, left) = go(&f, replies, &Config::default());
    assert_eq!(left, 0);
    assert_eq!(corrections(&r), [Stage::InitialState, Stage::PlanSemantics]);
    assert!(correct_feedback(&r, 0).contains("(hand-empty) is true in the first frame"));
    assert!(correct_feedback(&r, 1).contains("the dipstick is never inspected"));
}

#[test]
fn an_execution_failure_is_corrected_with_the_prefix_and_reason() {
    let f = fixture();
    // Without `(at ?p)`, grasp needs no approach: the planner skips move_to and the robot fails.
    let lax =
        DOMAIN.replace(":precondition (and (at ?p) (hand-empty))", ":precondition (hand-empty)");
    assert_ne!(lax, DOMAIN);
    let mut replies = vec![
        ("generate", fenced(&lax, PROBLEM)),
        ("initial_state", OK.to_string()),
        ("plan_semantics", OK.to_string()),
        ("correct", good()),
    ];
    replies.extend((0..5).map(|_| ("evaluate_predicates", NO_ROWS.to_string())));
    let (r, left) = go(&f, replies, &Config::default());
    assert_eq!(left, 0);
    assert_eq!(corrections(&r), [Stage::Execution]);
    let feedback = correct_feedback(&r, 0);
    assert!(feedback.starts_with("Executing the plan on the robot failed at step 1 of 4, `(grasp dipstick)`: the gripper is not at `dipstick`: move to it first."), "{feedback}");
    assert!(
        feedback.contains("The steps before it were executed successfully: none."),
        "{feedback}"
    );
    assert_eq!(r.result.plan, expert());
    assert!(passed(&r, Stage::Execution) && passed(&r, Stage::CrossValidation));
}

#[test]
fn a_predicate_mismatch_is_corrected_and_ends_the_run() {
    let f = fixture();
    let mut replies =
        vec![("generate", good()), ("initial_state", OK.into()), ("plan_semantics", OK.into())];
    replies.push(("evaluate_predicates", NO_ROWS.into()));
    replies.push(("evaluate_predicates", HOLDING_DIFFERS.into()));
    replies.push(("correct", good()));
    // One question at a time, as the paper's loop: nothing is asked after the mismatch.
    let (r, left) = go(&f, replies, &Config { concurrency: 1, ..Config::default() });
    assert_eq!(left, 0);
    assert_eq!(corrections(&r), [Stage::CrossValidation]);
    let feedback = correct_feedback(&r, 0);
    assert!(feedback.starts_with("Cross-validating step 2, `(grasp dipstick)`"), "{feedback}");
    assert!(feedback.contains("The steps before it: (move_to dipstick)."), "{feedback}");
    assert_eq!(r.result.version, Some(1));
}

/// Answers like `inner`, each answer `delay` polls late, counting the answers in flight.
struct Slow<P> {
    inner: P,
    delay: usize,
    in_flight: std::sync::Arc<std::sync::atomic::AtomicUsize>,
    most: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl<P: pipeline::Provider> pipeline::Provider for Slow<P> {
    fn label(&self) -> String {
        self.inner.label()
    }

    fn ask<'a>(
        &'a self,
        question: &'a pipeline::Question,
        tools: &'a mut dyn vlm::ToolSet,
        context: pipeline::Context<'a>,
    ) -> vlm::BoxFuture<'a, Result<pipeline::Reply, pipeline::ProviderError>> {
        use std::sync::atomic::Ordering::SeqCst;
        let answer = self.inner.ask(question, tools, context);
        Box::pin(async move {
            let now = self.in_flight.fetch_add(1, SeqCst) + 1;
            self.most.fetch_max(now, SeqCst);
            let mut waits = self.delay;
            std::future::poll_fn(|cx| {
                if waits == 0 {
                    return std::task::Poll::Ready(());
                }
                waits -= 1;
                cx.waker().wake_by_ref();
                std::task::Poll::Pending
            })
            .await;
            let reply = answer.await;
            self.in_flight.fetch_sub(1, SeqCst);
            reply
        })
    }
}

/// Polls `future` to the end (its futures wake themselves).
fn spin<F: Future>(future: F) -> F::Output {
    let mut future = std::pin::pin!(future);
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    loop {
        if let std::task::Poll::Ready(v) = future.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

#[test]
fn predicate_evaluations_run_concurrently_bounded_and_in_step_order() {
    let f = fixture();
    let mismatch = HOLDING_DIFFERS;
    for concurrency in [1, 2, 4, 8] {
        let mut replies =
            vec![("generate", good()), ("initial_state", OK.into()), ("plan_semantics", OK.into())];
        // Step 2 mismatches; with a batch of n, steps up to n are asked before it is read.
        let asked = concurrency.clamp(2, 5);
        for k in 1..=asked {
            replies.push((
                "evaluate_predicates",
                if k == 2 { mismatch.into() } else { NO_ROWS.into() },
            ));
        }
        replies.push(("correct", good()));
        let most = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let provider = Slow {
            inner: ScriptedProvider::new(replies),
            delay: 3,
            in_flight: Default::default(),
            most: most.clone(),
        };
        let input = Input {
            task: task_text(&f),
            demo: &f.demo,
            scenario: Some(&f.task.scenario),
            start_from: None,
        };
        let config = Config { concurrency, ..Config::default() };
        let r = spin(run(&input, &provider, &NoFrames, &config, &CancelToken::new(), &mut |_| {}));
        assert_eq!(provider.inner.remaining(), 0, "concurrency {concurrency}");
        assert_eq!(most.load(std::sync::atomic::Ordering::SeqCst), concurrency.min(5));
        assert_eq!(corrections(&r), [Stage::CrossValidation], "concurrency {concurrency}");
        assert!(correct_feedback(&r, 0).starts_with("Cross-validating step 2,"));
        // Asked in step order, whatever finished first; verdicts stop at the mismatch.
        let steps: Vec<usize> = r
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Asked {
                    question: pipeline::Question::EvaluatePredicates { step, .. },
                    ..
                } => Some(*step),
                _ => None,
            })
            .collect();
        assert_eq!(steps, (1..=asked).collect::<Vec<_>>(), "concurrency {concurrency}");
        let verdicts = r
            .events
            .iter()
            .filter(|e| matches!(e, Event::Verdict { stage: Stage::CrossValidation, .. }))
            .count();
        assert_eq!(verdicts, 2);
        // The record replays byte for byte at the same concurrency.
        let replay = ReplayProvider::new(&r);
        let again =
            block_on(run(&input, &replay, &NoFrames, &config, &CancelToken::new(), &mut |_| {}));
        assert_eq!(again.to_json(), r.to_json());
    }
}

#[test]
fn an_unusable_reply_is_recorded_and_retried() {
    let f = fixture();
    let mut replies =
        vec![("generate", "Sorry, I can only describe images.".to_string()), ("generate", good())];
    replies.extend(clean_checks());
    let (r, left) = go(&f, replies, &Config::default());
    assert_eq!(left, 0);
    assert_eq!(corrections(&r), [Stage::Generate]);
    let reason = r.events.iter().find_map(|e| {
        if let Event::UnusableReply { reason } = e { Some(reason.clone()) } else { None }
    });
    assert_eq!(
        reason.unwrap(),
        "the reply holds no PDDL domain (`(define (domain NAME) ...)`): it starts with `Sorry, I can only describe images.`"
    );
    // The retry is told what was wrong.
    let mut retry = r.events.iter().filter_map(|e| match e {
        Event::Asked { question: pipeline::Question::Generate { previous_error, .. }, .. } => {
            Some(previous_error.clone())
        }
        _ => None,
    });
    assert_eq!(retry.next_back().unwrap().unwrap(), reason_text());
    assert_eq!(r.result.plan, expert());
}

fn reason_text() -> String {
    "the reply holds no PDDL domain (`(define (domain NAME) ...)`): it starts with `Sorry, I can only describe images.`".into()
}

#[test]
fn a_failed_model_stops_cleanly_with_nothing_lost() {
    let f = fixture();
    let (r, _) = go(&f, vec![], &Config::default());
    assert_eq!(r.result.stopped.as_deref(), Some("PDDLGen gave no usable draft"));
    assert!(r.events.iter().any(|e| matches!(e, Event::Asked { reply: Err(_), .. })));
}

#[test]
fn a_record_replays_byte_for_byte() {
    let f = fixture();
    let broken = DOMAIN.replace("(inspected ?d))", "(inspectd ?d))");
    let mut replies = vec![("generate", fenced(&broken, PROBLEM)), ("correct", good())];
    replies.extend(clean_checks());
    let (r, _) = go(&f, replies, &Config::default());
    let json = r.to_json();
    let back: RunRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let replay = ReplayProvider::new(&back);
    let input = Input {
        task: task_text(&f),
        demo: &f.demo,
        scenario: Some(&f.task.scenario),
        start_from: None,
    };
    let again = block_on(run(
        &input,
        &replay,
        &NoFrames,
        &Config::default(),
        &CancelToken::new(),
        &mut |_| {},
    ));
    assert_eq!(again.to_json(), json);
    // A small record: frames are referenced, not copied.
    assert!(json.len() < 2_000_000, "{} bytes", json.len());
}

#[test]
fn a_cancelled_run_stops_at_the_next_step() {
    let f = fixture();
    let provider = ScriptedProvider::new(vec![("generate", good())]);
    let input = Input {
        task: task_text(&f),
        demo: &f.demo,
        scenario: Some(&f.task.scenario),
        start_from: None,
    };
    let cancel = CancelToken::new();
    cancel.cancel();
    let r = block_on(run(&input, &provider, &NoFrames, &Config::default(), &cancel, &mut |_| {}));
    assert_eq!(r.result.stopped.as_deref(), Some("cancelled"));
    assert_eq!(provider.remaining(), 1, "no model was asked after cancelling");
}

#[test]
fn ablations_skip_what_they_leave_out() {
    let f = fixture();
    let (r, left) = go(
        &f,
        vec![("generate", good())],
        &Config { method: Method::ZeroShot, ..Config::default() },
    );
    assert_eq!(left, 0);
    assert_eq!(r.result.plan, expert());
    assert!(!r.events.iter().any(|e| matches!(e, Event::StageStarted { stage: Stage::Syntax })));
    let replies =
        vec![("generate", good()), ("initial_state", OK.into()), ("plan_semantics", OK.into())];
    let (r, left) = go(&f, replies, &Config { method: Method::Stage1, ..Config::default() });
    assert_eq!(left, 0);
    assert!(!r.events.iter().any(|e| matches!(e, Event::Executed { .. })));
    assert_eq!(r.result.plan, expert());
}

#[test]
fn a_users_own_draft_is_checked_instead_of_generated() {
    let f = fixture();
    let broken = DOMAIN.replace("(inspected ?d))", "(inspectd ?d))");
    let provider = ScriptedProvider::new({
        let mut r = vec![("correct", good())];
        r.extend(clean_checks());
        r
    });
    let input = Input {
        task: task_text(&f),
        demo: &f.demo,
        scenario: Some(&f.task.scenario),
        start_from: Some(pipeline::PddlPair { domain: broken, problem: PROBLEM.into() }),
    };
    let r = block_on(run(
        &input,
        &provider,
        &NoFrames,
        &Config::default(),
        &CancelToken::new(),
        &mut |_| {},
    ));
    assert_eq!(provider.remaining(), 0);
    assert_eq!(corrections(&r), [Stage::Syntax]);
    assert!(
        !r.events.iter().any(|e| matches!(
            e,
            Event::Asked { question: pipeline::Question::Generate { .. }, .. }
        ))
    );
    assert_eq!(r.result.plan, expert());
}
