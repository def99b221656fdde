//! What the page shows of a run, read from the worker's messages: the stages of Algorithm 1
//! with their state and details, and the final files. Plain data, no browser: tested natively.

use std::sync::Arc;

use protocol::{Exchange, ShownMessage, ShownPart};
use serde_json::Value;

/// Where a stage stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageState {
    /// Not reached yet.
    Pending,
    /// Started, not finished.
    Running,
    /// Its check passed first time.
    Passed,
    /// Its check passed after a correction.
    Corrected,
    /// Its check failed (or could not run).
    Failed,
    /// The run ended (cancelled, or failed elsewhere) while it ran.
    Stopped,
}

impl StageState {
    /// The word shown (and the CSS class).
    pub fn word(self) -> &'static str {
        match self {
            StageState::Pending => "pending",
            StageState::Running => "running",
            StageState::Passed => "passed",
            StageState::Corrected => "corrected",
            StageState::Failed => "failed",
            StageState::Stopped => "stopped",
        }
    }
}

/// One stage in the list.
#[derive(Clone, Debug, PartialEq)]
pub struct StageRow {
    /// The stage's id in the events (`cross_validation`).
    pub id: String,
    /// Where it stands.
    pub state: StageState,
    /// Whether a correction was asked for in it.
    pub corrected: bool,
    /// What happened, a line each.
    pub details: Vec<Detail>,
    /// The model exchanges made while it ran, as they happened (live model runs only).
    pub exchanges: Vec<Arc<ExchangeView>>,
}

/// One thing that happened in a stage: a line, and text shown as it is (diagnostics, a
/// diff), if any.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Detail {
    /// The line.
    pub line: String,
    /// Preformatted text under it.
    pub block: Option<String>,
    /// The plan step it is about, from 1 (choosing the line selects the step).
    pub step: Option<usize>,
    /// A model exchange, shown folded under the line: what was asked, the frames shown, the
    /// reply, the tool calls and their results.
    pub exchange: Option<String>,
}

impl Detail {
    fn of_step(step: u64, line: String) -> Detail {
        Detail { line, step: usize::try_from(step).ok().filter(|&s| s > 0), ..Detail::default() }
    }
}

impl From<String> for Detail {
    fn from(line: String) -> Detail {
        Detail { line, ..Detail::default() }
    }
}

impl From<&str> for Detail {
    fn from(line: &str) -> Detail {
        Detail { line: line.to_owned(), ..Detail::default() }
    }
}

/// An `asked` event as a stage's line and its folded exchange. The question is the record's
/// (the prompt's wording is the provider's: `assets/prompts/`); the task text every question
/// repeats is left out, and frames are named by reference (the pictures stay in the worker).
fn exchange(event: &Value) -> Detail {
    let question = &event["question"];
    let asked = text(&question["stage"]).replace('_', " ");
    let mut frames = Vec::new();
    collect_frames(question, &mut frames);
    let reply = &event["reply"]["Ok"];
    let calls = reply["tool_calls"].as_array().map_or(&[][..], Vec::as_slice);
    let tokens =
        (reply["input_tokens"].as_u64().unwrap_or(0), reply["output_tokens"].as_u64().unwrap_or(0));
    let step = question["step"].as_u64().and_then(|s| usize::try_from(s).ok()).filter(|&s| s > 0);
    let mut line = format!("asked: {asked}");
    if let Some(step) = step {
        line.push_str(&format!(" of step {step}"));
    }
    if !frames.is_empty() {
        line.push_str(&format!(", {} frame(s) shown", frames.len()));
    }
    if !calls.is_empty() {
        line.push_str(&format!(", {} tool call(s)", calls.len()));
    }
    if tokens != (0, 0) {
        line.push_str(&format!(", {} tokens in, {} out", tokens.0, tokens.1));
    }
    let mut shown = question.clone();
    if let Some(fields) = shown.as_object_mut() {
        fields.remove("task");
        fields.remove("stage");
    }
    let mut folded = String::from("Asked\n");
    folded.push_str(&serde_json::to_string_pretty(&shown).unwrap_or_default());
    if !frames.is_empty() {
        folded.push_str("\n\nFrames shown\n");
        folded.push_str(&frames.join(", "));
    }
    for call in calls {
        let result = match call["result"].get("Ok") {
            Some(ok) => ok.to_string(),
            None => format!("error: {}", text(&call["result"]["Err"])),
        };
        folded.push_str(&format!(
            "\n\nTool call {}({})\n→ {result}",
            text(&call["name"]),
            call["arguments"]
        ));
    }
    folded.push_str("\n\nReply\n");
    match event["reply"].get("Err") {
        Some(error) => folded.push_str(&format!(
            "(none: {})",
            error.as_str().map_or_else(|| error.to_string(), str::to_owned)
        )),
        None => folded.push_str(text(&reply["text"])),
    }
    Detail { line, step, exchange: Some(folded), ..Detail::default() }
}

/// The frames a question refers to (`{"of": "demo", "index", "sample"}` and
/// `{"of": "execution", "sample"}`), in words, in order.
fn collect_frames(value: &Value, out: &mut Vec<String>) {
    match value {
        Value::Object(fields) => match fields.get("of").and_then(Value::as_str) {
            Some("demo") => {
                out.push(format!("demo frame {}", fields.get("index").unwrap_or(&Value::Null)))
            }
            Some("execution") => {
                out.push(format!(
                    "execution sample {}",
                    fields.get("sample").unwrap_or(&Value::Null)
                ));
            }
            _ => fields.values().for_each(|v| collect_frames(v, out)),
        },
        Value::Array(items) => items.iter().for_each(|v| collect_frames(v, out)),
        _ => {}
    }
}

impl StageRow {
    fn new(id: &str) -> StageRow {
        StageRow {
            id: id.to_owned(),
            state: StageState::Pending,
            corrected: false,
            details: vec![],
            exchanges: vec![],
        }
    }

    /// The stage's name in words.
    pub fn label(&self) -> String {
        stage_label(&self.id)
    }
}

/// The stages a method is known to run, in order (NL2PLAN's appear as they come).
pub fn expected_stages(method: &str) -> &'static [&'static str] {
    const STAGE1: [&str; 3] = ["generate", "syntax", "feasibility"];
    const ALL: [&str; 7] = [
        "generate",
        "syntax",
        "feasibility",
        "initial_state",
        "plan_semantics",
        "execution",
        "cross_validation",
    ];
    match method {
        "pddl-art" => &ALL,
        "stage1" => &STAGE1,
        "zero-shot" => &STAGE1[..1],
        _ => &[],
    }
}

/// A stage id in words.
pub fn stage_label(id: &str) -> String {
    match id {
        "generate" => "Generate".into(),
        "syntax" => "Syntax check".into(),
        "feasibility" => "Planning feasibility".into(),
        "initial_state" => "Initial state".into(),
        "plan_semantics" => "Plan vs task".into(),
        "execution" => "Execution".into(),
        "cross_validation" => "Predicate cross-validation".into(),
        "nl2plan_types" => "NL2PLAN: types".into(),
        "nl2plan_hierarchy" => "NL2PLAN: hierarchy".into(),
        "nl2plan_actions" => "NL2PLAN: actions".into(),
        "nl2plan_action" => "NL2PLAN: action construction".into(),
        "nl2plan_task" => "NL2PLAN: task".into(),
        other => other.replace('_', " "),
    }
}

/// A model exchange as the stage shows it: its images already URLs (made once, when it
/// arrives, so that redrawing the stages copies no image).
#[derive(Clone, Debug, PartialEq)]
pub struct ExchangeView {
    /// The system text.
    pub system: Option<String>,
    /// The messages sent.
    pub messages: Vec<MessageView>,
    /// The reply, or why there was none.
    pub reply: Result<MessageView, String>,
}

/// One message: who speaks, and its pieces.
#[derive(Clone, Debug, PartialEq)]
pub struct MessageView {
    /// `user`, `assistant`, `tool`.
    pub role: String,
    /// The pieces, in order.
    pub parts: Vec<PartView>,
}

/// One piece of a message.
#[derive(Clone, Debug, PartialEq)]
pub enum PartView {
    /// Text.
    Text(String),
    /// An image sent, by its URL (none: it could not be shown).
    Image(Option<String>),
    /// A tool call, `name(arguments)`.
    Call(String),
    /// A tool's result.
    Result(String),
}

impl ExchangeView {
    /// `exchange`, its images made URLs by `url(bytes, mime)`.
    pub fn of(exchange: &Exchange, url: &mut dyn FnMut(&[u8], &str) -> Option<String>) -> Self {
        let mut message = |m: &ShownMessage| MessageView {
            role: m.role.clone(),
            parts: m
                .parts
                .iter()
                .map(|p| match p {
                    ShownPart::Text { text } => PartView::Text(text.clone()),
                    ShownPart::Image { media_type, bytes } => {
                        PartView::Image(url(bytes, media_type))
                    }
                    ShownPart::ToolCall { name, arguments } => {
                        PartView::Call(format!("{name}({arguments})"))
                    }
                    ShownPart::ToolResult { content, is_error } => PartView::Result(if *is_error {
                        format!("error: {content}")
                    } else {
                        content.clone()
                    }),
                })
                .collect(),
        };
        ExchangeView {
            system: exchange.system.clone(),
            messages: exchange.messages.iter().map(&mut message).collect(),
            reply: exchange.reply.as_ref().map(&mut message).map_err(Clone::clone),
        }
    }

    /// The URLs of its images (to free them).
    pub fn image_urls(&self) -> Vec<&str> {
        let reply = self.reply.as_ref().ok().into_iter();
        self.messages
            .iter()
            .chain(reply)
            .flat_map(|m| &m.parts)
            .filter_map(|p| match p {
                PartView::Image(Some(url)) => Some(url.as_str()),
                _ => None,
            })
            .collect()
    }
}

/// A run as the page shows it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunView {
    /// The stages, in the order they run.
    pub stages: Vec<StageRow>,
    /// The stage started last (details of stage-less events go to it).
    current: Option<usize>,
    /// Corrections asked for.
    pub corrections: usize,
    /// The latest version's number.
    pub version: Option<u64>,
}

fn text(v: &Value) -> &str {
    v.as_str().unwrap_or_default()
}

impl RunView {
    /// A run of `method` before its first event.
    pub fn new(method: &str) -> RunView {
        RunView {
            stages: expected_stages(method).iter().map(|s| StageRow::new(s)).collect(),
            ..RunView::default()
        }
    }

    fn row(&mut self, id: &str) -> usize {
        match self.stages.iter().position(|s| s.id == id) {
            Some(i) => i,
            None => {
                self.stages.push(StageRow::new(id));
                self.stages.len() - 1
            }
        }
    }

    /// A model exchange of the live run: it belongs to the stage running.
    pub fn exchange(&mut self, exchange: ExchangeView) {
        let i = match self.current {
            Some(i) => i,
            None => self.row("generate"),
        };
        self.stages[i].exchanges.push(Arc::new(exchange));
    }

    fn note(&mut self, stage: Option<&str>, line: impl Into<Detail>) {
        let i = match stage {
            Some(id) => self.row(id),
            None => match self.current {
                Some(i) => i,
                None => self.row("generate"),
            },
        };
        self.stages[i].details.push(line.into());
    }

    /// Reads one pipeline event (the run record's JSON form); an event it does not know is
    /// ignored, never an error.
    ///
    /// Longer than our usual bound: one short, independent arm per event kind of the run
    /// record, so that the page's reading of the record is one list to compare with
    /// `pipeline::Event` (splitting it by arm is the next step when it grows).
    pub fn apply(&mut self, event: &Value) {
        let stage = event.get("stage").and_then(Value::as_str);
        match text(&event["event"]) {
            "stage_started" => {
                let i = self.row(stage.unwrap_or("unknown"));
                self.stages[i].state = StageState::Running;
                self.current = Some(i);
            }
            "stage_finished" => {
                let i = self.row(stage.unwrap_or("unknown"));
                let row = &mut self.stages[i];
                let passed = event["passed"].as_bool().unwrap_or(false);
                row.state = match (passed, row.corrected) {
                    (true, false) => StageState::Passed,
                    (true, true) => StageState::Corrected,
                    (false, _) => StageState::Failed,
                };
                if event["not_run"].as_bool().unwrap_or(false) {
                    row.details.push("not run".into());
                }
                let note = text(&event["note"]);
                if !note.is_empty() {
                    row.details.push(note.into());
                }
            }
            "correction" => {
                let check = text(&event["check"]).to_owned();
                let i = self.row(&check);
                self.stages[i].corrected = true;
                self.corrections += 1;
                let round = event["round"].as_u64().unwrap_or(1);
                self.stages[i].details.push(format!("correction asked (round {round})").into());
            }
            "version" => {
                let v = &event["version"];
                let number = v["number"].as_u64().unwrap_or(0);
                self.version = Some(number);
                let changed = v["diff"].as_array().map_or(0, Vec::len);
                let line = match v["corrects"].as_str() {
                    Some(check) => format!(
                        "version {number}: corrects the {} ({changed} changed line{})",
                        stage_label(check).to_lowercase(),
                        if changed == 1 { "" } else { "s" }
                    ),
                    None => format!("version {number} drafted"),
                };
                let diff: String = v["diff"]
                    .as_array()
                    .map(|lines| {
                        lines
                            .iter()
                            .map(|d| {
                                format!(
                                    "{} {}:{} {}\n",
                                    text(&d["op"]),
                                    text(&d["file"]),
                                    d["line"].as_u64().unwrap_or(0),
                                    text(&d["text"]).trim()
                                )
                            })
                            .collect()
                    })
                    .unwrap_or_default();
                let check = v["corrects"].as_str().map(str::to_owned);
                let block = (!diff.is_empty()).then(|| diff.trim_end().to_owned());
                self.note(check.as_deref(), Detail { line, block, ..Detail::default() });
            }
            "syntax" => {
                let report = &event["report"];
                let diagnostics = report["diagnostics"].as_array().cloned().unwrap_or_default();
                let count = |severity: &str| {
                    diagnostics.iter().filter(|d| d["severity"] == severity).count()
                };
                let (errors, warnings) = (count("error"), count("warning"));
                let version = event["version"].as_u64().unwrap_or(0);
                let line = format!(
                    "version {version}: {errors} error{}, {warnings} warning{}",
                    if errors == 1 { "" } else { "s" },
                    if warnings == 1 { "" } else { "s" }
                );
                let rendered = text(&report["rendered"]).trim_end();
                let block = (!rendered.is_empty()).then(|| rendered.to_owned());
                self.note(Some("syntax"), Detail { line, block, ..Detail::default() });
            }
            "planner" => {
                let report = &event["report"];
                let version = event["version"].as_u64().unwrap_or(0);
                let line = if report["ok"].as_bool().unwrap_or(false) {
                    let steps = report["plan"].as_array().map_or(0, Vec::len);
                    format!("version {version}: a plan of {steps} steps")
                } else {
                    let status = text(&report["report"]["status"]);
                    let reason = text(&report["report"]["reason"]);
                    format!("version {version}: {status}: {reason}")
                };
                self.note(Some("feasibility"), line);
            }
            "verdict" => {
                let mismatches: Vec<&str> = event["mismatches"]
                    .as_array()
                    .map(|m| m.iter().map(text).collect())
                    .unwrap_or_default();
                let verdict = if mismatches.is_empty() {
                    "agrees".to_owned()
                } else {
                    format!("disagrees: {}", mismatches.join("; "))
                };
                if let Some(step) = event["step"].as_u64() {
                    // The step's segment line, if it came first, takes the verdict.
                    let i = self.row(stage.unwrap_or("cross_validation"));
                    let prefix = format!("step {step} (");
                    match self.stages[i].details.iter_mut().find(|d| d.line.starts_with(&prefix)) {
                        Some(detail) => {
                            detail.line.push_str("; predicates: ");
                            detail.line.push_str(&verdict);
                        }
                        None => self.stages[i]
                            .details
                            .push(Detail::of_step(step, format!("step {step}: {verdict}"))),
                    }
                } else {
                    let version = event["version"].as_u64().unwrap_or(0);
                    self.note(stage, format!("version {version}: {verdict}"));
                }
            }
            "executed" => {
                let report = &event["report"];
                let done = report["steps"].as_array().map_or(0, Vec::len);
                let total = event["plan"].as_array().map_or(0, Vec::len);
                let mut line = format!(
                    "version {}: {done} of {total} steps executed",
                    event["version"].as_u64().unwrap_or(0)
                );
                if let Some(failure) = report.get("failure").filter(|f| !f.is_null()) {
                    line.push_str(": ");
                    line.push_str(&match failure.as_str() {
                        Some(s) => s.to_owned(),
                        None => failure.to_string(),
                    });
                }
                self.note(Some("execution"), line);
            }
            "segment" => {
                let segment = &event["segment"];
                let t = |i: usize| segment["demo_t_s"][i].as_f64().unwrap_or(0.0);
                let step = event["step"].as_u64().unwrap_or(0);
                let line = format!(
                    "step {step} ({}): matched the demo at {:.1}–{:.1} s",
                    text(&segment["step"]).trim_matches(|c| c == '(' || c == ')'),
                    t(0),
                    t(1)
                );
                self.note(Some("cross_validation"), Detail::of_step(step, line));
            }
            "unmatched" => {
                let step = event["step"].as_u64().unwrap_or(0);
                let line = format!(
                    "step {step}: no demonstrated motion resembles it (not cross-validated)"
                );
                self.note(Some("cross_validation"), Detail::of_step(step, line));
            }
            "not_checked" => {
                let line = format!(
                    "step {} not checked: {}",
                    event["step"].as_u64().unwrap_or(0),
                    text(&event["reason"])
                );
                self.note(stage, line);
            }
            "unusable_reply" => {
                self.note(None, format!("unusable reply: {}", text(&event["reason"])));
            }
            "asked" => {
                self.note(None, exchange(event));
                if let Some(error) = event["reply"].get("Err") {
                    let error = error.as_str().map_or_else(|| error.to_string(), str::to_owned);
                    self.note(None, format!("the provider failed: {error}"));
                }
            }
            _ => {}
        }
    }

    /// Marks what was still running as stopped (the run ended without finishing it).
    pub fn stop(&mut self) {
        for row in &mut self.stages {
            if row.state == StageState::Running {
                row.state = StageState::Stopped;
            }
        }
    }
}

/// The final files of a finished run, from its record's `result`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunResult {
    /// domain.pddl.
    pub domain: String,
    /// problem.pddl.
    pub problem: String,
    /// The plan, a step a line.
    pub plan: Vec<String>,
    /// What the run did not check (stages, steps), in words.
    pub not_run: Vec<String>,
}

impl RunResult {
    /// Reads a run record's result (missing parts are empty).
    pub fn from_record(record: &Value) -> RunResult {
        let result = &record["result"];
        let plan = result["plan"]
            .as_array()
            .map(|p| p.iter().map(|s| text(s).to_owned()).collect())
            .unwrap_or_default();
        let not_run = result["not_run"]
            .as_array()
            .map(|n| {
                n.iter().map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_owned)).collect()
            })
            .unwrap_or_default();
        RunResult {
            domain: text(&result["files"]["domain"]).to_owned(),
            problem: text(&result["files"]["problem"]).to_owned(),
            plan,
            not_run,
        }
    }

    /// The plan file's text.
    pub fn plan_text(&self) -> String {
        self.plan.iter().map(|s| format!("{s}\n")).collect()
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    #[test]
    fn stages_go_from_pending_to_corrected_with_their_details() {
        let mut run = RunView::new("pddl-art");
        assert_eq!(run.stages.len(), 7);
        assert!(run.stages.iter().all(|s| s.state == StageState::Pending));
        for event in [
            json!({"event": "stage_started", "stage": "generate"}),
            json!({"event": "version", "version": {"number": 0, "corrects": null, "diff": []}}),
            json!({"event": "stage_finished", "stage": "generate", "passed": true}),
            json!({"event": "stage_started", "stage": "syntax"}),
            json!({"event": "syntax", "version": 0, "report": {"ok": false, "diagnostics": [{"severity": "error"}], "rendered": "domain.pddl:28:8: error: undeclared predicate"}}),
            json!({"event": "correction", "check": "syntax", "round": 1}),
            json!({"event": "version", "version": {"number": 1, "corrects": "syntax", "diff": [{"file": "domain", "op": "+", "line": 28, "text": "  (hand_empty)"}, {"op": "-"}]}}),
            json!({"event": "stage_finished", "stage": "syntax", "passed": true}),
            json!({"event": "stage_started", "stage": "feasibility"}),
            json!({"event": "something_new", "stage": "feasibility"}),
        ] {
            run.apply(&event);
        }
        let words: Vec<_> = run.stages.iter().map(|s| s.state.word()).collect();
        assert_eq!(words[..4], ["passed", "corrected", "running", "pending"]);
        assert_eq!(run.corrections, 1);
        let lines = |i: usize| -> Vec<String> {
            run.stages[i].details.iter().map(|d| d.line.clone()).collect()
        };
        assert_eq!(lines(0), ["version 0 drafted"]);
        assert_eq!(
            lines(1),
            [
                "version 0: 1 error, 0 warnings",
                "correction asked (round 1)",
                "version 1: corrects the syntax check (2 changed lines)",
            ]
        );
        assert_eq!(
            run.stages[1].details[0].block.as_deref(),
            Some("domain.pddl:28:8: error: undeclared predicate")
        );
        assert_eq!(
            run.stages[1].details[2].block.as_deref(),
            Some("+ domain:28 (hand_empty)\n- :0")
        );
        run.stop();
        assert_eq!(run.stages[2].state, StageState::Stopped);
    }

    #[test]
    fn garbage_events_are_ignored_and_unknown_stages_appended() {
        let mut run = RunView::new("nl2plan");
        run.apply(&json!(null));
        run.apply(&json!({"event": 3}));
        run.apply(&json!({"event": "stage_started", "stage": "nl2plan_types"}));
        run.apply(&json!({"event": "verdict"}));
        assert_eq!(run.stages.len(), 1);
        assert_eq!(run.stages[0].label(), "NL2PLAN: types");
        assert_eq!(run.stages[0].details, [Detail::from("version 0: agrees")]);
    }

    #[test]
    fn a_step_verdict_joins_its_segment_line() {
        let mut run = RunView::new("pddl-art");
        run.apply(&json!({"event": "segment", "step": 1, "segment": {"step": "(grasp cap)", "demo_t_s": [1.0, 2.25]}}));
        run.apply(&json!({"event": "verdict", "stage": "cross_validation", "version": 0, "step": 1, "mismatches": []}));
        run.apply(&json!({"event": "verdict", "stage": "cross_validation", "version": 0, "step": 2, "mismatches": ["(holding cap) is false"]}));
        let details = &run.stages[6].details;
        assert_eq!(
            details[0].line,
            "step 1 (grasp cap): matched the demo at 1.0–2.2 s; predicates: agrees"
        );
        assert_eq!(details[1].line, "step 2: disagrees: (holding cap) is false");
    }

    #[test]
    fn a_model_exchange_is_a_line_with_the_question_frames_tools_and_reply_folded() {
        let mut run = RunView::new("pddl-art");
        run.apply(&json!({"event": "stage_started", "stage": "cross_validation"}));
        run.apply(&json!({"event": "asked", "question": {
            "stage": "evaluate_predicates", "task": {"description": "long"}, "step": 2,
            "demo": [{"of": "demo", "index": 4, "sample": 40}],
            "execution": [{"of": "execution", "sample": 310}]
        }, "reply": {"Ok": {"text": "{\"verdicts\": []}", "input_tokens": 900, "output_tokens": 40,
            "tool_calls": [{"name": "proximity", "arguments": {"a": "cap"}, "result": {"Ok": 0.02}},
                           {"name": "temporal", "arguments": {}, "result": {"Err": "no such atom"}}]}}}));
        run.apply(&json!({"event": "asked", "question": {"stage": "generate", "keyframes": []},
            "reply": {"Err": "timeout"}}));
        let details = &run.stages[6].details;
        assert_eq!(
            details[0].line,
            "asked: evaluate predicates of step 2, 2 frame(s) shown, 2 tool call(s), 900 tokens in, 40 out"
        );
        assert_eq!(details[0].step, Some(2));
        let folded = details[0].exchange.as_deref().unwrap();
        assert!(!folded.contains("long"), "the task text is left out: {folded}");
        assert!(folded.contains("Frames shown\ndemo frame 4, execution sample 310"), "{folded}");
        assert!(folded.contains("Tool call proximity({\"a\":\"cap\"})\n→ 0.02"), "{folded}");
        assert!(folded.contains("→ error: no such atom"), "{folded}");
        assert!(folded.ends_with("Reply\n{\"verdicts\": []}"), "{folded}");
        assert_eq!(details[1].line, "asked: generate");
        assert!(details[1].exchange.as_deref().unwrap().ends_with("Reply\n(none: timeout)"));
        assert_eq!(details[2].line, "the provider failed: timeout");
    }

    #[test]
    fn a_live_exchange_goes_to_the_stage_running() {
        let mut run = RunView::new("pddl-art");
        let sent = Exchange {
            system: Some("You write PDDL.".into()),
            messages: vec![ShownMessage {
                role: "user".into(),
                parts: vec![
                    ShownPart::Text { text: "Draft it.".into() },
                    ShownPart::Image { media_type: "image/png".into(), bytes: vec![1, 2] },
                    ShownPart::ToolResult { content: "0.2".into(), is_error: true },
                ],
            }],
            reply: Err("timeout".into()),
        };
        let mut made = Vec::new();
        let exchange = ExchangeView::of(&sent, &mut |bytes, mime| {
            made.push((bytes.to_vec(), mime.to_owned()));
            Some("blob:1".into())
        });
        assert_eq!(made, [(vec![1, 2], "image/png".to_owned())]);
        assert_eq!(
            exchange.messages[0].parts,
            [
                PartView::Text("Draft it.".into()),
                PartView::Image(Some("blob:1".into())),
                PartView::Result("error: 0.2".into())
            ]
        );
        assert_eq!(exchange.image_urls(), ["blob:1"]);
        run.exchange(exchange.clone());
        run.apply(&json!({"event": "stage_started", "stage": "initial_state"}));
        run.exchange(exchange.clone());
        run.exchange(exchange);
        assert_eq!(run.stages[0].exchanges.len(), 1, "before any stage: the draft's");
        assert_eq!(run.stages[3].exchanges.len(), 2);
    }

    #[test]
    fn the_result_is_read_from_the_record() {
        let record = json!({"result": {"files": {"domain": "(define (domain d))", "problem": "p"}, "plan": ["(a)", "(b x)"], "version": 0}});
        let result = RunResult::from_record(&record);
        assert_eq!(result.domain, "(define (domain d))");
        assert_eq!(result.plan_text(), "(a)\n(b x)\n");
        assert_eq!(RunResult::from_record(&json!("x")), RunResult::default());
    }
}
