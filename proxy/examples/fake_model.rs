//! A fake model of pddl-art's questions on 127.0.0.1, for running the whole pipeline through
//! the real proxy without a key (`proxy/tests/run-through-proxy.sh`).
//!
//! `cargo run -p pddl-art-proxy --example fake_model RUN.json [PORT]` serves the model
//! replies of a pddl-art run record: each request gets the next reply recorded for its
//! prompt's stage (the `<!-- pddl-art prompt: STAGE, version N -->` line), in the wire format
//! of the path it is called on (OpenAI, Anthropic or Gemini, plain or streamed). It prints
//! `fake model listening on http://127.0.0.1:PORT`, then, on Ctrl-C or SIGTERM, one line per
//! stage: `stage STAGE: N request(s), M image(s)`. Test data, not a model.

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write;

use common::scenario::StageReplies;
use common::{FakeUpstream, Reply};

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let Some(record) = args.next() else {
        anyhow::bail!("usage: fake_model RUN.json [PORT]");
    };
    let port: u16 = match args.next() {
        Some(text) => text.parse()?,
        None => 0,
    };
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record)?)?;
    let replies = StageReplies::from_record(&record);
    if replies.stages().is_empty() {
        anyhow::bail!("the record has no model replies");
    }
    let upstream = FakeUpstream::start_on(port, vec![Reply::Model(replies.clone())]).await?;
    let mut stdout = std::io::stdout();
    writeln!(stdout, "fake model listening on {}", upstream.url())?;
    stdout.flush()?;
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = term.recv() => {}
    }
    for (stage, (requests, images)) in replies.seen.lock().map(|s| s.clone()).unwrap_or_default() {
        writeln!(stdout, "stage {stage}: {requests} request(s), {images} image(s)")?;
    }
    Ok(())
}
