//! PredicateEvalVLM's answer as a table: one row per atom, its value on the demonstration
//! and on the execution (before the step for a precondition, after it for an effect). The
//! mismatches are computed here, from the rows, not taken from the model's words; and the
//! rows of the steps answered so far are what the temporal tool reports ([`Observations`]).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use pddl::Literal;

use crate::reply::{ReplyError, first_json_object};

/// When an atom is evaluated: before the step (a precondition) or after it (an effect).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum When {
    /// On the frames before the step.
    Before,
    /// On the frames after the step.
    After,
}

impl When {
    /// The word replies and feedback use.
    pub fn word(self) -> &'static str {
        match self {
            When::Before => "before",
            When::After => "after",
        }
    }
}

/// One atom's evaluation.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AtomRow {
    /// The atom, `(name arg ...)`, lowercase and without polarity (a row given for
    /// `(not atom)` is stored for `atom`, its values negated).
    pub atom: String,
    /// Before or after the step.
    pub when: When,
    /// Its value in the demonstration (`None`: not judged).
    pub demo: Option<bool>,
    /// Its value in the execution (`None`: not judged).
    pub execution: Option<bool>,
    /// The reason given, if any.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub reason: String,
}

impl AtomRow {
    /// The mismatch in words, when both values are judged and differ.
    pub fn mismatch(&self) -> Option<String> {
        match (self.demo, self.execution) {
            (Some(d), Some(e)) if d != e => {
                let mut text = format!(
                    "{} {}: {e} in the execution, {d} in the demonstration",
                    self.atom,
                    self.when.word()
                );
                if !self.reason.is_empty() {
                    text.push_str(": ");
                    text.push_str(&self.reason);
                }
                Some(text)
            }
            _ => None,
        }
    }
}

/// The mismatches of `rows`, in row order.
pub fn mismatches(rows: &[AtomRow]) -> Vec<String> {
    rows.iter().filter_map(AtomRow::mismatch).collect()
}

/// `text` as a lowercase atom and its polarity (`(not (p a))` is `((p a), false)`); text
/// that is no literal is kept, whitespace collapsed, as a positive atom.
fn literal(text: &str) -> (String, bool) {
    match Literal::parse(text) {
        Ok(l) => (l.atom.to_string().to_ascii_lowercase(), l.positive),
        Err(_) => {
            (text.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase(), true)
        }
    }
}

fn truth(v: Option<&Value>, field: &str, row: usize) -> Result<Option<bool>, ReplyError> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Bool(b)) => Ok(Some(*b)),
        Some(Value::String(s)) if s.eq_ignore_ascii_case("true") => Ok(Some(true)),
        Some(Value::String(s)) if s.eq_ignore_ascii_case("false") => Ok(Some(false)),
        Some(other) => Err(ReplyError::BadJson(format!(
            "`atoms[{row}].{field}` is {other}, expected true, false or null"
        ))),
    }
}

/// Reads a table reply: `{"atoms": [{"atom": "(holding cup)", "when": "after", "demo":
/// true, "execution": false, "reason": "..."}, ...]}` (fenced or bare; `when` is `before`
/// or `after`; a value of `null` is not judged). Rows are stored by their positive atom.
pub fn extract_table(text: &str) -> Result<Vec<AtomRow>, ReplyError> {
    let value = first_json_object(text).ok_or(ReplyError::NoJson)?;
    let items = match value.get("atoms") {
        Some(Value::Array(items)) => items,
        Some(other) => {
            return Err(ReplyError::BadJson(format!("`atoms` is {other}, expected a list")));
        }
        None => {
            return Err(ReplyError::BadJson(
                "no `atoms` list (one row per atom: {\"atom\", \"when\", \"demo\", \"execution\"})"
                    .into(),
            ));
        }
    };
    let mut rows = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let Some(obj) = item.as_object() else {
            return Err(ReplyError::BadJson(format!("`atoms[{k}]` is {item}, expected an object")));
        };
        let Some(atom) = obj.get("atom").and_then(Value::as_str) else {
            return Err(ReplyError::BadJson(format!("`atoms[{k}]` has no `atom` string")));
        };
        let when = match obj.get("when").and_then(Value::as_str).map(str::to_ascii_lowercase) {
            Some(w) if w == "before" => When::Before,
            Some(w) if w == "after" => When::After,
            _ => {
                return Err(ReplyError::BadJson(format!(
                    "`atoms[{k}].when` must be \"before\" or \"after\""
                )));
            }
        };
        let (atom, positive) = literal(atom);
        let flip = |v: Option<bool>| v.map(|b| b == positive);
        rows.push(AtomRow {
            atom,
            when,
            demo: flip(truth(obj.get("demo"), "demo", k)?),
            execution: flip(truth(obj.get("execution"), "execution", k)?),
            reason: obj
                .get("reason")
                .and_then(Value::as_str)
                .unwrap_or_default()
                .trim()
                .to_string(),
        });
    }
    Ok(rows)
}

/// The table for a question that asked about `preconditions` (before) and `effects`
/// (after): `rows` in the asked order, each asked literal that the reply left out added as
/// not judged, and rows about atoms not asked after them.
pub fn complete(rows: Vec<AtomRow>, preconditions: &[String], effects: &[String]) -> Vec<AtomRow> {
    let mut rest = rows;
    let mut out = Vec::with_capacity(preconditions.len() + effects.len());
    for (asked, when) in preconditions
        .iter()
        .map(|p| (p, When::Before))
        .chain(effects.iter().map(|e| (e, When::After)))
    {
        let (atom, _) = literal(asked);
        if out.iter().any(|r: &AtomRow| r.atom == atom && r.when == when) {
            continue;
        }
        match rest.iter().position(|r| r.atom == atom && r.when == when) {
            Some(i) => out.push(rest.remove(i)),
            None => out.push(AtomRow {
                atom,
                when,
                demo: None,
                execution: None,
                reason: "not in the reply".into(),
            }),
        }
    }
    out.extend(rest);
    out
}

/// The question's atoms as a table a provider fills in: every row not judged.
pub fn blank(preconditions: &[String], effects: &[String]) -> Vec<AtomRow> {
    complete(Vec::new(), preconditions, effects)
        .into_iter()
        .map(|r| AtomRow { reason: String::new(), ..r })
        .collect()
}

/// A table as a reply (what [`extract_table`] reads).
pub fn table_reply(rows: &[AtomRow]) -> String {
    let atoms: Vec<Value> = rows
        .iter()
        .map(|r| {
            let mut v = serde_json::json!({
                "atom": r.atom, "when": r.when.word(), "demo": r.demo, "execution": r.execution,
            });
            if !r.reason.is_empty() {
                v["reason"] = Value::String(r.reason.clone());
            }
            v
        })
        .collect();
    serde_json::json!({ "atoms": atoms }).to_string()
}

/// The rows of the steps evaluated so far in one cross-validation pass, by plan step: what
/// the temporal tool reports.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Observations {
    rows: Vec<(usize, AtomRow)>,
}

/// The latest observed value of an atom on one side (demonstration or execution).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Seen {
    /// The value.
    pub value: bool,
    /// The plan step whose table it is in, from 1.
    pub step: usize,
    /// Before or after that step.
    pub when: When,
}

impl Observations {
    /// Adds step `step`'s table.
    pub fn add(&mut self, step: usize, rows: &[AtomRow]) {
        self.rows.extend(rows.iter().map(|r| (step, r.clone())));
    }

    /// Whether nothing was observed.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The latest value of `atom` observed in the state after plan step `step` or earlier
    /// (0: the initial state; a precondition of step s is an observation of the state after
    /// step s - 1), on the demonstration and on the execution.
    pub fn latest(&self, atom: &str, step: usize) -> (Option<Seen>, Option<Seen>) {
        let (atom, positive) = literal(atom);
        let state_of = |s: usize, w: When| match w {
            When::Before => s.saturating_sub(1),
            When::After => s,
        };
        let mut seen = self
            .rows
            .iter()
            .filter(|(s, r)| r.atom == atom && state_of(*s, r.when) <= step)
            .collect::<Vec<_>>();
        // The latest state first; for one state, the later step's row.
        seen.sort_by_key(|(s, r)| std::cmp::Reverse((state_of(*s, r.when), *s)));
        let pick = |value: fn(&AtomRow) -> Option<bool>| {
            seen.iter().find_map(|(s, r)| {
                value(r).map(|v| Seen { value: v == positive, step: *s, when: r.when })
            })
        };
        (pick(|r| r.demo), pick(|r| r.execution))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(atom: &str, when: When, demo: Option<bool>, execution: Option<bool>) -> AtomRow {
        AtomRow { atom: atom.into(), when, demo, execution, reason: String::new() }
    }

    #[test]
    fn mismatches_are_computed_from_the_values() {
        let text = "Checked.\n```json\n{\"atoms\": [\
            {\"atom\": \"(holding cup)\", \"when\": \"after\", \"demo\": true, \"execution\": false, \"reason\": \"the gripper let go\"},\
            {\"atom\": \"(Hand_Empty)\", \"when\": \"before\", \"demo\": true, \"execution\": true},\
            {\"atom\": \"(not (at cup))\", \"when\": \"after\", \"demo\": \"true\", \"execution\": null}]}\n```";
        let rows = extract_table(text).expect("a table");
        assert_eq!(rows[1], row("(hand_empty)", When::Before, Some(true), Some(true)));
        // `(not (at cup))` true in the demo: `(at cup)` false there.
        assert_eq!(rows[2], row("(at cup)", When::After, Some(false), None));
        assert_eq!(
            mismatches(&rows),
            [
                "(holding cup) after: false in the execution, true in the demonstration: the gripper let go"
            ]
        );
    }

    #[test]
    fn a_bad_table_says_where() {
        let bad = |t: &str| match extract_table(t) {
            Err(ReplyError::BadJson(why)) => why,
            other => panic!("{other:?}"),
        };
        assert!(bad("{\"mismatches\": []}").contains("no `atoms` list"));
        assert!(bad("{\"atoms\": 3}").contains("expected a list"));
        assert!(bad("{\"atoms\": [{\"when\": \"after\"}]}").contains("`atoms[0]` has no `atom`"));
        assert!(
            bad("{\"atoms\": [{\"atom\": \"(p)\", \"when\": \"later\"}]}")
                .contains("`atoms[0].when`")
        );
        assert!(
            bad("{\"atoms\": [{\"atom\": \"(p)\", \"when\": \"after\", \"demo\": 2}]}")
                .contains("`atoms[0].demo` is 2")
        );
        assert_eq!(extract_table("nothing"), Err(ReplyError::NoJson));
    }

    #[test]
    fn rows_left_out_are_not_judged_and_the_table_reads_back() {
        let asked_pre = ["(hand_empty)".to_string(), "(not (at cup))".to_string()];
        let asked_eff = ["(holding cup)".to_string()];
        let got = vec![
            row("(holding cup)", When::After, Some(true), Some(true)),
            row("(extra)", When::After, Some(true), Some(false)),
        ];
        let t = complete(got, &asked_pre, &asked_eff);
        let atoms: Vec<(&str, When)> = t.iter().map(|r| (r.atom.as_str(), r.when)).collect();
        assert_eq!(
            atoms,
            [
                ("(hand_empty)", When::Before),
                ("(at cup)", When::Before),
                ("(holding cup)", When::After),
                ("(extra)", When::After)
            ]
        );
        assert_eq!((t[0].demo, t[0].execution), (None, None));
        assert_eq!(extract_table(&table_reply(&t)).map(|r| r.len()), Ok(4));
        assert_eq!(
            mismatches(&t),
            ["(extra) after: false in the execution, true in the demonstration"]
        );
        assert!(
            blank(&asked_pre, &asked_eff).iter().all(|r| r.demo.is_none() && r.reason.is_empty())
        );
    }

    #[test]
    fn the_latest_observation_at_or_before_a_step_is_reported() {
        let mut o = Observations::default();
        o.add(2, &[row("(inspected d)", When::After, Some(true), Some(false))]);
        o.add(4, &[row("(inspected d)", When::Before, Some(true), None)]);
        o.add(5, &[row("(inspected d)", When::After, None, Some(true))]);
        // After step 1: nothing observed yet.
        assert_eq!(o.latest("(inspected d)", 1), (None, None));
        let (d, e) = o.latest("(INSPECTED  d)", 3);
        assert_eq!(d, Some(Seen { value: true, step: 4, when: When::Before }));
        assert_eq!(e, Some(Seen { value: false, step: 2, when: When::After }));
        let (d, e) = o.latest("(not (inspected d))", 5);
        assert_eq!(d, Some(Seen { value: false, step: 4, when: When::Before }));
        assert_eq!(e, Some(Seen { value: false, step: 5, when: When::After }));
    }
}
