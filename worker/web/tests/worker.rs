//! The engine's worker session in a dedicated Web Worker, as the page drives it: the hello
//! (a stale build refused), the task list, and an offline run on check oil to its record,
//! every message through the JavaScript poster as JSON text.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::cell::RefCell;
use std::rc::Rc;

use pddl_art_web::WorkerSession;
use protocol::{FromWorker, RunSource, StartRun, ToWorker};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::Closure;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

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
    let session = WorkerSession::new(post.as_ref().unchecked_ref::<js_sys::Function>().clone());
    (session, seen, post)
}

/// Lets the browser's event loop run the spawned run (the offline run never waits, so a few
/// turns of the microtask queue finish it).
async fn turns(n: usize) {
    for _ in 0..n {
        let resolved = js_sys::Promise::resolve(&wasm_bindgen::JsValue::NULL);
        let _ = wasm_bindgen_futures::JsFuture::from(resolved).await;
    }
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
    turns(50).await;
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
