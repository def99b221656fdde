//! The tool-call loop with a scripted client: results go back to the model, malformed
//! arguments and unknown tools become error results, the round cap ends the loop.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::block_on;
use serde_json::{Value, json};
use vlm::{
    ChatRequest, ChatResponse, FnToolSet, Message, Outcome, Part, Role, ScriptedClient, StopReason,
    ToolSpec, Usage, VlmClient, VlmError, run_tools,
};

fn tools() -> FnToolSet {
    FnToolSet::new()
        .with(
            ToolSpec::new(
                "distance",
                "Distance between two objects, in metres.",
                json!({ "type": "object", "properties": { "a": {}, "b": {} }, "required": ["a", "b"] }),
            ),
            |args: &Value| match (args["a"].as_str(), args["b"].as_str()) {
                (Some("cube"), Some("bowl")) => Ok(json!({ "distance_m": 0.25 })),
                (Some(a), Some(b)) => Err(format!("no object named `{a}` or `{b}`")),
                _ => Err("`a` and `b` must be object names".into()),
            },
        )
        .with(ToolSpec::new("now", "The time step.", json!({ "type": "object" })), |_: &Value| {
            Ok(json!(3))
        })
}

fn call(id: &str, name: &str, arguments: Value) -> Part {
    Part::ToolCall { id: id.into(), name: name.into(), arguments }
}

fn calls_reply(parts: Vec<Part>) -> ChatResponse {
    ScriptedClient::response(Message::new(Role::Assistant, parts), StopReason::ToolUse)
}

fn request() -> ChatRequest {
    ChatRequest::new("m")
        .with_message(Message::user_text("Is the cube near the bowl?"))
        .with_tools(tools().specs())
}

fn result_of(message: &Message, idx: usize) -> (&str, &Value, bool) {
    match &message.parts[idx] {
        Part::ToolResult { call_id, content, is_error } => (call_id, content, *is_error),
        other => panic!("not a tool result: {other:?}"),
    }
}

#[test]
fn tool_results_malformed_arguments_and_unknown_tools_go_back_to_the_model() {
    let client = ScriptedClient::new(vec![
        Ok(calls_reply(vec![
            Part::text("Measuring."),
            call("c1", "distance", json!({ "a": "cube", "b": "bowl" })),
            call("c2", "distance", json!("{\"a\": \"cube\"")),
            call("c3", "teleport", json!({})),
            call("c4", "distance", json!({ "a": "cube", "b": "moon" })),
        ])),
        Ok(ScriptedClient::text_response("Yes: 0.25 m.")),
    ]);
    let mut tools = tools();
    let conv = block_on(run_tools(&client, &request(), &mut tools, 5)).unwrap();

    assert_eq!(conv.outcome, Outcome::Finished);
    assert_eq!(conv.final_text(), "Yes: 0.25 m.");
    assert_eq!(conv.responses.len(), 2);
    assert_eq!(conv.usage, Usage { input_tokens: 20, output_tokens: 10 });
    assert_eq!(conv.n_tool_calls(), 4);
    assert_eq!(conv.messages.len(), 4, "question, calls, results, answer");
    assert_eq!(conv.last_response().unwrap().provider, "scripted (test data)");

    let results = &conv.messages[2];
    assert_eq!(results.role, Role::Tool);
    assert_eq!(result_of(results, 0), ("c1", &json!({ "distance_m": 0.25 }), false));
    let (id, content, is_error) = result_of(results, 1);
    assert_eq!((id, is_error), ("c2", true));
    let text = content.as_str().unwrap();
    assert!(text.contains("arguments of `distance` must be a JSON object"), "{text}");
    assert!(text.contains("{\"a\": \"cube\""), "{text}");
    let (id, content, is_error) = result_of(results, 2);
    assert_eq!((id, is_error), ("c3", true));
    assert_eq!(content, &json!("unknown tool `teleport`; the available tools are: distance, now"));
    assert_eq!(result_of(results, 3), ("c4", &json!("no object named `cube` or `moon`"), true));

    // The second request carried the whole conversation.
    let requests = client.requests();
    assert_eq!(requests.len(), 2);
    assert_eq!(requests[0], request());
    assert_eq!(requests[1].messages, conv.messages[..3].to_vec());
    assert_eq!(requests[1].tools, request().tools);
}

#[test]
fn the_round_cap_ends_a_model_that_keeps_calling_tools() {
    let replies = (0..5).map(|i| Ok(calls_reply(vec![call(&format!("c{i}"), "now", json!({}))])));
    let client = ScriptedClient::new(replies.collect());
    let conv = block_on(run_tools(&client, &request(), &mut tools(), 3)).unwrap();
    assert_eq!(conv.outcome, Outcome::MaxRounds { max_rounds: 3, unanswered_calls: 1 });
    assert_eq!(client.requests().len(), 3);
    assert_eq!(conv.n_tool_calls(), 2, "the last round's call is not run");
    assert_eq!(conv.messages.last().unwrap().role, Role::Assistant);

    let conv = block_on(run_tools(&client, &request(), &mut tools(), 0)).unwrap();
    assert_eq!(conv.outcome, Outcome::MaxRounds { max_rounds: 0, unanswered_calls: 0 });
    assert!(conv.responses.is_empty());
    assert_eq!(client.requests().len(), 3, "no call with a cap of 0");
}

#[test]
fn an_exchange_error_ends_the_loop_with_that_error() {
    let client = ScriptedClient::new(vec![
        Ok(calls_reply(vec![call("c1", "now", json!({}))])),
        Err(VlmError::RateLimited { retry_after_secs: Some(1.0) }),
    ]);
    let out = block_on(run_tools(&client, &request(), &mut tools(), 5));
    assert_eq!(out, Err(VlmError::RateLimited { retry_after_secs: Some(1.0) }));
}

#[test]
fn a_scripted_client_out_of_replies_says_so() {
    let client = ScriptedClient::new(vec![]);
    match block_on(client.chat(&request())) {
        Err(VlmError::Replay { exchange_idx: 0, detail }) => {
            assert!(detail.contains("no reply left"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_loop_runs_behind_a_trait_object_and_is_send_natively() {
    let client = ScriptedClient::new(vec![Ok(ScriptedClient::text_response("done"))]);
    let dyn_client: &dyn VlmClient = &client;
    let mut tools = tools();
    let req = request();
    let future = run_tools(dyn_client, &req, &mut tools, 2);
    #[cfg(not(target_arch = "wasm32"))]
    fn assert_send<T: Send>(_: &T) {}
    #[cfg(not(target_arch = "wasm32"))]
    assert_send(&future);
    assert_eq!(block_on(future).unwrap().final_text(), "done");
}

#[test]
fn fixture_bodies_in_openai_format_make_a_scripted_client() {
    let body = r#"{"model":"gpt-4o","choices":[{"message":{"content":"from a file"},"finish_reason":"stop"}]}"#;
    let client = ScriptedClient::from_openai_bodies(&[body]).unwrap();
    let r = block_on(client.chat(&request())).unwrap();
    assert_eq!(r.message.text(), "from a file");
    assert_eq!(r.provider, "scripted (test data)");
    assert!(ScriptedClient::from_openai_bodies(&["nope"]).is_err());
}
