//! The pddl-art engine for the browser (and Node): entry points that take texts and return
//! JSON, compiled to WebAssembly with wasm-bindgen. The same JSON as `pddl-art --json`.
//!
//! **API boundary.** No I/O and no clock: time limits are the caller's, through the
//! expansion budget (a Web Worker is stopped from outside by terminating it, or cancelled by
//! a message the worker reads at a run's pauses, `macrotask`).

pub mod exchanges;
#[cfg(target_arch = "wasm32")]
pub mod macrotask;
pub mod pictures;
pub mod session;
pub mod tracks;

use pddl::Input;
use planner::report::PlanReport;
use planner::search::{Budget, Mode, Unlimited};
use wasm_bindgen::prelude::wasm_bindgen;

/// The engine's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Parses and checks a domain (which may hold the problem too) and an optional problem.
/// Returns `{"ok", "errors", "warnings", "diagnostics"}` as JSON.
#[wasm_bindgen]
pub fn check(domain: &str, problem: Option<String>) -> String {
    let a = pddl::analyze(Input { domain, problem: problem.as_deref(), plan: None });
    check_json(&a).to_string()
}

fn check_json(a: &pddl::Analysis) -> serde_json::Value {
    let errors = a.diagnostics.iter().filter(|d| d.is_error()).count();
    serde_json::json!({
        "ok": errors == 0,
        "errors": errors,
        "warnings": a.diagnostics.len() - errors,
        "diagnostics": a.diagnostics,
    })
}

/// Renders the diagnostics of [`check`] as text (GNU `FILE:LINE:COL:` lines with carets).
#[wasm_bindgen]
pub fn check_text(domain: &str, problem: Option<String>) -> String {
    let a = pddl::analyze(Input { domain, problem: problem.as_deref(), plan: None });
    let sources = pddl::Sources {
        domain: Some(pddl::SourceFile { name: "domain.pddl", text: domain }),
        problem: problem.as_deref().map(|text| pddl::SourceFile { name: "problem.pddl", text }),
        plan: None,
    };
    pddl::render_all(&a.diagnostics, &sources)
}

/// Plans: returns the `pddl-art plan --json` object (without timings). On input errors,
/// `{"status": "error", "diagnostics": [...]}`. `max_expansions` bounds the effort
/// (0 for no bound).
#[wasm_bindgen]
pub fn plan(domain: &str, problem: &str, optimal: bool, max_expansions: f64) -> String {
    plan_value(domain, problem, optimal, max_expansions).to_string()
}

fn plan_value(
    domain: &str,
    problem: &str,
    optimal: bool,
    max_expansions: f64,
) -> serde_json::Value {
    let a = pddl::analyze(Input { domain, problem: Some(problem), plan: None });
    let Some(p) = a.problem.as_ref().filter(|_| !a.has_errors()) else {
        let mut v = check_json(&a);
        v["status"] = serde_json::json!("error");
        return v;
    };
    let task = match planner::ground(&a.domain, p) {
        Ok(t) => t,
        Err(e) => {
            return serde_json::json!({
                "status": "error",
                "diagnostics": [e.to_diagnostic(domain, problem)],
            });
        }
    };
    let budget = Budget {
        max_expansions: (max_expansions >= 1.0).then_some(max_expansions as u64),
        ..Budget::default()
    };
    let mode = if optimal { Mode::Optimal } else { Mode::Satisficing };
    let result = planner::search::search(&task, mode, budget, &mut Unlimited);
    serde_json::to_value(PlanReport::new(&task, &result, optimal)).unwrap_or_default()
}

/// Validates a plan: returns `{"valid", "steps_applied", "cost", "failure", "diagnostics"}`.
#[wasm_bindgen]
pub fn validate(domain: &str, problem: &str, plan: &str) -> String {
    let a = pddl::analyze(Input { domain, problem: Some(problem), plan: None });
    let parsed = pddl::parse_plan(plan);
    let Some(p) = a.problem.as_ref().filter(|_| !a.has_errors() && !parsed.has_errors()) else {
        let mut diags = a.diagnostics.clone();
        diags.extend(parsed.diagnostics);
        return serde_json::json!({ "valid": false, "error": "the input has errors", "diagnostics": diags }).to_string();
    };
    let texts = pddl::Texts { domain, problem, plan };
    let v = planner::validate::validate(&a.domain, p, &parsed.value, texts);
    serde_json::to_string(&v).unwrap_or_default()
}

/// A benchmark workload for subsequence DTW: the deterministic synthetic demo and query of
/// `test_support::synthetic_workload(n_demo, n_query, seed)`, built once so that the caller can time
/// [`DtwWorkload::run`] alone (the engine has no clock).
#[cfg(feature = "bench")]
#[wasm_bindgen]
pub struct DtwWorkload {
    demo: Vec<dtw::Sample>,
    query: Vec<dtw::Sample>,
}

#[cfg(feature = "bench")]
#[wasm_bindgen]
impl DtwWorkload {
    /// Builds the workload.
    #[wasm_bindgen(constructor)]
    pub fn new(n_demo: u32, n_query: u32, seed: u32) -> DtwWorkload {
        let (demo, query) =
            test_support::synthetic_workload(n_demo as usize, n_query as usize, u64::from(seed));
        DtwWorkload { demo, query }
    }

    /// Matches the query in the demo: `{"start", "end", "cost", "cells"}` or `{"error"}`.
    pub fn run(&self) -> String {
        let cells = (self.demo.len() * self.query.len()) as u64;
        match dtw::subsequence_dtw(&self.demo, &self.query, &dtw::Weights::default()) {
            Ok(m) => serde_json::json!({ "start": m.start, "end": m.end, "cost": m.cost, "cells": cells })
                .to_string(),
            Err(e) => serde_json::json!({ "error": e.to_string() }).to_string(),
        }
    }
}

/// An offline PDDL-ART run (built-in provider, full method) of a built-in task on a demo
/// recorded with `seed`, prepared once so that the caller can time [`OfflineRun::run`]
/// alone (recording and rendering excluded; the engine has no clock).
#[wasm_bindgen]
pub struct OfflineRun {
    task: grading::Task,
    demo: demo::DemoFile,
}

#[wasm_bindgen]
impl OfflineRun {
    /// Records the demo (placeholder frames: the built-in provider reads data, not images).
    #[wasm_bindgen(constructor)]
    pub fn new(task_id: &str, seed: u32) -> Result<OfflineRun, String> {
        let task = grading::builtin_task(task_id).map_err(|e| e.to_string())?;
        let demo =
            record::record_without_images(&task, u64::from(seed), &record::Style::human(), 5.0)
                .map_err(|e| e.to_string())?;
        Ok(OfflineRun { task, demo })
    }

    /// Runs the pipeline: `{"plan", "stopped", "events", "record_bytes"}`.
    pub fn run(&self) -> String {
        let input = pipeline::Input::new(&self.demo.demo, Some(&self.task.scenario));
        let provider = pipeline::BuiltinProvider::recognizing();
        let Some(record) = pipeline::run::at_once(&input, &provider, &pipeline::Config::default())
        else {
            return serde_json::json!({ "error": "the built-in provider waited" }).to_string();
        };
        serde_json::json!({
            "plan": record.result.plan,
            "stopped": record.result.stopped,
            "events": record.events.len(),
            "record_bytes": record.to_json().len(),
        })
        .to_string()
    }
}

/// The engine's Web Worker: the page's messages in (JSON text, [`protocol::ToWorker`]), the
/// worker's out through `post` ([`protocol::FromWorker`]); runs go on the browser's event
/// loop. The worker script is `const w = new WorkerSession(m => postMessage(m));
/// onmessage = e => w.handle(e.data);`.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen]
pub struct WorkerSession {
    session: std::rc::Rc<session::Session>,
    post: session::Post,
}

#[cfg(target_arch = "wasm32")]
#[wasm_bindgen]
impl WorkerSession {
    /// A session that posts its messages (JSON text) through `post`; models are reached
    /// through the pddl-art proxy at `origin` (the page's, `self.location.origin`: its
    /// `/v1`), none when it is empty.
    #[wasm_bindgen(constructor)]
    pub fn new(post: js_sys::Function, origin: Option<String>) -> WorkerSession {
        let post: session::Post = std::rc::Rc::new(move |message: protocol::FromWorker| {
            // A post that throws (a closed port) has nowhere to report to.
            let _ = post.call1(&wasm_bindgen::JsValue::NULL, &message.to_json().into());
        });
        let pause = std::rc::Rc::new(macrotask::Macrotask);
        let connect = origin.filter(|o| !o.trim().is_empty()).map(proxy_connection);
        let session = session::Session::with_models(session::build_id(), pause, connect);
        WorkerSession { session, post }
    }

    /// Handles one message from the page.
    pub fn handle(&self, message: &str) {
        if let Some(run) = self.session.handle(message, &self.post) {
            wasm_bindgen_futures::spawn_local(run);
        }
    }

    /// This build's id (what the page's hello must carry).
    #[wasm_bindgen(js_name = buildId)]
    pub fn build_id() -> String {
        session::build_id()
    }
}

/// The connection to the proxy at `origin`: OpenAI's wire format on its `/v1`, no key (the
/// proxy holds them), not streamed, five minutes per exchange (the proxy's own limit).
#[cfg(target_arch = "wasm32")]
fn proxy_connection(origin: String) -> session::Connect {
    std::rc::Rc::new(move || {
        let base_url = format!("{}/v1", origin.trim_end_matches('/'));
        let config = vlm_http::HttpConfig {
            base_url: base_url.clone(),
            timeout_secs: 300.0,
            ..vlm_http::HttpConfig::default()
        };
        let client = vlm_http::HttpClient::new(config).map_err(|e| e.to_string())?;
        Ok((Box::new(client) as Box<dyn vlm::VlmClient>, base_url))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain d) (:predicates (p) (q))
        (:action a :parameters () :precondition (p) :effect (q)))";

    #[test]
    fn entry_points_speak_json() {
        let v: serde_json::Value =
            serde_json::from_str(&check("(define (domain d) (:action a :effect (r)))", None))
                .unwrap_or_default();
        assert_eq!(v["ok"], false);
        let prob = "(define (problem x) (:domain d) (:init (p)) (:goal (q)))";
        let v: serde_json::Value =
            serde_json::from_str(&plan(DOMAIN, prob, true, 0.0)).unwrap_or_default();
        assert_eq!(v["status"], "plan");
        assert_eq!(v["plan"][0], "(a)");
        let v: serde_json::Value =
            serde_json::from_str(&validate(DOMAIN, prob, "(a)\n")).unwrap_or_default();
        assert_eq!(v["valid"], true);
    }

    #[cfg(feature = "bench")]
    #[test]
    fn the_dtw_workload_runs_and_reports_its_errors() {
        let v: serde_json::Value =
            serde_json::from_str(&DtwWorkload::new(500, 20, 3).run()).unwrap_or_default();
        assert_eq!(v["cells"], 10_000);
        assert!(v["end"].as_u64() >= v["start"].as_u64());
        let v: serde_json::Value =
            serde_json::from_str(&DtwWorkload::new(0, 20, 3).run()).unwrap_or_default();
        assert_eq!(v["error"], "the demonstration trajectory is empty");
    }
}
