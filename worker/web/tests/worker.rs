//! The engine's worker session in a dedicated Web Worker, as the page drives it: the hello
//! (a stale build refused), the task list, an offline run on check oil to its record, a
//! model run whose frames the "page" draws and whose model call goes to fetch, and a cancel
//! posted during a run read at its next pause: every message through the JavaScript poster
//! as JSON text.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::cell::RefCell;
use std::rc::Rc;

use pddl_art_web::WorkerSession;
use protocol::{FailureKind, FromWorker, RunSource, StartRun, ToWorker};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::Closure;
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_dedicated_worker);

/// What the worker posted, decoded.
type Seen = Rc<RefCell<Vec<FromWorker>>>;

/// A session whose posts land, decoded, in the returned list (the closure must outlive it).
fn session() -> (WorkerSession, Seen, Closure<dyn Fn(String)>) {
    let seen = Rc::new(RefCell::new(Vec::new()));
    let log = seen.clone();
    let post = Closure::<dyn Fn(String)>::new(move |text: String| {
        log.borrow_mut()
            .push(FromWorker::from_json(&text).expect("the worker posts protocol JSON"));
    });
    let session =
        WorkerSession::new(post.as_ref().unchecked_ref::<js_sys::Function>().clone(), None);
    (session, seen, post)
}

fn hello(build: &str) -> String {
    ToWorker::hello(build).to_json()
}

#[wasm_bindgen_test]
fn a_stale_page_is_refused() {
    let (worker, seen, _post) = session();
    worker.handle(&hello("not-this-build"));
    let seen = seen.borrow();
    assert!(
        matches!(&seen[0], FromWorker::Refused { reason } if reason.contains("reload the page"))
    );
}

#[wasm_bindgen_test]
async fn an_offline_run_in_the_worker_ends_with_its_record() {
    let (worker, seen, _post) = session();
    worker.handle(&hello(&WorkerSession::build_id()));
    worker.handle(&ToWorker::ListTasks.to_json());
    let start = ToWorker::Start {
        run: 1,
        request: StartRun::offline(RunSource::Task {
            id: "check-oil".into(),
            seed: 0,
            style: "human".into(),
            fps: 5.0,
        }),
    };
    worker.handle(&start.to_json());
    let ended =
        |m: &FromWorker| matches!(m, FromWorker::Finished { .. } | FromWorker::Failed { .. });
    until(&seen, |all| all.iter().any(ended)).await;
    let seen = seen.borrow();
    assert!(matches!(&seen[0], FromWorker::Ready { .. }), "{:?}", seen.first());
    assert!(matches!(&seen[1], FromWorker::Tasks { tasks } if tasks.len() >= 6));
    // The record, then the 3D view's tracks with the plan's states.
    let [.., FromWorker::Finished { run: 1, record }, FromWorker::Tracks { run: 1, tracks }] =
        &seen[..]
    else {
        panic!("the run did not finish with its record and tracks: {:?}", seen.iter().rev().nth(1));
    };
    assert_eq!(record["result"]["plan"].as_array().map(Vec::len), Some(5));
    assert_eq!(tracks.steps.len(), 5);
    assert_eq!(tracks.states.as_ref().map(|s| s.steps.len()), Some(5));
}

#[wasm_bindgen_test]
async fn a_model_run_asks_the_page_for_frames_and_fetches_from_the_proxy() {
    // The proxy's address: a loopback port nothing listens on, so the fetch fails.
    let seen = Rc::new(RefCell::new(Vec::new()));
    let log = seen.clone();
    let post = Closure::<dyn Fn(String)>::new(move |text: String| {
        log.borrow_mut().push(FromWorker::from_json(&text).expect("protocol JSON"));
    });
    let function = post.as_ref().unchecked_ref::<js_sys::Function>().clone();
    let worker = WorkerSession::new(function, Some("http://127.0.0.1:9".into()));
    worker.handle(&hello(&WorkerSession::build_id()));
    let request = StartRun {
        provider: "openai/gpt-test".into(),
        ..StartRun::offline(RunSource::Task {
            id: "check-oil".into(),
            seed: 0,
            style: "human".into(),
            fps: 2.0,
        })
    };
    worker.handle(&ToWorker::Start { run: 1, request }.to_json());
    // The page's part: every frame asked for is drawn (a PNG signature: test data).
    let mut answered = 0;
    let ended =
        |m: &FromWorker| matches!(m, FromWorker::Finished { .. } | FromWorker::Failed { .. });
    for _ in 0..6000 {
        let asked: Vec<u64> = seen
            .borrow()
            .iter()
            .filter_map(|m| match m {
                FromWorker::Render { request, .. } => Some(*request),
                _ => None,
            })
            .skip(answered)
            .collect();
        for request in asked {
            let picture = protocol::Picture::Png { bytes: b"\x89PNG\r\n\x1a\n".to_vec() };
            worker.handle(&ToWorker::Rendered { request, picture }.to_json());
            answered += 1;
        }
        if seen.borrow().iter().any(ended) {
            break;
        }
        sleep(1).await;
    }
    let seen = seen.borrow();
    assert!(answered > 5, "the demonstration's frames are drawn by the page: {answered}");
    assert!(seen.iter().any(|m| matches!(
        m,
        FromWorker::Progress { progress: protocol::RunProgress::Started { provider, .. }, .. }
            if provider == "openai/gpt-test via http://127.0.0.1:9/v1"
    )));
    // The draft question went to fetch, which failed: said in the record, not hidden.
    let asked = seen.iter().find_map(|m| match m {
        FromWorker::Event { event, .. } if event["event"] == "asked" => Some(event.clone()),
        _ => None,
    });
    let asked = asked.expect("the model was asked");
    assert_eq!(asked["question"]["stage"], "generate");
    assert!(asked["reply"].get("Err").is_some(), "{asked}");
    assert!(seen.iter().any(ended), "the run ended");
    drop(post);
}

/// The worker's global scope (`self`).
fn global() -> js_sys::Object {
    js_sys::global()
}

/// `self.<name>` as a function.
fn global_function(name: &str) -> js_sys::Function {
    js_sys::Reflect::get(&global(), &name.into()).unwrap().unchecked_into()
}

/// `performance.now()`, in milliseconds.
fn now_ms() -> f64 {
    let performance = js_sys::Reflect::get(&global(), &"performance".into()).unwrap();
    let now: js_sys::Function =
        js_sys::Reflect::get(&performance, &"now".into()).unwrap().unchecked_into();
    now.call0(&performance).unwrap().as_f64().unwrap()
}

/// Waits `ms` milliseconds (a macrotask: the spawned run gets its turns).
async fn sleep(ms: i32) {
    let wait = js_sys::Promise::new(&mut |resolve, _reject| {
        global_function("setTimeout").call2(&global(), &resolve, &ms.into()).unwrap();
    });
    let _ = wasm_bindgen_futures::JsFuture::from(wait).await;
}

/// Lets the browser's event loop run the spawned run (it pauses on macrotasks) until `done`
/// holds of the messages seen, or about ten seconds pass; when it did, in milliseconds
/// (`performance.now()`).
async fn until(seen: &Seen, done: impl Fn(&[FromWorker]) -> bool) -> Option<f64> {
    for _ in 0..3000 {
        if done(&seen.borrow()) {
            return Some(now_ms());
        }
        sleep(1).await;
    }
    None
}

/// Starts an offline run of cooking prep 2 and, from a macrotask (as the page's message would
/// arrive), cancels it once `events` pipeline events have been posted (0: 20 ms after the
/// start, while the demo is recorded). Checks that it ends as cancelled, with no record;
/// returns the milliseconds from the cancel to the end, and the events posted before it.
async fn cancel_after(events: usize) -> (f64, usize) {
    let (worker, seen, _post) = session();
    worker.handle(&hello(&WorkerSession::build_id()));
    let start = ToWorker::Start {
        run: 2,
        request: StartRun::offline(RunSource::Task {
            id: "cooking-prep-2".into(),
            seed: 0,
            style: "human".into(),
            fps: 5.0,
        }),
    };
    worker.handle(&start.to_json());
    let is_event = |m: &FromWorker| matches!(m, FromWorker::Event { run: 2, .. });
    if events == 0 {
        sleep(20).await;
    } else {
        until(&seen, |all| all.iter().filter(|m| is_event(m)).count() >= events).await;
    }
    let cancelled_at = now_ms();
    worker.handle(&ToWorker::Cancel { run: 2 }.to_json());
    let ended = |m: &FromWorker| {
        matches!(m, FromWorker::Failed { run: 2, .. } | FromWorker::Finished { run: 2, .. })
    };
    let ended_at = until(&seen, |all| all.iter().any(ended)).await.expect("the run ended");
    let seen = seen.borrow();
    let end = seen.iter().position(ended).expect("the run ended");
    assert!(
        matches!(&seen[end], FromWorker::Failed { run: 2, kind: FailureKind::Cancelled, .. }),
        "{:?}",
        seen[end]
    );
    assert!(
        !seen.iter().any(|m| matches!(m, FromWorker::Finished { .. } | FromWorker::Tracks { .. }))
    );
    // It was cancelled during the run: the run had posted its progress.
    assert!(seen[..end].iter().any(|m| matches!(m, FromWorker::Progress { run: 2, .. })));
    (ended_at - cancelled_at, seen[..end].iter().filter(|m| is_event(m)).count())
}

#[wasm_bindgen_test]
async fn a_cancel_posted_while_the_demo_is_recorded_ends_the_run() {
    let (latency_ms, events) = cancel_after(0).await;
    assert_eq!(events, 0, "cancelled before the pipeline started");
    console_log!("cancel during the recording acknowledged in {latency_ms:.0} ms");
}

#[wasm_bindgen_test]
async fn a_cancel_posted_during_the_pipeline_ends_the_run() {
    let (latency_ms, events) = cancel_after(60).await;
    assert!(events >= 60, "{events} events");
    console_log!("cancel after {events} events acknowledged in {latency_ms:.0} ms");
}
