//! The SSE accumulator on realistic OpenAI chunk sequences: text, tool calls split over
//! chunks, any byte split, truncation, error events.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use serde_json::json;
use vlm::openai::StreamAccumulator;
use vlm::{ChatResponse, Part, StopReason, Usage, VlmError};

/// A text reply as OpenAI streams it, with `stream_options.include_usage`.
const TEXT_STREAM: &str = concat!(
    "data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"system_fingerprint\":\"fp_1\",\"choices\":[{\"index\":0,\"delta\":{\"role\":\"assistant\",\"content\":\"\",\"refusal\":null},\"logprobs\":null,\"finish_reason\":null}],\"usage\":null}\n\n",
    "data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"choices\":[{\"index\":0,\"delta\":{\"content\":\"The cube\"},\"logprobs\":null,\"finish_reason\":null}],\"usage\":null}\n\n",
    "data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"choices\":[{\"index\":0,\"delta\":{\"content\":\" is in the bowl – ✓.\"},\"logprobs\":null,\"finish_reason\":null}],\"usage\":null}\n\n",
    "data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"choices\":[{\"index\":0,\"delta\":{},\"logprobs\":null,\"finish_reason\":\"stop\"}],\"usage\":null}\n\n",
    "data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"choices\":[],\"usage\":{\"prompt_tokens\":19,\"completion_tokens\":8,\"total_tokens\":27}}\n\n",
    "data: [DONE]\n\n",
);

/// Two parallel tool calls; the arguments arrive in pieces, interleaved between the calls.
const TOOL_STREAM: &str = concat!(
    "data: {\"choices\":[{\"index\":0,\"delta\":{\"role\":\"assistant\",\"content\":null,\"tool_calls\":[{\"index\":0,\"id\":\"call_A\",\"type\":\"function\",\"function\":{\"name\":\"distance\",\"arguments\":\"\"}}]},\"finish_reason\":null}],\"model\":\"gpt-4o\"}\n\n",
    "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":0,\"function\":{\"arguments\":\"{\\\"a\\\": \\\"cu\"}}]},\"finish_reason\":null}]}\n\n",
    "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":1,\"id\":\"call_B\",\"type\":\"function\",\"function\":{\"name\":\"above\",\"arguments\":\"{\\\"x\\\"\"}}]},\"finish_reason\":null}]}\n\n",
    "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":0,\"function\":{\"arguments\":\"be\\\", \\\"b\\\": \\\"bowl\\\"}\"}}]},\"finish_reason\":null}]}\n\n",
    "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":1,\"function\":{\"arguments\":\": 1}\"}}]},\"finish_reason\":null}]}\n\n",
    "data: {\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"tool_calls\"}]}\n\n",
    "data: {\"choices\":[],\"usage\":{\"prompt_tokens\":50,\"completion_tokens\":20}}\n\n",
    "data: [DONE]\n\n",
);

fn accumulate(chunks: &[&[u8]]) -> Result<ChatResponse, VlmError> {
    let mut acc = StreamAccumulator::new();
    for chunk in chunks {
        acc.feed(chunk)?;
    }
    acc.finish()
}

/// The stream fed in pieces of `size` bytes (splitting lines and UTF-8 characters).
fn in_pieces(stream: &str, size: usize) -> Result<ChatResponse, VlmError> {
    let pieces: Vec<&[u8]> = stream.as_bytes().chunks(size).collect();
    accumulate(&pieces)
}

#[test]
fn a_text_stream_assembles_text_usage_and_stop_reason() {
    let r = accumulate(&[TEXT_STREAM.as_bytes()]).unwrap();
    assert_eq!(r.message.text(), "The cube is in the bowl – ✓.");
    assert_eq!(r.message.parts.len(), 1);
    assert_eq!(r.stop_reason, StopReason::EndTurn);
    assert_eq!(r.usage, Usage { input_tokens: 19, output_tokens: 8 });
    assert_eq!(r.model, "gpt-4o-mini");
}

#[test]
fn any_split_of_the_bytes_gives_the_same_response() {
    let whole = accumulate(&[TEXT_STREAM.as_bytes()]).unwrap();
    for size in [1, 2, 3, 7, 64, 1000] {
        assert_eq!(in_pieces(TEXT_STREAM, size).unwrap(), whole, "pieces of {size} bytes");
    }
    let whole = accumulate(&[TOOL_STREAM.as_bytes()]).unwrap();
    for size in [1, 5, 33] {
        assert_eq!(in_pieces(TOOL_STREAM, size).unwrap(), whole, "pieces of {size} bytes");
    }
}

#[test]
fn tool_calls_split_over_chunks_are_assembled_by_index() {
    let r = accumulate(&[TOOL_STREAM.as_bytes()]).unwrap();
    assert_eq!(r.stop_reason, StopReason::ToolUse);
    assert_eq!(r.usage, Usage { input_tokens: 50, output_tokens: 20 });
    assert_eq!(
        r.message.parts,
        vec![
            Part::ToolCall {
                id: "call_A".into(),
                name: "distance".into(),
                arguments: json!({ "a": "cube", "b": "bowl" }),
            },
            Part::ToolCall {
                id: "call_B".into(),
                name: "above".into(),
                arguments: json!({ "x": 1 })
            },
        ]
    );
}

#[test]
fn a_stream_cut_before_the_finish_is_truncated() {
    let cut = TEXT_STREAM.find("data: {\"id\":\"chatcmpl-1\",\"object\":\"chat.completion.chunk\",\"created\":1,\"model\":\"gpt-4o-mini\",\"choices\":[{\"index\":0,\"delta\":{},").unwrap();
    assert_eq!(in_pieces(&TEXT_STREAM[..cut], 10), Err(VlmError::TruncatedStream));
    // Cut in the middle of a line.
    assert_eq!(in_pieces(&TEXT_STREAM[..cut + 40], 10), Err(VlmError::TruncatedStream));
    let cut = TOOL_STREAM.find("data: {\"choices\":[{\"index\":0,\"delta\":{},").unwrap();
    assert_eq!(in_pieces(&TOOL_STREAM[..cut], 3), Err(VlmError::TruncatedStream));
    assert_eq!(accumulate(&[]), Err(VlmError::TruncatedStream));
}

#[test]
fn a_finish_reason_without_done_or_final_newline_is_enough() {
    let stream = "data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"ok\"},\"finish_reason\":\"stop\"}]}";
    let r = accumulate(&[stream.as_bytes()]).unwrap();
    assert_eq!(r.message.text(), "ok");
}

#[test]
fn crlf_comments_other_fields_and_later_choices_are_ignored() {
    let stream = concat!(
        ": keep-alive\r\n\r\n",
        "id: 1\r\nevent: message\r\nretry: 1000\r\n",
        "data: {\"choices\":[{\"index\":1,\"delta\":{\"content\":\"other\"}},{\"index\":0,\"delta\":{\"content\":\"mine\"}}]}\r\n\r\n",
        "data:{\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"length\"}]}\r\n\r\n",
        "data: [DONE]\r\n\r\n",
        "data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"after done\"}}]}\r\n\r\n",
    );
    let r = accumulate(&[stream.as_bytes()]).unwrap();
    assert_eq!(r.message.text(), "mine");
    assert_eq!(r.stop_reason, StopReason::MaxTokens);
}

#[test]
fn a_multi_line_data_event_is_joined() {
    let mut acc = StreamAccumulator::new();
    acc.feed_line("data: {\"choices\":[{\"index\":0,").unwrap();
    acc.feed_line("data: \"delta\":{\"content\":\"joined\"},\"finish_reason\":\"stop\"}]}")
        .unwrap();
    acc.feed_line("").unwrap();
    assert!(acc.is_finished());
    assert!(!acc.is_done());
    assert_eq!(acc.text(), "joined");
    assert_eq!(acc.finish().unwrap().message.text(), "joined");
}

#[test]
fn error_events_end_the_stream_with_their_error() {
    let openai = "data: {\"error\":{\"message\":\"The server had an error\",\"type\":\"server_error\",\"code\":null}}\n\n";
    assert_eq!(
        accumulate(&[
            TEXT_STREAM.split_inclusive("\n\n").next().unwrap().as_bytes(),
            openai.as_bytes()
        ]),
        Err(VlmError::Http { status: 502, message: "The server had an error".into() })
    );
    let truncated = "event: error\ndata: {\"error\":{\"message\":\"upstream closed\",\"type\":\"truncated_stream\"}}\n\n";
    assert_eq!(accumulate(&[truncated.as_bytes()]), Err(VlmError::TruncatedStream));
    let plain = "event: error\ndata: upstream went away\n\n";
    assert_eq!(
        accumulate(&[plain.as_bytes()]),
        Err(VlmError::Http { status: 502, message: "upstream went away".into() })
    );
    // The pddl-art proxy's codes for a broken upstream stream.
    let event = |code: &str| {
        format!(
            "data: {{\"error\":{{\"message\":\"anthropic's stream broke off: it\",\"type\":\"upstream_error\",\"code\":\"{code}\"}}}}\n\n"
        )
    };
    let broken = |code: &str| accumulate(&[event(code).as_bytes()]);
    assert_eq!(broken("upstream_stream_truncated"), Err(VlmError::TruncatedStream));
    let message = "anthropic's stream broke off: it".to_owned();
    assert_eq!(
        broken("upstream_malformed"),
        Err(VlmError::MalformedReply { detail: message.clone() })
    );
    assert_eq!(
        broken("upstream_timeout"),
        Err(VlmError::Http { status: 504, message: message.clone() })
    );
    assert_eq!(broken("upstream_stream_error"), Err(VlmError::Http { status: 502, message }));
    let limited = "data: {\"error\":{\"message\":\"slow down\",\"type\":\"rate_limit_exceeded\",\"retry_after_secs\":3}}\n\n";
    assert_eq!(
        accumulate(&[limited.as_bytes()]),
        Err(VlmError::RateLimited { retry_after_secs: Some(3.0) })
    );
}

#[test]
fn garbage_in_a_stream_is_a_malformed_reply() {
    let garbage = "data: {\"choices\": [oops\n\n";
    assert!(matches!(accumulate(&[garbage.as_bytes()]), Err(VlmError::MalformedReply { .. })));
    assert!(matches!(accumulate(&[b"data: \xff\xfe\n\n"]), Err(VlmError::MalformedReply { .. })));
}

#[test]
fn tool_calls_without_indices_are_told_apart_by_id() {
    // Some servers send each call whole, without `index`.
    let stream = concat!(
        "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"id\":\"a\",\"function\":{\"name\":\"f\",\"arguments\":\"{}\"}}]}}]}\n\n",
        "data: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"id\":\"b\",\"function\":{\"name\":\"g\",\"arguments\":{\"k\":2}}}]},\"finish_reason\":\"tool_calls\"}]}\n\n",
    );
    let r = accumulate(&[stream.as_bytes()]).unwrap();
    let calls: Vec<_> = r.message.tool_calls().collect();
    assert_eq!(calls, vec![("a", "f", &json!({})), ("b", "g", &json!({ "k": 2 }))]);
}
