//! The engine's client (`vlm_http::HttpClient`, OpenAI Chat Completions) against the real
//! `pddl-art-proxy` binary against a fake upstream on 127.0.0.1 in each provider's wire
//! format (OpenAI, Anthropic, Gemini), plain and streamed: text, images (the exact upstream
//! request), the tool-call loop over two rounds, and errors as the engine sees them.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::io::Read;
use std::process::{Child, Command, Stdio};

use common::scenario::{COMPLETION_TOKENS, FAIL_MESSAGE, PROMPT_TOKENS};
use common::*;
use serde_json::{Value, json};
use vlm::{
    ChatRequest, ChatResponse, Conversation, FnToolSet, ImageType, Message, Outcome, Part, Role,
    StopReason, ToolSpec, Usage, VlmClient, VlmError, run_tools,
};
use vlm_http::{HttpClient, HttpConfig};

/// The proxy's bearer token in these tests (the engine client sends it).
const TOKEN: &str = "engine-client-token-5e1d9a";

/// A PNG signature and four bytes (base64 `iVBORw0KGgowMTIz`).
const PNG: &[u8] = b"\x89PNG\r\n\x1a\n0123";
const PNG_BASE64: &str = "iVBORw0KGgowMTIz";
/// A JPEG signature and four bytes (base64 `/9j/4GpwZw==`).
const JPEG: &[u8] = b"\xff\xd8\xff\xe0jpg";
const JPEG_BASE64: &str = "/9j/4GpwZw==";

/// The three built-in endpoints and the model each test asks for.
const MODELS: [(&str, &str); 3] =
    [("openai", "scn-gpt"), ("anthropic", "scn-claude"), ("gemini", "scn-gemini")];

/// The real proxy binary, started on a free loopback port; killed when dropped.
struct Proxy {
    child: Option<Child>,
    url: String,
}

impl Proxy {
    /// Starts `pddl-art-proxy --listen 127.0.0.1:0` with the three providers' keys and base
    /// URLs pointing at `upstream`, and the bearer token [`TOKEN`].
    async fn start(upstream: &FakeUpstream) -> Proxy {
        let mut command = Command::new(env!("CARGO_BIN_EXE_pddl-art-proxy"));
        command
            .args(["--listen", "127.0.0.1:0"])
            .env_clear()
            .env("RUST_LOG", "debug")
            .env("PDDL_ART_PROXY_TOKEN", TOKEN)
            .env("OPENAI_API_KEY", OPENAI_KEY)
            .env("OPENAI_BASE_URL", format!("{}/v1", upstream.url()))
            .env("ANTHROPIC_API_KEY", ANTHROPIC_KEY)
            .env("ANTHROPIC_BASE_URL", upstream.url())
            .env("GEMINI_API_KEY", GEMINI_KEY)
            .env("GEMINI_BASE_URL", upstream.url())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let (child, url) = start_binary(command).await;
        Proxy { child: Some(child), url }
    }

    /// An engine client for this proxy.
    fn client(&self, stream: bool, token: Option<&str>) -> HttpClient {
        HttpClient::new(HttpConfig {
            base_url: format!("{}/v1", self.url),
            api_key_or_token: token.map(str::to_owned),
            timeout_secs: 10.0,
            stream,
            provider: None,
        })
        .unwrap()
    }

    /// Stops the proxy and returns its log (stderr).
    fn stop(mut self) -> String {
        let mut child = self.child.take().unwrap();
        child.kill().unwrap();
        let mut log = String::new();
        child.stderr.take().unwrap().read_to_string(&mut log).unwrap();
        child.wait().unwrap();
        log
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        if let Some(child) = &mut self.child {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn tools() -> FnToolSet {
    let object = json!({"type": "object", "properties": {"object": {"type": "string"}}, "required": ["object"]});
    let pair = json!({"type": "object", "properties": {"a": {"type": "string"}, "b": {"type": "string"}}, "required": ["a", "b"]});
    FnToolSet::new()
        .with(ToolSpec::new("locate", "Where an object is, in metres.", object), |args: &Value| {
            match args["object"].as_str() {
                Some("cube") => Ok(json!({"x_m": 0.1, "y_m": 0.2})),
                Some("bowl") => Ok(json!({"x_m": 0.3, "y_m": 0.4})),
                _ => Err("unknown object".to_owned()),
            }
        })
        .with(ToolSpec::new("near", "Whether two objects are close.", pair), |args: &Value| {
            Ok(json!({"near": args["a"] == "cube" && args["b"] == "bowl"}))
        })
}

fn usage() -> Usage {
    Usage { input_tokens: PROMPT_TOKENS, output_tokens: COMPLETION_TOKENS }
}

fn assert_reply(response: &ChatResponse, endpoint: &str, model: &str, text: &str) {
    assert_eq!(response.message.role, Role::Assistant);
    assert_eq!(response.message.text(), text, "{endpoint}");
    assert_eq!(response.stop_reason, StopReason::EndTurn, "{endpoint}");
    assert_eq!(response.usage, usage(), "{endpoint}");
    assert_eq!(response.provider, endpoint);
    assert_eq!(response.model, format!("{endpoint}/{model}"));
    assert!(response.latency_ms > 0.0);
}

/// The request the upstream received for the last call, checked to be in `endpoint`'s format.
fn last_request(upstream: &FakeUpstream, endpoint: &str, stream: bool) -> Recorded {
    let request = upstream.requests().pop().unwrap();
    let path = request.path_and_query.as_str();
    match endpoint {
        "openai" => {
            assert_eq!(path, "/v1/chat/completions");
            assert_eq!(
                request.header("authorization"),
                Some(format!("Bearer {OPENAI_KEY}").as_str())
            );
        }
        "anthropic" => {
            assert_eq!(path, "/v1/messages");
            assert_eq!(request.header("x-api-key"), Some(ANTHROPIC_KEY));
        }
        _ if stream => {
            assert_eq!(path, "/v1beta/models/scn-gemini:streamGenerateContent?alt=sse");
            assert_eq!(request.header("x-goog-api-key"), Some(GEMINI_KEY));
        }
        _ => {
            assert_eq!(path, "/v1beta/models/scn-gemini:generateContent");
            assert_eq!(request.header("x-goog-api-key"), Some(GEMINI_KEY));
        }
    }
    // The proxy's token is the client's business with the proxy: never forwarded.
    assert!(request.headers.iter().all(|(_, v)| !v.to_str().unwrap_or("").contains(TOKEN)));
    request
}

async fn text_and_images(proxy: &Proxy, upstream: &FakeUpstream, stream: bool) {
    let client = proxy.client(stream, Some(TOKEN));
    for (endpoint, model) in MODELS {
        let name = format!("{endpoint}/{model}");
        let request = ChatRequest::new(&name)
            .with_system("Be brief.")
            .with_message(Message::user_text("hello there"));
        let response = client.chat(&request).await.unwrap();
        assert_reply(&response, endpoint, model, "echo: hello there");
        last_request(upstream, endpoint, stream);

        let request = ChatRequest::new(&name).with_system("Be brief.").with_message(Message::new(
            Role::User,
            vec![
                Part::text("What is on the table?"),
                Part::image(ImageType::Png, PNG),
                Part::image(ImageType::Jpeg, JPEG),
            ],
        ));
        let response = client.chat(&request).await.unwrap();
        let seen = format!("saw 2 image(s): image/png {PNG_BASE64}, image/jpeg {JPEG_BASE64}");
        assert_reply(&response, endpoint, model, &seen);
        let body = last_request(upstream, endpoint, stream).json();
        let text = "What is on the table?";
        match endpoint {
            "openai" => assert_eq!(
                body["messages"],
                json!([
                    {"role": "system", "content": "Be brief."},
                    {"role": "user", "content": [
                        {"type": "text", "text": text},
                        {"type": "image_url", "image_url": {"url": format!("data:image/png;base64,{PNG_BASE64}")}},
                        {"type": "image_url", "image_url": {"url": format!("data:image/jpeg;base64,{JPEG_BASE64}")}}
                    ]}
                ])
            ),
            "anthropic" => {
                assert_eq!(body["system"], "Be brief.");
                assert_eq!(
                    body["messages"],
                    json!([{"role": "user", "content": [
                        {"type": "text", "text": text},
                        {"type": "image", "source": {"type": "base64", "media_type": "image/png", "data": PNG_BASE64}},
                        {"type": "image", "source": {"type": "base64", "media_type": "image/jpeg", "data": JPEG_BASE64}}
                    ]}])
                );
            }
            _ => {
                assert_eq!(body["systemInstruction"], json!({"parts": [{"text": "Be brief."}]}));
                assert_eq!(
                    body["contents"],
                    json!([{"role": "user", "parts": [
                        {"text": text},
                        {"inline_data": {"mime_type": "image/png", "data": PNG_BASE64}},
                        {"inline_data": {"mime_type": "image/jpeg", "data": JPEG_BASE64}}
                    ]}])
                );
            }
        }
    }
}

/// The tool results the fake model quotes in its last reply.
const RESULTS: &str = r#"{"x_m":0.1,"y_m":0.2} | {"near":true} | {"x_m":0.3,"y_m":0.4}"#;

async fn tool_loop(
    proxy: &Proxy,
    upstream: &FakeUpstream,
    stream: bool,
) -> Vec<(&'static str, Conversation)> {
    let client = proxy.client(stream, Some(TOKEN));
    let mut conversations = Vec::new();
    for (endpoint, model) in MODELS {
        let mut tools = tools();
        let request = ChatRequest::new(format!("{endpoint}/{model}"))
            .with_system("Use the tools.")
            .with_message(Message::user_text("Is the cube near the bowl?"))
            .with_tools(tools.specs());
        let conversation = run_tools(&client, &request, &mut tools, 5).await.unwrap();
        assert_eq!(conversation.outcome, Outcome::Finished, "{endpoint}");
        assert_eq!(conversation.responses.len(), 3);
        assert_eq!(conversation.n_tool_calls(), 3);
        assert_eq!(conversation.final_text(), format!("done after 2 rounds: {RESULTS}"));
        let stops: Vec<&StopReason> =
            conversation.responses.iter().map(|r| &r.stop_reason).collect();
        assert_eq!(stops, [&StopReason::ToolUse, &StopReason::ToolUse, &StopReason::EndTurn]);
        let calls: Vec<(String, Value)> = conversation
            .messages
            .iter()
            .flat_map(|m| m.tool_calls())
            .map(|(_, name, args)| (name.to_owned(), args.clone()))
            .collect();
        assert_eq!(
            calls,
            [
                ("locate".to_owned(), json!({"object": "cube"})),
                ("near".to_owned(), json!({"a": "cube", "b": "bowl"})),
                ("locate".to_owned(), json!({"object": "bowl"})),
            ]
        );
        let total = Usage { input_tokens: 3 * PROMPT_TOKENS, output_tokens: 3 * COMPLETION_TOKENS };
        assert_eq!(conversation.usage, total);

        // The third upstream request carries both rounds in the provider's own format.
        let body = last_request(upstream, endpoint, stream).json();
        let ids: Vec<&str> = conversation
            .messages
            .iter()
            .flat_map(|m| m.tool_calls())
            .map(|(id, _, _)| id)
            .collect();
        match endpoint {
            "openai" => {
                assert_eq!(ids, ["call_0_0", "call_1_0", "call_1_1"]);
                assert_eq!(body["tools"][1]["function"]["name"], "near");
                assert_eq!(
                    body["messages"],
                    json!([
                        {"role": "system", "content": "Use the tools."},
                        {"role": "user", "content": "Is the cube near the bowl?"},
                        {"role": "assistant", "content": "Looking for the cube.", "tool_calls": [
                            {"id": "call_0_0", "type": "function", "function": {"name": "locate", "arguments": "{\"object\":\"cube\"}"}}]},
                        {"role": "tool", "tool_call_id": "call_0_0", "content": "{\"x_m\":0.1,\"y_m\":0.2}"},
                        {"role": "assistant", "content": null, "tool_calls": [
                            {"id": "call_1_0", "type": "function", "function": {"name": "near", "arguments": "{\"a\":\"cube\",\"b\":\"bowl\"}"}},
                            {"id": "call_1_1", "type": "function", "function": {"name": "locate", "arguments": "{\"object\":\"bowl\"}"}}]},
                        {"role": "tool", "tool_call_id": "call_1_0", "content": "{\"near\":true}"},
                        {"role": "tool", "tool_call_id": "call_1_1", "content": "{\"x_m\":0.3,\"y_m\":0.4}"}
                    ])
                );
            }
            "anthropic" => {
                assert_eq!(ids, ["toolu_0_0", "toolu_1_0", "toolu_1_1"]);
                assert_eq!(body["tools"][0]["name"], "locate");
                assert_eq!(body["tools"][0]["input_schema"]["required"], json!(["object"]));
                assert_eq!(
                    body["messages"],
                    json!([
                        {"role": "user", "content": [{"type": "text", "text": "Is the cube near the bowl?"}]},
                        {"role": "assistant", "content": [
                            {"type": "text", "text": "Looking for the cube."},
                            {"type": "tool_use", "id": "toolu_0_0", "name": "locate", "input": {"object": "cube"}}]},
                        {"role": "user", "content": [
                            {"type": "tool_result", "tool_use_id": "toolu_0_0", "content": "{\"x_m\":0.1,\"y_m\":0.2}"}]},
                        {"role": "assistant", "content": [
                            {"type": "tool_use", "id": "toolu_1_0", "name": "near", "input": {"a": "cube", "b": "bowl"}},
                            {"type": "tool_use", "id": "toolu_1_1", "name": "locate", "input": {"object": "bowl"}}]},
                        {"role": "user", "content": [
                            {"type": "tool_result", "tool_use_id": "toolu_1_0", "content": "{\"near\":true}"},
                            {"type": "tool_result", "tool_use_id": "toolu_1_1", "content": "{\"x_m\":0.3,\"y_m\":0.4}"}]}
                    ])
                );
            }
            _ => {
                // The proxy names Gemini's calls after the response id (`scn<round>`).
                assert_eq!(ids, ["call_scn0_0", "call_scn1_0", "call_scn1_1"]);
                assert_eq!(body["tools"][0]["functionDeclarations"][1]["name"], "near");
                assert_eq!(
                    body["contents"],
                    json!([
                        {"role": "user", "parts": [{"text": "Is the cube near the bowl?"}]},
                        {"role": "model", "parts": [
                            {"text": "Looking for the cube."},
                            {"functionCall": {"name": "locate", "args": {"object": "cube"}}}]},
                        {"role": "user", "parts": [
                            {"functionResponse": {"name": "locate", "response": {"x_m": 0.1, "y_m": 0.2}}}]},
                        {"role": "model", "parts": [
                            {"functionCall": {"name": "near", "args": {"a": "cube", "b": "bowl"}}},
                            {"functionCall": {"name": "locate", "args": {"object": "bowl"}}}]},
                        {"role": "user", "parts": [
                            {"functionResponse": {"name": "near", "response": {"near": true}}},
                            {"functionResponse": {"name": "locate", "response": {"x_m": 0.3, "y_m": 0.4}}}]}
                    ])
                );
            }
        }
        conversations.push((endpoint, conversation));
    }
    conversations
}

async fn errors(proxy: &Proxy, stream: bool) {
    let client = proxy.client(stream, Some(TOKEN));
    for (endpoint, model) in MODELS {
        let ask = |text: &str| {
            ChatRequest::new(format!("{endpoint}/{model}")).with_message(Message::user_text(text))
        };
        let failed = client.chat(&ask("scenario:fail")).await.unwrap_err();
        assert_eq!(
            failed,
            VlmError::Http {
                status: 400,
                message: format!("{endpoint} returned HTTP 400: {FAIL_MESSAGE}")
            }
        );
        let cut = client.chat(&ask("scenario:truncate")).await.unwrap_err();
        if stream {
            // The proxy ends the stream with an error event; the engine reads it as truncation.
            assert_eq!(cut, VlmError::TruncatedStream, "{endpoint}");
        } else {
            assert_eq!(
                cut,
                VlmError::Http {
                    status: 502,
                    message: format!("{endpoint} sent a malformed reply: the reply broke off")
                },
                "{endpoint}"
            );
        }
    }
    let unknown = ChatRequest::new("nope/x").with_message(Message::user_text("hi"));
    match client.chat(&unknown).await.unwrap_err() {
        VlmError::Http { status: 400, message } => {
            assert!(message.contains("not offered"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    let anonymous = proxy.client(stream, None);
    let hello = ChatRequest::new("openai/scn-gpt").with_message(Message::user_text("hi"));
    assert!(matches!(
        anonymous.chat(&hello).await.unwrap_err(),
        VlmError::Http { status: 401, .. }
    ));
}

#[tokio::test(flavor = "multi_thread")]
async fn the_engine_client_talks_to_every_provider_through_the_proxy_binary() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let proxy = Proxy::start(&upstream).await;

    text_and_images(&proxy, &upstream, false).await;
    text_and_images(&proxy, &upstream, true).await;
    let plain = tool_loop(&proxy, &upstream, false).await;
    let streamed = tool_loop(&proxy, &upstream, true).await;
    // Plain and streamed replies assemble to the same conversation.
    for ((endpoint, a), (_, b)) in plain.iter().zip(&streamed) {
        assert_eq!(a.messages, b.messages, "{endpoint}");
    }
    errors(&proxy, false).await;
    errors(&proxy, true).await;
    // 2 modes x 3 providers x (2 questions + 3 tool-loop turns + 2 failures); none retried,
    // and the unknown model and the missing token never reached the upstream.
    assert_eq!(upstream.requests().len(), 2 * 3 * (2 + 3 + 2));

    let log = proxy.stop();
    assert!(log.contains("chat stream finished"), "{log}");
    for secret in ALL_KEYS.iter().chain([&TOKEN]) {
        assert!(!log.contains(secret), "a secret leaked into the proxy's log");
    }
}
