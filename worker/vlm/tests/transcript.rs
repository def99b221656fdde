//! Transcripts: recording with an injected clock, serde round trips, deterministic replay
//! and clear mismatch errors.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::{block_on, png_part};
use serde_json::{Value, json};
use vlm::{
    ChatRequest, FnToolSet, Message, Part, RecordingClient, ReplayClient, Role, ScriptedClient,
    StepClock, StopReason, ToolSpec, Transcript, TranscriptHandle, VlmClient, VlmError, run_tools,
};

fn tools() -> FnToolSet {
    FnToolSet::new().with(
        ToolSpec::new("count", "Counts objects.", json!({ "type": "object" })),
        |_: &Value| Ok(json!({ "n": 2 })),
    )
}

fn request() -> ChatRequest {
    ChatRequest::new("openai/gpt-4o")
        .with_system("Be brief.")
        .with_message(Message::new(Role::User, vec![Part::text("How many cubes?"), png_part()]))
        .with_tools(tools().specs())
}

fn scripted() -> ScriptedClient {
    let call = Part::ToolCall { id: "c1".into(), name: "count".into(), arguments: json!({}) };
    let mut first =
        ScriptedClient::response(Message::new(Role::Assistant, vec![call]), StopReason::ToolUse);
    first.latency_ms = 812.5;
    ScriptedClient::new(vec![Ok(first), Ok(ScriptedClient::text_response("Two."))])
}

/// A recorded run of the tool loop: two exchanges.
fn record() -> (vlm::Conversation, Transcript) {
    let handle = TranscriptHandle::new();
    let client = RecordingClient::new(scripted(), StepClock::new(1000.0, 0.5), handle.clone());
    let conv = block_on(run_tools(&client, &request(), &mut tools(), 4)).unwrap();
    (conv, handle.snapshot())
}

#[test]
fn every_exchange_is_recorded_with_the_clocks_times() {
    let (conv, transcript) = record();
    assert_eq!(transcript.exchanges.len(), 2);
    let [a, b] = &transcript.exchanges[..] else { panic!() };
    assert_eq!(
        (a.started_ms, a.finished_ms, b.started_ms, b.finished_ms),
        (1000.0, 1000.5, 1001.0, 1001.5)
    );
    assert_eq!(a.request, request());
    assert_eq!(a.result.as_ref().unwrap(), &conv.responses[0]);
    assert_eq!(b.request.messages, conv.messages[..3].to_vec());
}

#[test]
fn errors_are_recorded_too() {
    let handle = TranscriptHandle::new();
    let client = RecordingClient::new(
        ScriptedClient::new(vec![Err(VlmError::Http { status: 500, message: "boom".into() })]),
        StepClock::new(0.0, 1.0),
        handle.clone(),
    );
    assert!(block_on(client.chat(&request())).is_err());
    let t = handle.snapshot();
    assert_eq!(t.exchanges[0].result, Err(VlmError::Http { status: 500, message: "boom".into() }));
    assert_eq!(Transcript::from_json(&t.to_json()).unwrap(), t);
}

#[test]
fn a_transcript_round_trips_through_json() {
    let (_, transcript) = record();
    let text = transcript.to_json();
    assert!(text.contains("iVBORw0KGgowMTIz"), "images are base64");
    assert_eq!(Transcript::from_json(&text).unwrap(), transcript);
    assert!(Transcript::from_json("{\"exchanges\": [{}]}").is_err());
}

#[test]
fn a_replayed_run_is_identical_every_time() {
    let (conv, transcript) = record();
    let transcript = Transcript::from_json(&transcript.to_json()).unwrap();
    for _ in 0..2 {
        let replay = ReplayClient::new(transcript.clone());
        let again = block_on(run_tools(&replay, &request(), &mut tools(), 4)).unwrap();
        assert_eq!(again, conv);
        assert_eq!(again.responses[0].latency_ms, 812.5, "recorded latency is served");
        assert_eq!(replay.remaining(), 0);
    }
}

#[test]
fn a_different_request_is_a_clear_mismatch_and_does_not_advance() {
    let (_, transcript) = record();
    let replay = ReplayClient::new(transcript);
    let mut changed = request();
    changed.messages[0].parts[0] = Part::text("How many bowls?");
    match block_on(replay.chat(&changed)) {
        Err(VlmError::Replay { exchange_idx: 0, detail }) => assert_eq!(
            detail,
            "the request differs from the recorded one at $.messages[0].parts[0].text: \
             recorded \"How many cubes?\", got \"How many bowls?\""
        ),
        other => panic!("{other:?}"),
    }
    let mut changed = request();
    changed.sampling.temperature = Some(0.5);
    match block_on(replay.chat(&changed)) {
        Err(VlmError::Replay { detail, .. }) => {
            assert!(
                detail.ends_with("$.sampling.temperature: recorded nothing, got 0.5"),
                "{detail}"
            )
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(replay.remaining(), 2);
    assert!(block_on(replay.chat(&request())).is_ok(), "the right request is still served");
}

#[test]
fn a_replay_past_the_end_says_so() {
    let replay = ReplayClient::new(Transcript::new());
    let err = block_on(replay.chat(&request())).unwrap_err();
    assert_eq!(err.to_string(), "replay: exchange 0: the transcript has only 0 exchanges");
}
