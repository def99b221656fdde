//! A fake VLM provider on 127.0.0.1 for trying the proxy without a key (the tests' scenario fake).
//!
//! `cargo run -p pddl-art-proxy --example fake_upstream [PORT]` listens on 127.0.0.1 (port 0,
//! a free one, by default), prints `fake upstream listening on http://127.0.0.1:PORT`, and
//! answers OpenAI Chat Completions, Anthropic Messages and Gemini generateContent requests,
//! plain and streamed, from their content (see `tests/common/scenario.rs`): `echo: <text>`,
//! the images it received, and two rounds of tool calls when tools are offered; it lists
//! `scn-gpt`, `scn-claude` and `scn-gemini` as its models (`GET /v1/models`,
//! `/v1beta/models`). Point the
//! proxy at it with `OPENAI_BASE_URL=<url>/v1`, `ANTHROPIC_BASE_URL=<url>`,
//! `GEMINI_BASE_URL=<url>` (and any non-empty `*_API_KEY`). Stops on Ctrl-C or SIGTERM.

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write;

use common::{FakeUpstream, Reply};

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let port: u16 = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 0,
    };
    let upstream = FakeUpstream::start_on(port, vec![Reply::Scenario]).await?;
    let mut stdout = std::io::stdout();
    writeln!(stdout, "fake upstream listening on {}", upstream.url())?;
    stdout.flush()?;
    let _ = tokio::signal::ctrl_c().await;
    Ok(())
}
