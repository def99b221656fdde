//! The share document (`POST /api/runs`): its schema version, and the checks a run passes
//! before it is stored.
//!
//! A share document is a JSON object `{"schema_version": "1.0", "engine_version": "...",
//! "inputs": {...} | null, "record": {...the run record..., "format": "pddl-art-run"},
//! "demo": <any JSON, optional: an uploaded demo's files>}`. The proxy reads only what it
//! checks (the version, the record's `format`, and that no secret of the proxy is inside);
//! the rest is stored as sent, byte for byte.

use std::fmt;

use serde_json::Value;

use crate::redactor::Redactor;

/// The major version of the share schema this proxy reads (any `1.x`).
pub const SCHEMA_MAJOR: u32 = 1;

/// The `format` a run record declares.
pub const RECORD_FORMAT: &str = "pddl-art-run";

/// A `schema_version`: `MAJOR.MINOR`, or `MAJOR` alone (minor 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SchemaVersion {
    /// Changes that older readers cannot read.
    pub major: u32,
    /// Additions that older readers of the same major version may ignore.
    pub minor: u32,
}

impl SchemaVersion {
    /// Reads `MAJOR.MINOR` or `MAJOR` (decimal digits only, no sign, space or third part).
    pub fn parse(text: &str) -> Option<SchemaVersion> {
        let number = |part: &str| {
            (!part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()))
                .then(|| part.parse::<u32>().ok())
                .flatten()
        };
        match text.split_once('.') {
            Some((major, minor)) => {
                Some(SchemaVersion { major: number(major)?, minor: number(minor)? })
            }
            None => Some(SchemaVersion { major: number(text)?, minor: 0 }),
        }
    }
}

impl fmt::Display for SchemaVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.major, self.minor)
    }
}

/// Why a share document is refused. No variant holds text taken from the document, so a
/// message can never echo a secret or other content back.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum DocumentError {
    /// The body is not JSON.
    #[error("the shared run is not JSON: {detail} at line {line}, column {column}")]
    NotJson {
        /// What serde_json found wrong (its message, without a position).
        detail: String,
        /// The 1-based line of the error.
        line: usize,
        /// The 1-based column of the error.
        column: usize,
    },
    /// The body is JSON, but not an object.
    #[error("the shared run must be a JSON object, not {0}")]
    NotAnObject(&'static str),
    /// `schema_version` is missing, not a string, or not `MAJOR.MINOR`.
    #[error(
        "the shared run needs a `schema_version` string such as \"1.0\" (MAJOR.MINOR); it has {0}"
    )]
    BadSchemaVersion(&'static str),
    /// `schema_version` names a major version this proxy does not read.
    #[error("share schema_version {0} is not supported by this proxy (it reads {SCHEMA_MAJOR}.x)")]
    UnsupportedSchemaVersion(SchemaVersion),
    /// `record` is missing, or is not an object with `"format": "pddl-art-run"`.
    #[error(
        "the shared run's `record` must be a pddl-art run record (an object with \"format\": \"{RECORD_FORMAT}\"); {0}"
    )]
    NotARunRecord(&'static str),
    /// The document holds one of the proxy's secrets (an API key or its bearer token).
    #[error("the run holds a secret of this proxy; it was not stored")]
    HoldsSecret,
}

/// Checks a share document's bytes: JSON, an object, no secret of the proxy anywhere (in
/// the raw text or in any decoded string, so `\u` escapes cannot hide one), a readable
/// `schema_version`, and a run record. Returns the version.
pub fn check(bytes: &[u8], redactor: &Redactor) -> Result<SchemaVersion, DocumentError> {
    let document: Value = serde_json::from_slice(bytes).map_err(|e| {
        let text = e.to_string();
        let position = format!(" at line {} column {}", e.line(), e.column());
        DocumentError::NotJson {
            detail: text.strip_suffix(&position).unwrap_or(&text).to_owned(),
            line: e.line(),
            column: e.column(),
        }
    })?;
    let Value::Object(fields) = &document else {
        return Err(DocumentError::NotAnObject(kind(&document)));
    };
    if redactor.finds_secret(bytes) || holds_secret(&document, redactor) {
        return Err(DocumentError::HoldsSecret);
    }
    let version = match fields.get("schema_version") {
        None => return Err(DocumentError::BadSchemaVersion("none")),
        Some(Value::String(text)) => SchemaVersion::parse(text)
            .ok_or(DocumentError::BadSchemaVersion("a string of another form"))?,
        Some(other) => return Err(DocumentError::BadSchemaVersion(kind(other))),
    };
    if version.major != SCHEMA_MAJOR {
        return Err(DocumentError::UnsupportedSchemaVersion(version));
    }
    match fields.get("record") {
        None => Err(DocumentError::NotARunRecord("there is none")),
        Some(Value::Object(record)) => match record.get("format") {
            Some(Value::String(format)) if format == RECORD_FORMAT => Ok(version),
            Some(Value::String(_)) => Err(DocumentError::NotARunRecord("its format is another")),
            Some(_) => Err(DocumentError::NotARunRecord("its format is not a string")),
            None => Err(DocumentError::NotARunRecord("it has no format")),
        },
        Some(other) => Err(DocumentError::NotARunRecord(match other {
            Value::Null => "it is null",
            Value::Array(_) => "it is an array",
            _ => "it is not an object",
        })),
    }
}

/// Whether any key or string of `value` holds a secret.
fn holds_secret(value: &Value, redactor: &Redactor) -> bool {
    match value {
        Value::String(text) => redactor.finds_secret(text.as_bytes()),
        Value::Array(items) => items.iter().any(|item| holds_secret(item, redactor)),
        Value::Object(fields) => fields.iter().any(|(key, item)| {
            redactor.finds_secret(key.as_bytes()) || holds_secret(item, redactor)
        }),
        Value::Null | Value::Bool(_) | Value::Number(_) => false,
    }
}

/// A JSON value's kind, for messages.
fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::secret::Secret;

    fn check_text(text: &str) -> Result<SchemaVersion, DocumentError> {
        let redactor = Redactor::new([Secret::new("sk-FAKE-key-0123456789")]);
        check(text.as_bytes(), &redactor)
    }

    #[test]
    fn schema_versions() {
        let version = |major, minor| Some(SchemaVersion { major, minor });
        assert_eq!(SchemaVersion::parse("1.0"), version(1, 0));
        assert_eq!(SchemaVersion::parse("1.12"), version(1, 12));
        assert_eq!(SchemaVersion::parse("2"), version(2, 0));
        assert_eq!(SchemaVersion::parse("0.9"), version(0, 9));
        for refused in [
            "",
            ".",
            "1.",
            ".1",
            "1.0.0",
            "v1",
            "1.x",
            " 1.0",
            "1.0 ",
            "+1.0",
            "-1",
            "1e0",
            "99999999999.0",
        ] {
            assert_eq!(SchemaVersion::parse(refused), None, "{refused:?}");
        }
        assert_eq!(SchemaVersion { major: 2, minor: 0 }.to_string(), "2.0");
    }

    #[test]
    fn accepts_a_run_of_any_1_x_version() {
        let run = r#"{"schema_version": "1.3", "engine_version": "0.1.0", "inputs": null,
            "record": {"format": "pddl-art-run", "events": []}, "demo": {"frames": ["a"]}}"#;
        assert_eq!(check_text(run), Ok(SchemaVersion { major: 1, minor: 3 }));
        let bare = r#"{"schema_version": "1", "record": {"format": "pddl-art-run"}}"#;
        assert_eq!(check_text(bare), Ok(SchemaVersion { major: 1, minor: 0 }));
    }

    #[test]
    fn messages_say_what_is_wrong() {
        let message = |text: &str| check_text(text).unwrap_err().to_string();
        assert_eq!(
            message("{\n  \"schema_version\": 1,,"),
            "the shared run is not JSON: key must be a string at line 2, column 23"
        );
        assert_eq!(message("[1, 2]"), "the shared run must be a JSON object, not an array");
        assert_eq!(
            message(r#"{"schema_version": "2.0", "record": {"format": "pddl-art-run"}}"#),
            "share schema_version 2.0 is not supported by this proxy (it reads 1.x)"
        );
        assert_eq!(
            message(r#"{"schema_version": 1.0, "record": {}}"#),
            "the shared run needs a `schema_version` string such as \"1.0\" (MAJOR.MINOR); it has a number"
        );
        assert_eq!(
            message(r#"{"record": {}}"#),
            "the shared run needs a `schema_version` string such as \"1.0\" (MAJOR.MINOR); it has none"
        );
        assert_eq!(
            message(r#"{"schema_version": "1.0", "record": {"events": []}}"#),
            "the shared run's `record` must be a pddl-art run record (an object with \"format\": \"pddl-art-run\"); it has no format"
        );
        for (record, why) in [
            (r#""record": {"format": "other"}"#, "its format is another"),
            (r#""record": {"format": 1}"#, "its format is not a string"),
            (r#""record": []"#, "it is an array"),
            (r#""record": null"#, "it is null"),
            (r#""inputs": {}"#, "there is none"),
        ] {
            let text = format!(r#"{{"schema_version": "1.0", {record}}}"#);
            assert!(message(&text).ends_with(why), "{text}: {}", message(&text));
        }
    }

    #[test]
    fn secrets_are_found_in_raw_text_keys_and_escaped_strings() {
        let run = |inside: &str| {
            format!(
                r#"{{"schema_version": "1.0", "record": {{"format": "pddl-art-run", {inside}}}}}"#
            )
        };
        for inside in [
            r#""note": "key sk-FAKE-key-0123456789 here""#,
            r#""sk-FAKE-key-0123456789": 1"#,
            r#""note": "\u0073k-FAKE-key-0123456789""#,
            r#""note": "sk-FAKE-key-\u0030123456789""#,
        ] {
            let text = run(inside);
            assert_eq!(check_text(&text), Err(DocumentError::HoldsSecret), "{text}");
        }
        // Found before anything else is checked, and never echoed.
        let message =
            check_text(r#"{"schema_version": "sk-FAKE-key-0123456789"}"#).unwrap_err().to_string();
        assert_eq!(message, "the run holds a secret of this proxy; it was not stored");
        assert!(check_text(&run(r#""note": "sk-FAKE-key""#)).is_ok());
    }
}
