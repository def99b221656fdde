//! Bounded load test of the proxy on loopback: overhead percentiles, lost or duplicated replies, memory.
//!
//! `cargo bench -p pddl-art-proxy --bench load` (optionally `-- N_REQUESTS CONCURRENCY
//! [--lockstep]`; with `--lockstep` all clients start at the same instant).
//! A fake upstream answers after 50 ms; clients send N requests (default 2,000) with 64 in
//! flight, once through the proxy as an OpenAI pass-through, once as an Anthropic stream
//! translated to OpenAI chunks, and once directly to the upstream as a baseline. Overhead
//! of a request = the client's latency minus the upstream handler's own time for that
//! request (recorded by the fake upstream by request id), so it is what the extra loopback
//! hop and the proxy's work add (and, at high concurrency on few cores, the CPU queueing of
//! client, proxy and upstream, which share this process).
#![allow(clippy::unwrap_used, clippy::expect_used)] // A benchmark fails by panicking.

use std::collections::HashMap;
use std::io::Write;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::{Body, to_bytes};
use axum::extract::Request;
use axum::response::Response;
use pddl_art_proxy::{AppState, Config, Endpoint, EndpointKind, Limits, Secret, app};
use serde_json::{Value, json};

const UPSTREAM_LATENCY: Duration = Duration::from_millis(50);
/// Per request id: how often the upstream saw it, and its handler time in microseconds.
type Seen = Arc<Mutex<HashMap<u64, (u32, u64)>>>;

/// The id a request carries in its first message (`req-<id>`).
fn request_id(body: &Value) -> u64 {
    let text = body.pointer("/messages/0/content").and_then(Value::as_str).unwrap_or("");
    text.strip_prefix("req-").and_then(|n| n.parse().ok()).unwrap_or(u64::MAX)
}

async fn fake_upstream(seen: Seen) -> SocketAddr {
    let router = Router::new().fallback(move |request: Request| {
        let seen = seen.clone();
        async move {
            let started = Instant::now();
            let path = request.uri().path().to_owned();
            let body: Value = serde_json::from_slice(&to_bytes(request.into_body(), usize::MAX).await.unwrap()).unwrap();
            let id = if path.ends_with("/messages") {
                // Anthropic: the first user message text.
                let text = body.pointer("/messages/0/content/0/text").and_then(Value::as_str).unwrap_or("");
                text.strip_prefix("req-").and_then(|n| n.parse().ok()).unwrap_or(u64::MAX)
            } else {
                request_id(&body)
            };
            tokio::time::sleep(UPSTREAM_LATENCY).await;
            let builder = Response::builder();
            let (builder, body) = if path.ends_with("/messages") {
                let events = [
                    ("message_start", json!({"type": "message_start", "message": {"id": format!("msg_{id}"), "model": "claude-load", "usage": {"input_tokens": 10, "output_tokens": 1}}})),
                    ("content_block_start", json!({"type": "content_block_start", "index": 0, "content_block": {"type": "text", "text": ""}})),
                    ("content_block_delta", json!({"type": "content_block_delta", "index": 0, "delta": {"type": "text_delta", "text": format!("reply-{id}")}})),
                    ("content_block_stop", json!({"type": "content_block_stop", "index": 0})),
                    ("message_delta", json!({"type": "message_delta", "delta": {"stop_reason": "end_turn"}, "usage": {"output_tokens": 5}})),
                    ("message_stop", json!({"type": "message_stop"})),
                ];
                let text: String = events.iter().map(|(e, d)| format!("event: {e}\ndata: {d}\n\n")).collect();
                (builder.header("content-type", "text/event-stream"), text)
            } else {
                let reply = json!({"id": format!("c{id}"), "object": "chat.completion", "created": 1, "model": "gpt-load",
                    "choices": [{"index": 0, "message": {"role": "assistant", "content": format!("reply-{id}")}, "finish_reason": "stop"}],
                    "usage": {"prompt_tokens": 10, "completion_tokens": 5, "total_tokens": 15}});
                (builder.header("content-type", "application/json"), reply.to_string())
            };
            let service_us = started.elapsed().as_micros() as u64;
            let mut seen = seen.lock().unwrap();
            let entry = seen.entry(id).or_insert((0, 0));
            entry.0 += 1;
            entry.1 = service_us;
            drop(seen);
            builder.body(Body::from(body)).unwrap()
        }
    });
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });
    addr
}

async fn start_proxy(upstream: SocketAddr) -> SocketAddr {
    let config = Config {
        endpoints: vec![
            Endpoint {
                name: "openai".into(),
                kind: EndpointKind::OpenAi,
                base_url: format!("http://{upstream}/v1"),
                key: Some(Secret::new("sk-load-test-key-000")),
                models: None,
            },
            Endpoint {
                name: "anthropic".into(),
                kind: EndpointKind::Anthropic,
                base_url: format!("http://{upstream}"),
                key: Some(Secret::new("sk-ant-load-test-key-000")),
                models: None,
            },
        ],
        limits: Limits {
            rate_burst: 1_000_000,
            rate_per_sec: 1_000_000.0,
            max_concurrent: 1024,
            ..Limits::default()
        },
        ..Config::default()
    };
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let state = AppState::new(config, &[format!("http://{addr}")]).unwrap();
    tokio::spawn(async move {
        axum::serve(listener, app(state).into_make_service_with_connect_info::<SocketAddr>())
            .await
            .unwrap()
    });
    addr
}

#[derive(Clone, Copy)]
enum Mode {
    Direct,
    OpenAi,
    AnthropicStream,
}

struct Outcome {
    overheads_us: Vec<u64>,
    failures: usize,
    wall: Duration,
}

async fn run(
    mode: Mode,
    url: String,
    first_id: u64,
    n: usize,
    concurrency: usize,
    lockstep: bool,
    seen: Seen,
) -> Outcome {
    let http = reqwest::Client::builder().pool_max_idle_per_host(concurrency).build().unwrap();
    let next = Arc::new(AtomicUsize::new(0));
    let results = Arc::new(Mutex::new(Vec::with_capacity(n)));
    let failures = Arc::new(AtomicUsize::new(0));
    let started = Instant::now();
    let mut workers = Vec::new();
    for worker_idx in 0..concurrency {
        // Clients start spread over one upstream latency, as independent clients arrive; all
        // starting at once would keep the 64 requests in lockstep, so that every 50 ms a burst
        // of 64 would queue for the CPU (see `--lockstep`).
        let start_delay = if lockstep {
            Duration::ZERO
        } else {
            UPSTREAM_LATENCY.mul_f64(worker_idx as f64 / concurrency as f64)
        };
        let (http, next, results, failures, url, seen) = (
            http.clone(),
            next.clone(),
            results.clone(),
            failures.clone(),
            url.clone(),
            seen.clone(),
        );
        workers.push(tokio::spawn(async move {
            tokio::time::sleep(start_delay).await;
            loop {
                let idx = next.fetch_add(1, Ordering::Relaxed);
                if idx >= n {
                    break;
                }
                let id = first_id + idx as u64;
                let (model, stream) = match mode {
                    Mode::Direct => ("gpt-load", false),
                    Mode::OpenAi => ("openai/gpt-load", false),
                    Mode::AnthropicStream => ("anthropic/claude-load", true),
                };
                let body = json!({"model": model, "stream": stream, "messages": [{"role": "user", "content": format!("req-{id}")}]});
                let sent = Instant::now();
                let response = http.post(&url).json(&body).send().await.unwrap();
                let ok_status = response.status() == 200;
                let text = response.text().await.unwrap();
                let latency_us = sent.elapsed().as_micros() as u64;
                let expected = format!("reply-{id}");
                let complete = !stream || text.ends_with("data: [DONE]\n\n");
                let service_us = seen.lock().unwrap().get(&id).map(|&(_, us)| us);
                if let (true, Some(service_us)) = (ok_status && complete && text.contains(&expected), service_us) {
                    results.lock().unwrap().push(latency_us.saturating_sub(service_us));
                } else {
                    failures.fetch_add(1, Ordering::Relaxed);
                }
            }
        }));
    }
    for worker in workers {
        worker.await.unwrap();
    }
    let wall = started.elapsed();
    let overheads_us = std::mem::take(&mut *results.lock().unwrap());
    Outcome { overheads_us, failures: failures.load(Ordering::Relaxed), wall }
}

fn percentile(sorted: &[u64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let idx = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[idx] as f64 / 1000.0
}

/// CPU time of this process (all threads), in clock ticks of 10 ms (Linux's `USER_HZ`).
fn cpu_ticks() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses): utime is the 12th, stime the 13th.
    let rest = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let field = |i: usize| fields.get(i).and_then(|f| f.parse::<u64>().ok()).unwrap_or(0);
    field(11) + field(12)
}

fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

fn main() {
    let lockstep = std::env::args().any(|a| a == "--lockstep");
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(2000);
    let concurrency: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(64);
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().unwrap();
    let mut out = std::io::stdout();
    runtime.block_on(async {
        // Room for every id up front, so that this bookkeeping does not grow the RSS measured.
        let seen: Seen = Arc::new(Mutex::new(HashMap::with_capacity(256 + 5 * n)));
        let upstream = fake_upstream(seen.clone()).await;
        let proxy = start_proxy(upstream).await;
        let direct_url = format!("http://{upstream}/v1/chat/completions");
        let proxy_url = format!("http://{proxy}/v1/chat/completions");
        let start = if lockstep { "all clients start at once" } else { "clients start spread over 50 ms" };
        writeln!(out, "load: {n} requests per phase, {concurrency} concurrent, upstream latency {} ms, {start}", UPSTREAM_LATENCY.as_millis()).unwrap();

        // Warm-up: connections, allocator, lazy statics.
        let warm = run(Mode::OpenAi, proxy_url.clone(), 10_000_000, 256, concurrency, lockstep, seen.clone()).await;
        assert_eq!(warm.failures, 0);
        let rss_start = rss_kib();
        let mut next_id = 0u64;
        let mut total_sent = 256usize;
        let mut table = Vec::new();
        let phases = [
            ("direct (baseline, no proxy)", Mode::Direct, &direct_url),
            ("proxy: openai pass-through", Mode::OpenAi, &proxy_url),
            ("proxy: anthropic stream -> openai chunks", Mode::AnthropicStream, &proxy_url),
            ("proxy: openai pass-through (again)", Mode::OpenAi, &proxy_url),
            ("proxy: anthropic stream (again)", Mode::AnthropicStream, &proxy_url),
        ];
        let mut rss_after = Vec::new();
        for (name, mode, url) in phases {
            let cpu_before = cpu_ticks();
            let outcome = run(mode, url.clone(), next_id, n, concurrency, lockstep, seen.clone()).await;
            let cpu_us_per_request = (cpu_ticks() - cpu_before) as f64 * 10_000.0 / n as f64;
            next_id += n as u64;
            total_sent += n;
            let mut sorted = outcome.overheads_us.clone();
            sorted.sort_unstable();
            table.push((name, percentile(&sorted, 0.5), percentile(&sorted, 0.99), percentile(&sorted, 1.0), outcome.failures, outcome.wall, cpu_us_per_request));
            rss_after.push(rss_kib());
        }
        let seen = seen.lock().unwrap();
        let received: u64 = seen.values().map(|&(c, _)| u64::from(c)).sum();
        let duplicated = seen.values().filter(|&&(c, _)| c > 1).count();
        let missing = (0..next_id).filter(|id| !seen.contains_key(id)).count();

        writeln!(out, "{:<44} {:>9} {:>9} {:>9} {:>7} {:>8} {:>11}", "phase", "p50 ms", "p99 ms", "max ms", "failed", "wall s", "cpu us/req").unwrap();
        for (name, p50, p99, max, failed, wall, cpu) in &table {
            writeln!(out, "{name:<44} {p50:>9.3} {p99:>9.3} {max:>9.3} {failed:>7} {:>8.2} {cpu:>11.0}", wall.as_secs_f64()).unwrap();
        }
        writeln!(out, "overhead = client latency - upstream handler time (includes the loopback hop);").unwrap();
        writeln!(out, "cpu us/req = CPU of the whole process (client, proxy, fake upstream) per request").unwrap();
        writeln!(out, "upstream received {received} of {total_sent} sent; missing ids {missing}; duplicated ids {duplicated}").unwrap();
        writeln!(out, "RSS KiB: after warm-up {rss_start}, after each phase {rss_after:?}").unwrap();
        assert_eq!(received as usize, total_sent, "requests lost or duplicated on the way upstream");
        assert_eq!((missing, duplicated), (0, 0));
        assert!(table.iter().all(|row| row.4 == 0), "some replies were wrong or missing");
    });
}
