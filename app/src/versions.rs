//! The PDDL versions of a run as the PDDL view shows them: each version's files, what it
//! corrects, its diff to the previous one, its plan (from the planner's verdict on it) and
//! its diagnostics (from the syntax check of it), read from the run record's events. Plain
//! data, tested natively.

use std::collections::BTreeSet;

use serde_json::Value;

/// A diagnostic placed in a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Placed {
    /// `error` or `warning`.
    pub severity: String,
    /// The message.
    pub message: String,
    /// 1-based line and column.
    pub line: u32,
    /// 1-based column.
    pub col: u32,
}

/// A removed line: its 1-based number in the previous version and its text.
pub type RemovedLine = (u32, String);

/// One version of the files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PddlVersion {
    /// Its number (0: the first draft).
    pub number: u64,
    /// The check whose failure it corrects (`None`: the first draft).
    pub corrects: Option<String>,
    /// domain.pddl.
    pub domain: String,
    /// problem.pddl.
    pub problem: String,
    /// Lines added in this version (1-based), per file: `(domain, problem)`.
    pub added: (BTreeSet<u32>, BTreeSet<u32>),
    /// Lines removed from the previous version, with their text, per file.
    pub removed: (Vec<RemovedLine>, Vec<RemovedLine>),
    /// The plan found on it, if the planner ran on it.
    pub plan: Option<Vec<String>>,
    /// Why no plan was found on it, if the planner ran and found none.
    pub no_plan: Option<String>,
    /// Diagnostics of its syntax check: `(domain, problem)`.
    pub diagnostics: (Vec<Placed>, Vec<Placed>),
}

fn text(v: &Value) -> &str {
    v.as_str().unwrap_or_default()
}

fn placed(d: &Value) -> Placed {
    let start = &d["location"]["start"];
    Placed {
        severity: text(&d["severity"]).to_owned(),
        message: text(&d["message"]).to_owned(),
        line: start["line"].as_u64().unwrap_or(0) as u32,
        col: start["col"].as_u64().unwrap_or(0) as u32,
    }
}

/// Every version in a record's (or a live run's) events, in order.
pub fn versions(events: &[Value]) -> Vec<PddlVersion> {
    let mut out: Vec<PddlVersion> = Vec::new();
    let find = |out: &mut Vec<PddlVersion>, n: u64| out.iter().position(|v| v.number == n);
    for event in events {
        match text(&event["event"]) {
            "version" => {
                let v = &event["version"];
                let mut version = PddlVersion {
                    number: v["number"].as_u64().unwrap_or(out.len() as u64),
                    corrects: v["corrects"].as_str().map(str::to_owned),
                    domain: text(&v["files"]["domain"]).to_owned(),
                    problem: text(&v["files"]["problem"]).to_owned(),
                    ..PddlVersion::default()
                };
                for d in v["diff"].as_array().into_iter().flatten() {
                    let line = d["line"].as_u64().unwrap_or(0) as u32;
                    let domain = text(&d["file"]) == "domain";
                    match (text(&d["op"]), domain) {
                        ("+", true) => drop(version.added.0.insert(line)),
                        ("+", false) => drop(version.added.1.insert(line)),
                        ("-", true) => version.removed.0.push((line, text(&d["text"]).into())),
                        ("-", false) => version.removed.1.push((line, text(&d["text"]).into())),
                        _ => {}
                    }
                }
                match find(&mut out, version.number) {
                    Some(i) => out[i] = version,
                    None => out.push(version),
                }
            }
            "planner" => {
                let n = event["version"].as_u64().unwrap_or(0);
                let Some(i) = find(&mut out, n) else { continue };
                let report = &event["report"];
                if report["ok"].as_bool().unwrap_or(false) {
                    let plan = report["plan"].as_array().into_iter().flatten();
                    out[i].plan = Some(plan.map(|s| text(s).to_owned()).collect());
                    out[i].no_plan = None;
                } else {
                    let status = text(&report["report"]["status"]);
                    let reason = text(&report["report"]["reason"]);
                    out[i].no_plan =
                        Some(format!("{status}: {reason}").trim_matches([':', ' ']).to_owned());
                }
            }
            "syntax" => {
                let n = event["version"].as_u64().unwrap_or(0);
                let Some(i) = find(&mut out, n) else { continue };
                let mut domain = Vec::new();
                let mut problem = Vec::new();
                for d in event["report"]["diagnostics"].as_array().into_iter().flatten() {
                    match text(&d["location"]["file"]) {
                        "problem" => problem.push(placed(d)),
                        _ => domain.push(placed(d)),
                    }
                }
                out[i].diagnostics = (domain, problem);
            }
            _ => {}
        }
    }
    out
}

/// A line of a plan diff.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlanLine {
    /// In both plans.
    Same(String),
    /// Only in the newer plan.
    Added(String),
    /// Only in the older plan.
    Removed(String),
}

/// The steps of `old` and `new` as one list (a longest-common-subsequence diff).
pub fn plan_diff(old: &[String], new: &[String]) -> Vec<PlanLine> {
    let (n, m) = (old.len(), new.len());
    // Plans are short (tens of steps): the quadratic table is small.
    let mut lcs = vec![vec![0u32; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if old[i] == new[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::with_capacity(n.max(m));
    while i < n || j < m {
        if i < n && j < m && old[i] == new[j] {
            out.push(PlanLine::Same(new[j].clone()));
            i += 1;
            j += 1;
        } else if i < n && (j == m || lcs[i + 1][j] >= lcs[i][j + 1]) {
            out.push(PlanLine::Removed(old[i].clone()));
            i += 1;
        } else {
            out.push(PlanLine::Added(new[j].clone()));
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    #[test]
    fn versions_gather_their_files_diffs_plans_and_diagnostics() {
        let events = [
            json!({"event": "version", "version": {"number": 0, "corrects": null, "files": {"domain": "(define (domain d))", "problem": "p0"}, "diff": []}}),
            json!({"event": "syntax", "version": 0, "report": {"diagnostics": [
                {"severity": "error", "message": "undeclared predicate", "location": {"file": "domain", "start": {"line": 3, "col": 8}}},
                {"severity": "warning", "message": "unused", "location": {"file": "problem", "start": {"line": 1, "col": 1}}}
            ]}}),
            json!({"event": "planner", "version": 0, "report": {"ok": false, "plan": [], "report": {"status": "unsolvable", "reason": "goal unreachable"}}}),
            json!({"event": "version", "version": {"number": 1, "corrects": "feasibility", "files": {"domain": "(define (domain d))", "problem": "p1"}, "diff": [
                {"file": "problem", "op": "-", "line": 1, "text": "p0"}, {"file": "problem", "op": "+", "line": 1, "text": "p1"}
            ]}}),
            json!({"event": "planner", "version": 1, "report": {"ok": true, "plan": ["(a)", "(b x)"]}}),
            json!({"event": "planner", "version": 7, "report": {"ok": true}}),
            json!("garbage"),
        ];
        let v = versions(&events);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].diagnostics.0[0].line, 3);
        assert_eq!(v[0].diagnostics.1[0].severity, "warning");
        assert_eq!(v[0].no_plan.as_deref(), Some("unsolvable: goal unreachable"));
        assert_eq!(v[1].corrects.as_deref(), Some("feasibility"));
        assert_eq!(v[1].problem, "p1");
        assert!(v[1].added.1.contains(&1) && v[1].added.0.is_empty());
        assert_eq!(v[1].removed.1, [(1, "p0".to_owned())]);
        assert_eq!(v[1].plan.as_deref(), Some(&["(a)".to_owned(), "(b x)".to_owned()][..]));
    }

    #[test]
    fn a_plan_diff_keeps_the_common_steps_in_order() {
        let s = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        let d = plan_diff(&s(&["(a)", "(b)", "(c)"]), &s(&["(a)", "(x)", "(c)", "(d)"]));
        assert_eq!(
            d,
            [
                PlanLine::Same("(a)".into()),
                PlanLine::Removed("(b)".into()),
                PlanLine::Added("(x)".into()),
                PlanLine::Same("(c)".into()),
                PlanLine::Added("(d)".into()),
            ]
        );
        assert!(plan_diff(&[], &[]).is_empty());
    }
}
