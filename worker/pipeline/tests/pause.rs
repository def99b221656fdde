//! The host's yield points: a run awaits its `Pause` before every stage after the draft and
//! around every question, and a cancel set during any pause stops the run right there, with
//! no further event and no further question.

#![cfg(not(target_arch = "wasm32"))] // Native tests; the worker's cancel is tested in web.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::sync::{Arc, Mutex};

use pipeline::run::ready;
use pipeline::{BuiltinProvider, CancelToken, Config, Event, Input, NoFrames, Pause, Stage};
use vlm::BoxFuture;

/// What happened, in order: `pause` or an event's short name.
type Log = Arc<Mutex<Vec<String>>>;

/// Logs each pause and cancels the run at the `cancel_at`th (counting from 1).
struct Host {
    log: Log,
    cancel: CancelToken,
    cancel_at: Option<usize>,
}

impl Pause for Host {
    fn pause(&self) -> BoxFuture<'_, ()> {
        let mut log = self.log.lock().unwrap();
        log.push("pause".into());
        if Some(log.iter().filter(|e| *e == "pause").count()) == self.cancel_at {
            self.cancel.cancel();
        }
        Box::pin(std::future::ready(()))
    }
}

fn short(e: &Event) -> String {
    match e {
        Event::StageStarted { stage } => format!("start {stage:?}"),
        Event::Asked { question, .. } => format!("asked {}", question.kind()),
        _ => "event".into(),
    }
}

/// Runs check oil with the built-in provider; the log and the record.
fn go(cancel_at: Option<usize>) -> (Vec<String>, pipeline::RunRecord) {
    let task = grading::builtin_task("check-oil").unwrap();
    let file = record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
    let input = Input::new(&file.demo, Some(&task.scenario));
    let provider = BuiltinProvider::oracle(file.annotations);
    let log = Log::default();
    let cancel = CancelToken::new();
    let host = Host { log: log.clone(), cancel: cancel.clone(), cancel_at };
    let events = log.clone();
    let mut sink = move |e: &Event| events.lock().unwrap().push(short(e));
    let config = Config::default();
    let run =
        pipeline::run_pausing(&input, &provider, &NoFrames, &config, &cancel, &host, &mut sink);
    let record = ready::now(run).expect("the built-in provider and this host never wait");
    let log = log.lock().unwrap().clone();
    (log, record)
}

#[test]
fn every_stage_and_question_is_between_pauses() {
    let (log, record) = go(None);
    assert_eq!(record.result.stopped, None);
    assert_eq!(record.result.plan.len(), 5);
    for (k, entry) in log.iter().enumerate() {
        let before = k.checked_sub(1).map(|j| log[j].as_str());
        if entry.starts_with("start ") && entry != "start Generate" {
            assert_eq!(before, Some("pause"), "{entry} at {k} is not after a pause: {log:?}");
        }
        if entry.starts_with("asked ") {
            // Questions asked together are recorded together, between two pauses.
            let asked = |e: &&String| e.starts_with("asked ");
            let before = log[..k].iter().rev().find(|e| !asked(e));
            let after = log[k + 1..].iter().find(|e| !asked(e));
            assert_eq!(before.map(String::as_str), Some("pause"), "before {entry} at {k}: {log:?}");
            assert_eq!(after.map(String::as_str), Some("pause"), "after {entry} at {k}: {log:?}");
        }
    }
    let pauses = log.iter().filter(|e| *e == "pause").count();
    let stages = log.iter().filter(|e| e.starts_with("start ")).count();
    assert_eq!(stages, 7, "{log:?}");
    assert!(pauses > stages, "{log:?}");
}

#[test]
fn a_cancel_during_any_pause_stops_the_run_there() {
    let (full, _) = go(None);
    let pauses = full.iter().filter(|e| *e == "pause").count();
    for n in [1, 2, pauses / 2, pauses - 1, pauses] {
        let (log, record) = go(Some(n));
        assert_eq!(record.result.stopped.as_deref(), Some("cancelled"), "cancelled at pause {n}");
        assert_eq!(log.last().map(String::as_str), Some("pause"), "nothing after pause {n}");
        assert_eq!(log.iter().filter(|e| *e == "pause").count(), n);
        // The record holds the events up to the cancel, and says which stages did not run.
        assert_eq!(record.events.len(), log.iter().filter(|e| *e != "pause").count());
        if n < pauses {
            assert!(record.result.not_run.iter().any(|s| s.stage == Stage::CrossValidation));
        }
    }
}
