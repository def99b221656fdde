//! The wire format and the tool loop in a browser (wasm-bindgen-test, headless Chromium):
//! encoding, decoding, streaming and a scripted tool-call conversation.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use serde_json::{Value, json};
use vlm::openai::{StreamAccumulator, decode_response, encode_request};
use vlm::{
    ChatRequest, FnToolSet, ImageType, Message, Outcome, Part, RecordingClient, ReplayClient, Role,
    ScriptedClient, StepClock, StopReason, ToolSpec, TranscriptHandle, run_tools,
};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

fn request() -> ChatRequest {
    ChatRequest::new("openai/gpt-4o")
        .with_message(Message::new(
            Role::User,
            vec![
                Part::text("Where is the cube?"),
                Part::image(ImageType::Png, &b"\x89PNG\r\n\x1a\n0123"[..]),
            ],
        ))
        .with_tools(vec![ToolSpec::new(
            "locate",
            "Where an object is.",
            json!({ "type": "object" }),
        )])
}

fn tools() -> FnToolSet {
    FnToolSet::new().with(
        ToolSpec::new("locate", "Where an object is.", json!({ "type": "object" })),
        |args: &Value| match args["object"].as_str() {
            Some("cube") => Ok(json!({ "x_m": 0.1, "y_m": 0.2 })),
            _ => Err("unknown object".into()),
        },
    )
}

#[wasm_bindgen_test]
fn a_request_with_an_image_encodes_to_a_data_url() {
    let body = encode_request(&request(), false);
    assert_eq!(
        body["messages"][0]["content"][1],
        json!({ "type": "image_url", "image_url": { "url": "data:image/png;base64,iVBORw0KGgowMTIz" } })
    );
    assert_eq!(body["tools"][0]["function"]["name"], "locate");
}

#[wasm_bindgen_test]
fn a_tool_call_reply_decodes_and_streams() {
    let body = br#"{"model":"gpt-4o","choices":[{"message":{"content":null,"tool_calls":[{"id":"c","type":"function","function":{"name":"locate","arguments":"{\"object\":\"cube\"}"}}]},"finish_reason":"tool_calls"}]}"#;
    let r = decode_response(body).unwrap();
    assert_eq!(r.stop_reason, StopReason::ToolUse);
    assert_eq!(r.message.tool_calls().next(), Some(("c", "locate", &json!({ "object": "cube" }))));

    let mut acc = StreamAccumulator::new();
    acc.feed(b"data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"on the ta").unwrap();
    acc.feed(b"ble\"},\"finish_reason\":\"stop\"}]}\n\ndata: [DONE]\n\n").unwrap();
    assert_eq!(acc.finish().unwrap().message.text(), "on the table");
}

#[wasm_bindgen_test]
async fn the_tool_loop_runs_with_a_scripted_client_and_replays() {
    let calls = Message::new(
        Role::Assistant,
        vec![
            Part::ToolCall {
                id: "c1".into(),
                name: "locate".into(),
                arguments: json!({ "object": "cube" }),
            },
            Part::ToolCall { id: "c2".into(), name: "locate".into(), arguments: json!("{oops") },
        ],
    );
    let client = ScriptedClient::new(vec![
        Ok(ScriptedClient::response(calls, StopReason::ToolUse)),
        Ok(ScriptedClient::text_response("At (0.1, 0.2).")),
    ]);
    let handle = TranscriptHandle::new();
    let recorder = RecordingClient::new(client, StepClock::new(0.0, 1.0), handle.clone());
    let conv = run_tools(&recorder, &request(), &mut tools(), 4).await.unwrap();
    assert_eq!(conv.outcome, Outcome::Finished);
    assert_eq!(conv.final_text(), "At (0.1, 0.2).");
    match &conv.messages[2].parts[1] {
        Part::ToolResult { is_error, .. } => assert!(*is_error),
        other => panic!("{other:?}"),
    }

    let transcript = vlm::Transcript::from_json(&handle.snapshot().to_json()).unwrap();
    let replay = ReplayClient::new(transcript);
    let again = run_tools(&replay, &request(), &mut tools(), 4).await.unwrap();
    assert_eq!(again, conv);
}
