//! A bounded, seeded fuzz of the proxy's request parsing (issue 13): chat requests in the
//! three wire formats and shared-run bodies, damaged in seeded ways, sent through the router
//! with valid and odd headers. Every answer must be a readable refusal or a real reply:
//! never a panic, never a 500, never an upstream's detail. Seeds that ever found a fault are
//! kept in `KEPT_SEEDS` and run first; `PDDL_ART_FUZZ_CASES=N` runs more cases locally.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::*;
use serde_json::json;

/// Seeds that found a fault once. 1977 and 1983: a GET or PUT on a POST route was a 405
/// with an empty body (fixed: the proxy's JSON error, naming the path and the method).
const KEPT_SEEDS: &[u64] = &[1977, 1983];

/// Cases in CI.
const CASES: u64 = 300;

fn cases() -> u64 {
    std::env::var("PDDL_ART_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(CASES)
}

/// The project's SplitMix64, seeded by its raw state (`from_state`: the kept seeds name
/// cases of that sequence), with the two draws the fuzz makes.
struct Rng(scene::SplitMix64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(scene::SplitMix64::from_state(seed))
    }
    fn below(&mut self, n: usize) -> usize {
        (self.0.next_u64() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const ODD: &[&str] = &[
    "null",
    "1e309",
    "-1",
    "\"\"",
    "[]",
    "{}",
    "true",
    "\"\\ud800\"",
    "18446744073709551616",
    "\"gpt-4o\"",
    "\"openai/*\"",
    "\"../../x\"",
    "[[[[[[[[[[]]]]]]]]]]",
];

/// The bodies of well-formed requests, as text.
fn bodies() -> Vec<(&'static str, String)> {
    let openai = json!({"model": "openai/gpt-test", "stream": false, "messages": [
        {"role": "system", "content": "s"},
        {"role": "user", "content": [{"type": "text", "text": "hi"},
            {"type": "image_url", "image_url": {"url": "data:image/png;base64,iVBORw0KGgo="}}]}],
        "max_tokens": 10, "temperature": 0.5, "tools": [{"type": "function", "function": {
            "name": "proximity", "parameters": {"type": "object", "properties": {}}}}]});
    let streamed = json!({"model": "anthropic/claude-test", "stream": true,
        "messages": [{"role": "user", "content": "hi"}]});
    let run = json!({"schema_version": "1.0", "record": {"format": "pddl-art-run", "events": []},
        "inputs": {"task": "check-oil", "seed": 0}});
    vec![
        ("/v1/chat/completions", openai.to_string()),
        ("/v1/chat/completions", streamed.to_string()),
        ("/api/runs", run.to_string()),
    ]
}

/// One seeded damage to a body's text.
fn damage(rng: &mut Rng, body: &mut Vec<u8>) {
    if body.is_empty() {
        body.extend_from_slice(rng.pick(ODD).as_bytes());
        return;
    }
    let at = rng.below(body.len());
    match rng.below(7) {
        0 => body[at] ^= 1 << rng.below(8),
        1 => body.truncate(at),
        2 => {
            // An odd value after a key's colon.
            if let Some(i) = body[at..].iter().position(|b| *b == b':') {
                let start = at + i + 1;
                let end = body[start..]
                    .iter()
                    .position(|b| matches!(b, b',' | b'}' | b']'))
                    .map_or(body.len(), |j| start + j);
                body.splice(start..end, rng.pick(ODD).bytes());
            }
        }
        3 => body.insert(at, *rng.pick(&[0xff, 0x00, b'"', b'{', b'\\'])),
        4 => {
            let end = (at + 1 + rng.below(40)).min(body.len());
            body.drain(at..end);
        }
        5 => {
            let end = (at + 1 + rng.below(60)).min(body.len());
            let slice = body[at..end].to_vec();
            body.splice(at..at, slice);
        }
        _ => body.clear(),
    }
}

#[tokio::test]
async fn damaged_requests_get_readable_refusals_never_a_500_or_a_panic() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let scratch = std::env::temp_dir().join(format!("pddl-art-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    let mut config = config_for(&upstream);
    config.runs_db = Some(scratch.join("runs.sqlite3"));
    // No rate limit: every case must reach the parsers.
    config.limits.rate_burst = u32::MAX;
    config.limits.rate_per_sec = 1e9;
    config.limits.share_rate_burst = u32::MAX;
    config.limits.share_rate_per_hour = 1e12;
    let state = state(config);
    let bodies = bodies();
    let (mut faults, mut refused, mut answered) = (Vec::new(), 0, 0);
    for seed in KEPT_SEEDS.iter().copied().chain(0..cases()) {
        let mut rng = Rng::new(seed);
        let (path, body) = rng.pick(&bodies);
        let mut bytes = body.clone().into_bytes();
        for _ in 0..1 + rng.below(3) {
            damage(&mut rng, &mut bytes);
        }
        let content_type = *rng.pick(&[
            "application/json",
            "application/json",
            "text/plain",
            "application/json; charset=utf-16",
        ]);
        let origin = *rng.pick(&[APP_ORIGIN, APP_ORIGIN, "http://evil.example"]);
        let method = *rng.pick(&["POST", "POST", "POST", "GET", "PUT"]);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let headers = [("content-type", content_type), ("origin", origin)];
        let answer = send(&state, method, path, &headers, Some(text)).await;
        let status = answer.status.as_u16();
        if status >= 500 && status != 502 && status != 504 {
            faults.push(format!("seed {seed}: {method} {path}: {status}: {}", answer.body));
        } else if status >= 400 {
            refused += 1;
            if answer.body.trim().is_empty() {
                faults.push(format!("seed {seed}: {status} without words"));
            }
        } else {
            answered += 1;
        }
        if answer.everything().contains(OPENAI_KEY) || answer.everything().contains(ANTHROPIC_KEY) {
            faults.push(format!("seed {seed}: a key leaked"));
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(faults.is_empty(), "{}", faults.join("\n"));
    // The damage is real, and some requests still go through.
    assert!(refused > 0 && answered > 0, "{refused} refused, {answered} answered");
}
