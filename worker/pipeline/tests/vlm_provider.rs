//! The VLM provider end to end with a scripted chat client (test data in OpenAI's shape):
//! prompts carry the stage text and the frames as images, predicate evaluation runs the
//! tool loop (a proximity call answered from the demo's geometry), and a failing model is a
//! recorded error, not a crash.

#![cfg(not(target_arch = "wasm32"))] // Native tests.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use pipeline::run::event::Event;
use pipeline::{
    CancelToken, Config, FrameRef, FrameSource, Input, Method, TaskText, VlmProvider, run,
};
use record::Style;
use vlm::{Message, Part, Role, ScriptedClient, StopReason, VlmError};

const DOMAIN: &str = include_str!("../../../assets/pddl/engine/domain.pddl");
const PROBLEM: &str = include_str!("../../../assets/pddl/engine/check-oil.pddl");

fn block_on<F: Future>(future: F) -> F::Output {
    run::ready::now(future).expect("the provider answers at once")
}

/// Demo frames as tiny PNGs; execution frames unavailable (no renderer in this test).
struct Frames(Vec<u8>);

impl FrameSource for Frames {
    fn png<'a>(
        &'a self,
        frame: FrameRef,
        _execution: Option<&'a sim::Execution>,
    ) -> vlm::BoxFuture<'a, Option<Vec<u8>>> {
        let png = matches!(frame, FrameRef::Demo { .. }).then(|| self.0.clone());
        Box::pin(async move { png })
    }
}

fn text(t: &str) -> Result<vlm::ChatResponse, VlmError> {
    Ok(ScriptedClient::text_response(t))
}

/// Check the oil, recorded with seed 0, each frame a tiny grey PNG (also returned).
fn check_oil() -> (grading::Task, demo::Demo, Vec<u8>) {
    let task = grading::builtin_task("check-oil").unwrap();
    let rec = record::record(&task, 0, &Style::human()).unwrap();
    let d = record::draft(&task, &rec, 1.0);
    let png = render::Image::filled(8, 6, [40, 40, 40, 255]).to_png().unwrap();
    let n = d.frame_samples.len();
    let demo = d.finish(vec![png.clone(); n]).unwrap().demo;
    (task, demo, png)
}

#[test]
fn prompts_carry_frames_and_predicates_use_the_tools() {
    let (task, demo, png) = check_oil();
    let ok = "{\"mismatches\": []}";
    let no_rows = "{\"atoms\": []}";
    let tool_call = ScriptedClient::response(
        Message::new(
            Role::Assistant,
            vec![Part::ToolCall {
                id: "c1".into(),
                name: "proximity".into(),
                arguments: serde_json::json!({"entities": ["gripper", "dipstick"], "keyframe": {"of": "execution", "sample": 0}, "threshold_m": 0.05}),
            }],
        ),
        StopReason::ToolUse,
    );
    let mut replies = vec![
        text(&format!("```pddl\n{DOMAIN}\n```\n```pddl\n{PROBLEM}\n```")),
        text(ok),
        text(ok),
        Ok(tool_call),
        text(no_rows),
    ];
    replies.extend((0..4).map(|_| text(no_rows)));
    let client = ScriptedClient::new(replies);
    let provider =
        VlmProvider::new(client, "openai/gpt-4o", "openai/gpt-4o (scripted client: test data)");
    let input = Input::new(&demo, Some(&task.scenario));
    let r = block_on(run(
        &input,
        &provider,
        &Frames(png),
        &Config { method: Method::PddlArt, ..Config::default() },
        &CancelToken::new(),
        &mut |_| {},
    ));
    assert_eq!(r.result.plan.len(), 5, "{:?}", r.result);
    // Which requests went out.
    let reqs = provider_requests(&provider);
    assert_eq!(reqs.len(), 9);
    let images = |k: usize| {
        reqs[k].messages[0].parts.iter().filter(|p| matches!(p, Part::Image { .. })).count()
    };
    let first_text = reqs[0].messages[0].text();
    assert!(first_text.contains("The robot's actions (names only"), "{first_text}");
    assert!(first_text.contains("move_to, grasp, release"), "{first_text}");
    assert_eq!(images(0), demo.meta.keyframes.len().min(demo.frames.len()) + 2 - dup(&demo));
    assert_eq!(images(1), 1, "the initial-state check shows v0");
    assert!(reqs[1].messages[0].text().contains("(:init (hand-empty)"));
    assert_eq!(images(2), 0, "the plan check is text only");
    assert!(reqs[2].messages[0].text().contains("1. (move_to dipstick)"));
    // Predicate evaluation: tools offered, demo frames as images, execution frames named.
    assert_eq!(
        reqs[3].tools.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(),
        ["proximity", "temporal"]
    );
    assert_eq!(images(3), 2);
    assert!(
        reqs[3].messages[0]
            .text()
            .contains("(frame {\"of\":\"execution\",\"sample\":6} is not available)"),
        "{}",
        reqs[3].messages[0].text()
    );
    // The tool ran on the execution's geometry and its result went back to the model.
    let result = reqs[4].messages.iter().flat_map(|m| &m.parts).find_map(|p| match p {
        Part::ToolResult { content, is_error, .. } => Some((content.clone(), *is_error)),
        _ => None,
    });
    let (content, is_error) = result.unwrap();
    assert!(!is_error, "{content}");
    assert!(content["distance_m"].as_f64().unwrap() > 0.1, "{content}");
    assert_eq!(content["within_threshold"], false);
    // And the run record keeps the call with its result.
    let calls: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Asked { reply: Ok(reply), .. } if !reply.tool_calls.is_empty() => {
                Some(reply.tool_calls.clone())
            }
            _ => None,
        })
        .collect();
    assert_eq!(calls.len(), 1);
    assert_eq!(calls[0][0].name, "proximity");
}

/// Keyframes whose frame is the first or last frame (counted once).
fn dup(demo: &demo::Demo) -> usize {
    let first = demo.frames.first().map(|f| f.sample);
    let last = demo.frames.last().map(|f| f.sample);
    demo.meta.keyframes.iter().filter(|k| Some(k.sample) == first || Some(k.sample) == last).count()
}

fn provider_requests(p: &VlmProvider<ScriptedClient>) -> Vec<vlm::ChatRequest> {
    p.client().requests()
}

#[test]
fn a_failing_model_is_a_recorded_error() {
    let task = grading::builtin_task("check-oil").unwrap();
    let rec = record::record(&task, 0, &Style::exact()).unwrap();
    let d = record::draft(&task, &rec, 0.5);
    let png = render::Image::filled(8, 6, [0, 0, 0, 255]).to_png().unwrap();
    let n = d.frame_samples.len();
    let demo = d.finish(vec![png.clone(); n]).unwrap().demo;
    let client = ScriptedClient::new(vec![Err(VlmError::Timeout)]);
    let provider = VlmProvider::new(client, "m", "m (scripted client: test data)");
    let input = Input {
        task: TaskText {
            description: "d".into(),
            actions: vec!["move_to".into()],
            objects: vec![],
        },
        demo: &demo,
        scenario: None,
        start_from: None,
    };
    let r = block_on(run(
        &input,
        &provider,
        &Frames(png),
        &Config::default(),
        &CancelToken::new(),
        &mut |_| {},
    ));
    assert!(r.result.stopped.is_some());
    let err = r.events.iter().find_map(|e| match e {
        Event::Asked { reply: Err(e), .. } => Some(e.to_string()),
        _ => None,
    });
    assert!(err.unwrap().starts_with("the model failed: "), "the error is kept");
}

#[test]
fn the_temporal_tool_reports_what_earlier_steps_observed_on_each_side() {
    let (task, demo, png) = check_oil();
    let ok = "{\"mismatches\": []}";
    // Step 1's table: `(inspected dipstick)` judged false on both sides, and an extra row the
    // model added (kept, and observed as any other).
    let step1 = "{\"atoms\": [{\"atom\": \"(not (inspected dipstick))\", \"when\": \"after\", \"demo\": true, \"execution\": true}, {\"atom\": \"(hand-empty)\", \"when\": \"after\", \"demo\": true, \"execution\": null}]}";
    let ask = |atom: &str, step: u64| {
        ScriptedClient::response(
            Message::new(
                Role::Assistant,
                vec![Part::ToolCall {
                    id: format!("t{step}"),
                    name: "temporal".into(),
                    arguments: serde_json::json!({"atom": atom, "step": step}),
                }],
            ),
            StopReason::ToolUse,
        )
    };
    let mut replies = vec![
        text(&format!("```pddl\n{DOMAIN}\n```\n```pddl\n{PROBLEM}\n```")),
        text(ok),
        text(ok),
        text(step1),
        Ok(ask("(inspected dipstick)", 1)),
        text("{\"atoms\": []}"),
        Ok(ask("(inspected dipstick)", 0)),
        text("{\"atoms\": []}"),
    ];
    replies.extend((0..2).map(|_| text("{\"atoms\": []}")));
    let client = ScriptedClient::new(replies);
    let provider =
        VlmProvider::new(client, "openai/gpt-4o", "openai/gpt-4o (scripted client: test data)");
    let input = Input::new(&demo, Some(&task.scenario));
    let config = Config { method: Method::PddlArt, concurrency: 1, ..Config::default() };
    let r =
        block_on(run(&input, &provider, &Frames(png), &config, &CancelToken::new(), &mut |_| {}));
    assert_eq!(r.result.plan.len(), 5, "{:?}", r.result);
    let results: Vec<serde_json::Value> = r
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Asked { reply: Ok(reply), .. } => Some(reply.tool_calls.clone()),
            _ => None,
        })
        .flatten()
        .map(|c| c.result.unwrap())
        .collect();
    // After step 1: what step 1's table observed, on each side.
    assert_eq!(results[0]["demo"], serde_json::json!({"value": false, "observed": "after step 1"}));
    assert_eq!(results[0]["execution"], results[0]["demo"]);
    assert_eq!(results[0]["initial_state"], false);
    // The initial state: nothing observed yet; the problem's `:init` only.
    assert_eq!(results[1]["demo"], serde_json::Value::Null);
    assert_eq!(results[1]["initial_state"], false);
    // The table is in the record, the asked rows first, an unanswered row not judged.
    let tables: Vec<&Vec<pipeline::checks::predicate_table::AtomRow>> = r
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Verdict { table, step: Some(_), .. } => Some(table),
            _ => None,
        })
        .collect();
    assert_eq!(tables.len(), 5);
    let hand = tables[0].iter().find(|row| row.atom == "(hand-empty)").unwrap();
    assert_eq!((hand.demo, hand.execution), (Some(true), None));
    assert!(tables[1].iter().all(|row| row.demo.is_none() && row.reason == "not in the reply"));
}
