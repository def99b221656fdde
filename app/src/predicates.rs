//! The predicate table: per plan step of the last cross-validated version, each
//! precondition and effect the model was asked about, its values on the demo and the
//! execution (the verdict's table) and the mismatch computed from them, the frames compared
//! and the tool calls
//! (name, arguments, result) made while answering. Read from the run's events
//! (`asked` with an `evaluate_predicates` question, `verdict` of `cross_validation`), the
//! same live and replayed; plain data, tested natively.

use serde_json::Value;

/// Whether a row is a precondition or an effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Checked before the step.
    Precondition,
    /// Checked after the step.
    Effect,
}

impl Side {
    /// The word shown.
    pub fn word(self) -> &'static str {
        match self {
            Side::Precondition => "pre",
            Side::Effect => "effect",
        }
    }
}

/// One precondition or effect and its verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Precondition or effect.
    pub side: Side,
    /// The grounded atom or literal, as asked (`(holding cap)`, `(not (at cap))`).
    pub atom: String,
    /// The mismatch found for it (`None`: the same on demo and execution, or not judged).
    pub mismatch: Option<String>,
    /// The atom's values on the demonstration and the execution, from the verdict's table
    /// (`None` each: not judged; the whole `None`: the verdict has no table).
    pub values: Option<(Option<bool>, Option<bool>)>,
}

impl Row {
    /// The cell for a row without a mismatch: what was judged.
    pub fn agreement(&self) -> String {
        let word = |v: Option<bool>| v.map_or_else(|| "not judged".to_owned(), |b| b.to_string());
        match self.values {
            None => "same on both".into(),
            Some((None, None)) => "not judged".into(),
            Some((Some(d), Some(e))) if d == e => format!("same on both: {d}"),
            Some((d, e)) => format!("demo {}, execution {}", word(d), word(e)),
        }
    }
}

/// One tool call made while answering.
#[derive(Clone, Debug, PartialEq)]
pub struct Call {
    /// The tool (`proximity`, `temporal`).
    pub name: String,
    /// Its arguments, as JSON text.
    pub arguments: String,
    /// What it returned, as JSON text, or its error.
    pub result: Result<String, String>,
}

/// The predicate checks of one plan step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepChecks {
    /// The plan step, from 1.
    pub step: usize,
    /// The version whose plan it belongs to.
    pub version: u64,
    /// The grounded action.
    pub action: String,
    /// Its preconditions and effects.
    pub rows: Vec<Row>,
    /// Mismatches that name none of the rows' atoms.
    pub other: Vec<String>,
    /// The demo frames compared, as `t=1.1 s`-free text: `frame 5, frame 25` (or samples).
    pub demo_at: String,
    /// The execution samples compared.
    pub execution_at: String,
    /// The tool calls made while answering.
    pub calls: Vec<Call>,
    /// Why no verdict came (a provider error, an unusable reply), if none did.
    pub no_verdict: Option<String>,
}

fn text(v: &Value) -> &str {
    v.as_str().unwrap_or_default()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array().into_iter().flatten().filter_map(Value::as_str).map(str::to_owned).collect()
}

/// `frame 5, frame 25` from the question's frame references.
fn frames_at(v: &Value) -> String {
    let parts: Vec<String> = v
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|f| match (f["index"].as_u64(), f["sample"].as_u64()) {
            (Some(i), _) => Some(format!("frame {i}")),
            (None, Some(s)) => Some(format!("sample {s}")),
            (None, None) => None,
        })
        .collect();
    if parts.is_empty() { "none".into() } else { parts.join(", ") }
}

fn calls_of(reply: &Value) -> Vec<Call> {
    reply["tool_calls"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|c| Call {
            name: text(&c["name"]).to_owned(),
            arguments: c["arguments"].to_string(),
            result: match (&c["result"]["Ok"], &c["result"]["Err"]) {
                (Value::Null, Value::Null) => Err("no result recorded".into()),
                (Value::Null, err) => {
                    Err(err.as_str().map_or_else(|| err.to_string(), str::to_owned))
                }
                (ok, _) => Ok(ok.to_string()),
            },
        })
        .collect()
}

/// The mismatch that names `atom` (its text, or its text with the polarity dropped).
fn naming<'m>(mismatches: &'m [String], atom: &str) -> Option<&'m String> {
    let bare = atom.strip_prefix("(not ").and_then(|a| a.strip_suffix(')')).unwrap_or(atom);
    mismatches
        .iter()
        .find(|m| m.starts_with(atom))
        .or_else(|| mismatches.iter().find(|m| m.contains(bare)))
}

/// `row`'s values in a verdict's table (rows are stored by their positive atom, so a
/// negated literal's values are negated back); not judged when the table has no row for it.
fn values_of(table: &[Value], row: &Row) -> (Option<bool>, Option<bool>) {
    let (atom, positive) = match row.atom.strip_prefix("(not ").and_then(|a| a.strip_suffix(')')) {
        Some(inner) => (inner.trim(), false),
        None => (row.atom.as_str(), true),
    };
    let when = match row.side {
        Side::Precondition => "before",
        Side::Effect => "after",
    };
    let norm = |t: &str| t.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
    let Some(found) =
        table.iter().find(|r| text(&r["when"]) == when && norm(text(&r["atom"])) == norm(atom))
    else {
        return (None, None);
    };
    let side = |v: &Value| v.as_bool().map(|b| b == positive);
    (side(&found["demo"]), side(&found["execution"]))
}

/// The table: one entry per step of the last version whose steps were cross-validated, in
/// step order.
pub fn table(events: &[Value]) -> Vec<StepChecks> {
    let mut out: Vec<StepChecks> = Vec::new();
    // The version a question belongs to is the last `executed` one before it.
    let mut version = 0;
    for event in events {
        match text(&event["event"]) {
            "executed" => version = event["version"].as_u64().unwrap_or(version),
            "asked" if text(&event["question"]["stage"]) == "evaluate_predicates" => {
                let q = &event["question"];
                let Some(step) = q["step"].as_u64().map(|s| s as usize) else { continue };
                let mut rows: Vec<Row> = strings(&q["preconditions"])
                    .into_iter()
                    .map(|atom| Row {
                        side: Side::Precondition,
                        atom,
                        mismatch: None,
                        values: None,
                    })
                    .collect();
                rows.extend(strings(&q["effects"]).into_iter().map(|atom| Row {
                    side: Side::Effect,
                    atom,
                    mismatch: None,
                    values: None,
                }));
                let reply = &event["reply"];
                let no_verdict = match (&reply["Ok"], &reply["Err"]) {
                    (Value::Null, Value::Null) => Some("the reply was not recorded".to_owned()),
                    (Value::Null, err) => {
                        Some(format!("the provider could not answer: {}", describe(err)))
                    }
                    _ => Some("waiting for its verdict".to_owned()),
                };
                let entry = StepChecks {
                    step,
                    version,
                    action: text(&q["action"]).to_owned(),
                    rows,
                    other: Vec::new(),
                    demo_at: frames_at(&q["demo"]),
                    execution_at: frames_at(&q["execution"]),
                    calls: calls_of(&reply["Ok"]),
                    no_verdict,
                };
                match out.iter().position(|c| c.step == step && c.version == version) {
                    Some(i) => out[i] = entry,
                    None => out.push(entry),
                }
            }
            "verdict" if text(&event["stage"]) == "cross_validation" => {
                let Some(step) = event["step"].as_u64().map(|s| s as usize) else { continue };
                let v = event["version"].as_u64().unwrap_or(version);
                let Some(entry) = out.iter_mut().rev().find(|c| c.step == step && c.version == v)
                else {
                    continue;
                };
                let mismatches = strings(&event["mismatches"]);
                let table = event["table"].as_array();
                for row in &mut entry.rows {
                    row.mismatch = naming(&mismatches, &row.atom).cloned();
                    row.values = table.map(|t| values_of(t, row));
                }
                entry.other = mismatches
                    .iter()
                    .filter(|m| !entry.rows.iter().any(|r| r.mismatch.as_ref() == Some(m)))
                    .cloned()
                    .collect();
                entry.no_verdict = None;
            }
            "unusable_reply" => {
                if let Some(last) = out.last_mut().filter(|c| c.no_verdict.is_some()) {
                    last.no_verdict =
                        Some(format!("the reply could not be used: {}", text(&event["reason"])));
                }
            }
            _ => {}
        }
    }
    let last = out.iter().map(|c| c.version).max();
    out.retain(|c| Some(c.version) == last);
    out.sort_by_key(|c| c.step);
    out
}

fn describe(err: &Value) -> String {
    match err {
        Value::String(s) => s.clone(),
        Value::Object(map) => map
            .iter()
            .next()
            .map(|(kind, detail)| match detail.as_str() {
                Some(d) => format!("{kind}: {d}"),
                None => kind.clone(),
            })
            .unwrap_or_else(|| err.to_string()),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    fn asked(step: u64, pre: &[&str], eff: &[&str], reply: Value) -> Value {
        json!({"event": "asked", "question": {"stage": "evaluate_predicates", "step": step,
            "action": format!("(a{step})"), "preconditions": pre, "effects": eff,
            "demo": [{"of": "demo", "index": 5, "sample": 30}],
            "execution": [{"of": "execution", "sample": 6}]}, "reply": reply})
    }

    #[test]
    fn rows_take_the_mismatch_that_names_them() {
        let events = [
            json!({"event": "executed", "version": 0}),
            asked(
                1,
                &["(hand_empty)", "(not (at cap))"],
                &["(holding cap)"],
                json!({"Ok": {"text": "", "tool_calls": [{"name": "proximity", "arguments": {"a": "cap"}, "result": {"Ok": {"distance_m": 0.01}}}]}}),
            ),
            json!({"event": "verdict", "stage": "cross_validation", "version": 0, "step": 1,
                "mismatches": ["(holding cap) after: true in the execution, false in the demonstration", "something else"]}),
        ];
        let t = table(&events);
        assert_eq!(t.len(), 1);
        let s = &t[0];
        assert_eq!((s.step, s.action.as_str()), (1, "(a1)"));
        assert_eq!(s.rows.len(), 3);
        assert_eq!(s.rows[0].side, Side::Precondition);
        assert!(s.rows[0].mismatch.is_none() && s.rows[1].mismatch.is_none());
        assert!(s.rows[2].mismatch.as_deref().unwrap().starts_with("(holding cap) after"));
        assert_eq!(s.other, ["something else"]);
        assert_eq!((s.demo_at.as_str(), s.execution_at.as_str()), ("frame 5", "sample 6"));
        assert_eq!(s.calls[0].name, "proximity");
        assert_eq!(s.calls[0].result.as_deref(), Ok(r#"{"distance_m":0.01}"#));
        assert!(s.no_verdict.is_none());
    }

    #[test]
    fn rows_show_the_values_of_the_verdicts_table() {
        let events = [
            json!({"event": "executed", "version": 0}),
            asked(
                1,
                &["(hand_empty)", "(not (at cap))"],
                &["(holding cap)"],
                json!({"Ok": {"text": ""}}),
            ),
            json!({"event": "verdict", "stage": "cross_validation", "version": 0, "step": 1,
            "mismatches": [],
            "table": [
                {"atom": "(hand_empty)", "when": "before", "demo": true, "execution": true},
                {"atom": "(at cap)", "when": "before", "demo": false, "execution": null},
            ]}),
        ];
        let t = table(&events);
        let cells: Vec<String> = t[0].rows.iter().map(Row::agreement).collect();
        assert_eq!(cells, ["same on both: true", "demo true, execution not judged", "not judged"]);
    }

    #[test]
    fn a_negated_literal_is_named_by_its_atom() {
        let m = vec!["(at cap) before: true in the demonstration".to_owned()];
        assert_eq!(naming(&m, "(not (at cap))"), Some(&m[0]));
        assert_eq!(naming(&m, "(holding cap)"), None);
    }

    #[test]
    fn only_the_last_cross_validated_version_is_shown() {
        let ok = json!({"Ok": {"text": "{}"}});
        let events = [
            json!({"event": "executed", "version": 0}),
            asked(1, &["(p)"], &[], ok.clone()),
            asked(2, &["(q)"], &[], ok.clone()),
            json!({"event": "executed", "version": 1}),
            asked(2, &["(r)"], &[], ok.clone()),
            asked(1, &["(s)"], &[], json!({"Err": {"Timeout": "after 60 s"}})),
        ];
        let t = table(&events);
        assert_eq!(t.iter().map(|c| (c.step, c.version)).collect::<Vec<_>>(), [(1, 1), (2, 1)]);
        assert_eq!(
            t[0].no_verdict.as_deref(),
            Some("the provider could not answer: Timeout: after 60 s")
        );
        assert_eq!(t[1].no_verdict.as_deref(), Some("waiting for its verdict"));
    }

    #[test]
    fn garbage_events_give_no_rows_and_no_panic() {
        let events = [
            json!({"event": "asked", "question": {"stage": "evaluate_predicates"}}),
            json!({"event": "verdict", "stage": "cross_validation", "step": "x"}),
            json!({"event": "verdict", "stage": "cross_validation", "step": 9, "mismatches": [1]}),
            json!(null),
        ];
        assert!(table(&events).is_empty());
    }
}
