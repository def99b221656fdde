//! The HTTP client in headless Chromium (fetch) through the real `pddl-art-proxy` to a fake
//! upstream in each provider's wire format: text, images and the tool-call loop.
//!
//! The proxy's URL is read at build time from `PDDL_ART_TEST_PROXY_URL` (and its bearer
//! token, if it has one, from `PDDL_ART_TEST_PROXY_TOKEN`); without it the tests print a
//! note and pass. `proxy/tests/wasm-through-proxy.sh` starts the fake upstream
//! (`cargo run -p pddl-art-proxy --example fake_upstream`) and the proxy, allows the test
//! page's origin, and runs `cargo test -p vlm-http --target wasm32-unknown-unknown`.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use serde_json::{Value, json};
use vlm::{
    ChatRequest, FnToolSet, ImageType, Message, Outcome, Part, Role, StopReason, ToolSpec, Usage,
    VlmClient, VlmError, run_tools,
};
use vlm_http::{HttpClient, HttpConfig};
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

/// The three built-in endpoints of the proxy and the model each test asks for.
const MODELS: [(&str, &str); 3] =
    [("openai", "scn-gpt"), ("anthropic", "scn-claude"), ("gemini", "scn-gemini")];

/// What the fake upstream reports for every reply (`proxy/tests/common/scenario.rs`).
const USAGE: Usage = Usage { input_tokens: 21, output_tokens: 8 };

/// A PNG signature and four bytes (base64 `iVBORw0KGgowMTIz`).
const PNG: &[u8] = b"\x89PNG\r\n\x1a\n0123";
/// A JPEG signature and four bytes (base64 `/9j/4GpwZw==`).
const JPEG: &[u8] = b"\xff\xd8\xff\xe0jpg";

/// Clients for the proxy (plain and streamed), or `None` (with a note) when no proxy was
/// given at build time.
fn clients() -> Option<[HttpClient; 2]> {
    let Some(url) = option_env!("PDDL_ART_TEST_PROXY_URL").filter(|u| !u.trim().is_empty()) else {
        console_log!(
            "note: PDDL_ART_TEST_PROXY_URL was not set at build time; skipping the tests \
             through the proxy (run proxy/tests/wasm-through-proxy.sh)"
        );
        return None;
    };
    let token = option_env!("PDDL_ART_TEST_PROXY_TOKEN").filter(|t| !t.is_empty());
    let client = |stream| {
        HttpClient::new(HttpConfig {
            base_url: format!("{}/v1", url.trim().trim_end_matches('/')),
            api_key_or_token: token.map(str::to_owned),
            timeout_secs: 20.0,
            stream,
            provider: None,
        })
        .unwrap()
    };
    Some([client(false), client(true)])
}

fn check_reply(response: &vlm::ChatResponse, endpoint: &str, model: &str, text: &str) {
    assert_eq!(response.message.text(), text, "{endpoint}");
    assert_eq!(response.stop_reason, StopReason::EndTurn, "{endpoint}");
    assert_eq!(response.usage, USAGE, "{endpoint}");
    assert_eq!(response.provider, endpoint);
    assert_eq!(response.model, format!("{endpoint}/{model}"));
    assert!(response.latency_ms >= 0.0);
}

#[wasm_bindgen_test]
async fn text_goes_through_the_proxy_to_every_provider() {
    let Some(clients) = clients() else { return };
    for client in &clients {
        for (endpoint, model) in MODELS {
            let request = ChatRequest::new(format!("{endpoint}/{model}"))
                .with_system("Be brief.")
                .with_message(Message::user_text("hello from the browser"));
            let response = client.chat(&request).await.unwrap();
            check_reply(&response, endpoint, model, "echo: hello from the browser");
        }
    }
}

#[wasm_bindgen_test]
async fn images_arrive_at_every_provider() {
    let Some(clients) = clients() else { return };
    for client in &clients {
        for (endpoint, model) in MODELS {
            let request =
                ChatRequest::new(format!("{endpoint}/{model}")).with_message(Message::new(
                    Role::User,
                    vec![
                        Part::text("What is on the table?"),
                        Part::image(ImageType::Png, PNG),
                        Part::image(ImageType::Jpeg, JPEG),
                    ],
                ));
            let response = client.chat(&request).await.unwrap();
            // The fake upstream names the images it received, in its own format.
            let seen = "saw 2 image(s): image/png iVBORw0KGgowMTIz, image/jpeg /9j/4GpwZw==";
            check_reply(&response, endpoint, model, seen);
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

#[wasm_bindgen_test]
async fn the_tool_loop_runs_two_rounds_through_the_proxy() {
    let Some(clients) = clients() else { return };
    for client in &clients {
        for (endpoint, model) in MODELS {
            let mut tools = tools();
            let request = ChatRequest::new(format!("{endpoint}/{model}"))
                .with_message(Message::user_text("Is the cube near the bowl?"))
                .with_tools(tools.specs());
            let conversation = run_tools(client, &request, &mut tools, 5).await.unwrap();
            assert_eq!(conversation.outcome, Outcome::Finished, "{endpoint}");
            assert_eq!(conversation.responses.len(), 3, "{endpoint}");
            assert_eq!(conversation.n_tool_calls(), 3);
            let names: Vec<&str> =
                conversation.messages.iter().flat_map(|m| m.tool_calls()).map(|c| c.1).collect();
            assert_eq!(names, ["locate", "near", "locate"]);
            assert_eq!(
                conversation.final_text(),
                r#"done after 2 rounds: {"x_m":0.1,"y_m":0.2} | {"near":true} | {"x_m":0.3,"y_m":0.4}"#
            );
            assert_eq!(conversation.usage, USAGE + USAGE + USAGE);
        }
    }
}

#[wasm_bindgen_test]
async fn a_truncated_upstream_stream_is_a_truncated_stream_in_the_browser() {
    let Some([plain, streamed]) = clients() else { return };
    for (endpoint, model) in MODELS {
        let request = ChatRequest::new(format!("{endpoint}/{model}"))
            .with_message(Message::user_text("scenario:truncate"));
        assert_eq!(streamed.chat(&request).await.unwrap_err(), VlmError::TruncatedStream);
        assert!(matches!(
            plain.chat(&request).await.unwrap_err(),
            VlmError::Http { status: 502, .. }
        ));
    }
}
