//! Reading replies leniently: PDDL from fenced blocks (or bare `(define ...)` forms), and
//! JSON verdicts from fenced or bare objects. An unusable reply is an error that names what
//! was missing, which the next correction round is shown.

use serde::{Deserialize, Serialize};

/// A domain and problem extracted from a reply.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PddlPair {
    /// The domain text.
    pub domain: String,
    /// The problem text.
    pub problem: String,
}

/// Why a reply could not be used.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
pub enum ReplyError {
    /// No `(define (domain ...))` in the reply.
    #[error("the reply holds no PDDL domain (`(define (domain NAME) ...)`){hint}")]
    NoDomain {
        /// More about what was there.
        hint: String,
    },
    /// No `(define (problem ...))` in the reply.
    #[error("the reply holds no PDDL problem (`(define (problem NAME) ...)`){hint}")]
    NoProblem {
        /// More about what was there.
        hint: String,
    },
    /// No JSON object in the reply.
    #[error("the reply holds no JSON verdict (an object like {{\"mismatches\": [...]}})")]
    NoJson,
    /// The JSON verdict has the wrong shape.
    #[error("the JSON verdict is not usable: {0}")]
    BadJson(String),
}

/// The top-level `(define ...)` forms in `text`, with their kind (`domain`/`problem`). An
/// unclosed form ends where its code fence closes (or at the end of the text), so that a
/// missing `)` in one file does not swallow the next; the checker then points at it.
fn define_forms(text: &str) -> Vec<(String, String)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'(' {
            let rest = text[i + 1..].trim_start();
            if rest.len() >= 6 && rest[..6].eq_ignore_ascii_case("define") {
                let end = form_end(bytes, i);
                let form = &text[i..end];
                out.push((form_kind(form), form.trim_end().to_string()));
                i = end;
                continue;
            }
        }
        i += 1;
    }
    out
}

fn form_kind(form: &str) -> String {
    let lower = form.to_ascii_lowercase();
    let after = lower.trim_start_matches('(').trim_start();
    let after = after.strip_prefix("define").unwrap_or(after).trim_start();
    let after = after.trim_start_matches('(').trim_start();
    if after.starts_with("domain") {
        "domain".into()
    } else if after.starts_with("problem") {
        "problem".into()
    } else {
        "other".into()
    }
}

/// Where the form opened at `open` ends (exclusive): after its matching `)`, or, unclosed,
/// at the code fence that closes its block, or at the end of the text. `;` comments are
/// skipped.
pub(crate) fn form_end(bytes: &[u8], open: usize) -> usize {
    let mut depth = 0usize;
    let mut i = open;
    while i < bytes.len() {
        match bytes[i] {
            b';' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'(' => depth += 1,
            b')' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return i + 1;
                }
            }
            b'`' if bytes[i..].starts_with(b"```") => return i,
            _ => {}
        }
        i += 1;
    }
    bytes.len()
}

/// Extracts a domain and a problem; `previous` fills in a file the reply left out (a
/// correction may resend only the file it changed).
pub fn extract_pddl(text: &str, previous: Option<&PddlPair>) -> Result<PddlPair, ReplyError> {
    let forms = define_forms(text);
    let domain = forms.iter().rev().find(|(k, _)| k == "domain").map(|(_, f)| f.clone());
    let problem = forms.iter().rev().find(|(k, _)| k == "problem").map(|(_, f)| f.clone());
    let hint = || {
        if text.trim().is_empty() {
            ": the reply is empty".to_string()
        } else if forms.is_empty() {
            format!(": it starts with `{}`", text.trim().chars().take(60).collect::<String>())
        } else {
            String::new()
        }
    };
    let domain = match (domain, previous) {
        (Some(d), _) => d,
        (None, Some(p)) if problem.is_some() => p.domain.clone(),
        _ => return Err(ReplyError::NoDomain { hint: hint() }),
    };
    let problem = match (problem, previous) {
        (Some(p), _) => p,
        (None, Some(p)) => p.problem.clone(),
        _ => return Err(ReplyError::NoProblem { hint: hint() }),
    };
    Ok(PddlPair { domain, problem })
}

/// A cross-check's verdict: the mismatches found (none: the check passes).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdict {
    /// Each mismatch in words.
    pub mismatches: Vec<String>,
}

/// Extracts a JSON verdict `{"mismatches": [...]}` (strings or objects, shown as given);
/// `{"ok": true}` or `{"mismatches": []}` is a pass.
pub fn extract_verdict(text: &str) -> Result<Verdict, ReplyError> {
    let value = first_json_object(text).ok_or(ReplyError::NoJson)?;
    let Some(obj) = value.as_object() else { return Err(ReplyError::NoJson) };
    match obj.get("mismatches") {
        Some(serde_json::Value::Array(items)) => Ok(Verdict {
            mismatches: items
                .iter()
                .map(|m| match m {
                    serde_json::Value::String(s) => s.clone(),
                    other => other.to_string(),
                })
                .collect(),
        }),
        Some(other) => {
            Err(ReplyError::BadJson(format!("`mismatches` is {other}, expected a list")))
        }
        None if obj.get("ok").and_then(serde_json::Value::as_bool) == Some(true) => {
            Ok(Verdict::default())
        }
        None => Err(ReplyError::BadJson("no `mismatches` list".into())),
    }
}

/// The first JSON object in `text` (fenced or bare).
pub fn first_json_object(text: &str) -> Option<serde_json::Value> {
    let bytes = text.as_bytes();
    for (start, _) in text.match_indices('{') {
        let mut depth = 0usize;
        let mut in_string = false;
        let mut escaped = false;
        for (k, &b) in bytes.iter().enumerate().skip(start) {
            if in_string {
                match (escaped, b) {
                    (true, _) => escaped = false,
                    (false, b'\\') => escaped = true,
                    (false, b'"') => in_string = false,
                    _ => {}
                }
                continue;
            }
            match b {
                b'"' => in_string = true,
                b'{' => depth += 1,
                b'}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        if let Ok(v) = serde_json::from_str(&text[start..=k]) {
                            return Some(v);
                        }
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    None
}

/// The steps in a direct-plan reply: every `(name arg ...)` whose name is an action,
/// lowercased.
pub fn parse_direct_plan(text: &str, actions: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let after = &rest[open + 1..];
        let Some(close) = after.find(')') else { break };
        // From this `(` to the first `)`: a step, or a `(` opening a list inside.
        match pddl::GroundAtom::parse_lowercase(&rest[open..open + close + 2]) {
            Err(pddl::GroundAtomError::Nested) => rest = after,
            parsed => {
                if let Ok(step) = parsed
                    && actions.iter().any(|a| a.eq_ignore_ascii_case(&step.name))
                {
                    out.push(step.to_string());
                }
                rest = &after[close + 1..];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const D: &str = "(define (domain d) (:predicates (p)))";
    const P: &str = "(define (problem x) (:domain d) (:init) (:goal (p)))";

    #[test]
    fn fenced_and_bare_pddl_are_found() {
        let text = format!("Here you go:\n```pddl\n{D}\n```\nand\n```lisp\n{P}\n```\n");
        let pair = extract_pddl(&text, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((pair.domain.as_str(), pair.problem.as_str()), (D, P));
        let pair = extract_pddl(&format!("{D} {P}"), None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(pair.problem, P);
    }

    #[test]
    fn a_correction_may_resend_one_file() {
        let prev = PddlPair { domain: D.into(), problem: P.into() };
        let p2 = "(define (problem x) (:domain d) (:init (p)) (:goal (p)))";
        let pair = extract_pddl(p2, Some(&prev)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((pair.domain.as_str(), pair.problem.as_str()), (D, p2));
    }

    #[test]
    fn garbage_is_an_error_that_says_what_is_missing() {
        let e = extract_pddl("I cannot help with that.", None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the reply holds no PDDL domain (`(define (domain NAME) ...)`): it starts with `I cannot help with that.`"
        );
        let e = extract_pddl("", None).unwrap_err();
        assert!(e.to_string().ends_with(": the reply is empty"));
        // A truncated reply: the unclosed form is kept for the checker to locate.
        let pair = extract_pddl(&format!("{D}\n(define (problem x) (:domain d) (:init"), None)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(pair.problem.ends_with("(:init"));
        // A missing `)` in the domain does not swallow the problem's block.
        let slip = D.trim_end_matches(')');
        let text = format!("```pddl\n{slip}\n```\n```pddl\n{P}\n```\n");
        let pair = extract_pddl(&text, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((pair.domain.as_str(), pair.problem.as_str()), (slip, P));
    }

    #[test]
    fn verdicts_are_read_from_json_anywhere() {
        let v = extract_verdict("Looking at the frame...\n```json\n{\"mismatches\": [\"(open fridge) is false: the door is closed\"]}\n```").unwrap_or_default();
        assert_eq!(v.mismatches, ["(open fridge) is false: the door is closed"]);
        assert_eq!(extract_verdict("{\"ok\": true}"), Ok(Verdict::default()));
        assert_eq!(extract_verdict("no json"), Err(ReplyError::NoJson));
        assert!(matches!(extract_verdict("{\"mismatches\": 3}"), Err(ReplyError::BadJson(_))));
        let v = extract_verdict(
            "{\"note\": \"a } in a string\", \"mismatches\": [{\"atom\": \"(at a)\"}]}",
        )
        .unwrap_or_default();
        assert_eq!(v.mismatches, ["{\"atom\":\"(at a)\"}"]);
    }
}
