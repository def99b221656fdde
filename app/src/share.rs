//! Sharing a run: the share document the proxy stores (`POST /api/runs`, read back from
//! `GET /api/runs/ID` when `/r/ID` opens), the inputs link that reproduces an offline run
//! (`?task=...&seed=...`), and the fragment that keeps what is shown (`#t=...&stage=...&v=...`).
//! The text forms are plain data, tested natively; [`browser`] does the HTTP.

use serde_json::{Value, json};

/// The share document's schema version this page writes; it reads every `1.x`.
pub const SCHEMA_VERSION: &str = "1.0";
/// The run record format the page reads (`pipeline`'s `FORMAT`, `VERSION`).
const RECORD_FORMAT: &str = "pddl-art-run";
const RECORD_VERSION: u64 = 1;

/// The inputs of a run on a built-in task: what an inputs link carries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Inputs {
    /// The task's id.
    pub task: String,
    /// The seed (style and simulated mistakes).
    pub seed: u64,
    /// The demonstration's style.
    pub style: String,
    /// The provider spec.
    pub provider: String,
    /// The method name.
    pub method: String,
    /// The engine version that ran it.
    pub engine: String,
}

/// Providers whose runs replay exactly from their inputs.
pub const OFFLINE_PROVIDERS: [&str; 3] = ["builtin", "oracle", "builtin-mistakes"];

fn encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' => {
                out.push(b as char)
            }
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

fn decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = text.get(i + 1..i + 3)?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// `a=1&b=2` (a leading `?` or `#` ignored) as pairs, decoded; undecodable pairs dropped.
pub fn pairs(text: &str) -> Vec<(String, String)> {
    text.trim_start_matches(['?', '#'])
        .split('&')
        .filter(|p| !p.is_empty())
        .filter_map(|p| {
            let (k, v) = p.split_once('=').unwrap_or((p, ""));
            Some((decode(k)?, decode(v)?))
        })
        .collect()
}

impl Inputs {
    /// The query of an inputs link (`?task=check-oil&seed=0&...`).
    pub fn to_query(&self) -> String {
        format!(
            "?task={}&seed={}&style={}&provider={}&method={}&engine={}",
            encode(&self.task),
            self.seed,
            encode(&self.style),
            encode(&self.provider),
            encode(&self.method),
            encode(&self.engine)
        )
    }

    /// The inputs of a link's query: `Ok(None)` when it names no task, an error naming the
    /// field when one is unusable.
    pub fn from_query(query: &str) -> Result<Option<Inputs>, String> {
        let pairs = pairs(query);
        let get = |k: &str| pairs.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
        let Some(task) = get("task") else { return Ok(None) };
        let seed = match get("seed") {
            None => 0,
            Some(s) => s
                .parse()
                .map_err(|_| format!("the link's seed `{s}` is not a whole number from 0"))?,
        };
        Ok(Some(Inputs {
            task,
            seed,
            style: get("style").unwrap_or_else(|| "human".into()),
            provider: get("provider").unwrap_or_else(|| "builtin".into()),
            method: get("method").unwrap_or_else(|| "pddl-art".into()),
            engine: get("engine").unwrap_or_default(),
        }))
    }

    fn to_json(&self) -> Value {
        json!({
            "task": self.task, "seed": self.seed, "style": self.style,
            "provider": self.provider, "method": self.method, "engine": self.engine,
        })
    }

    fn from_json(v: &Value) -> Option<Inputs> {
        let s = |k: &str| v[k].as_str().map(str::to_owned);
        Some(Inputs {
            task: s("task")?,
            seed: v["seed"].as_u64()?,
            style: s("style")?,
            provider: s("provider")?,
            method: s("method")?,
            engine: s("engine").unwrap_or_default(),
        })
    }
}

/// What the fragment of a shared run keeps: the time, the stage and the version shown.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fragment {
    /// The timeline's time in seconds.
    pub t: Option<f64>,
    /// The timeline's lane, when it is the execution (`lane=execution`; the demonstration
    /// otherwise).
    pub execution: bool,
    /// The stage opened.
    pub stage: Option<String>,
    /// The PDDL version shown.
    pub v: Option<u64>,
}

impl Fragment {
    /// Reads `#t=...&stage=...&v=...` (unknown or unreadable parts are ignored).
    pub fn parse(fragment: &str) -> Fragment {
        let mut out = Fragment::default();
        for (k, v) in pairs(fragment) {
            match k.as_str() {
                "t" => out.t = v.parse().ok().filter(|t: &f64| t.is_finite() && *t >= 0.0),
                "lane" => out.execution = v == "execution",
                "stage" if !v.is_empty() => out.stage = Some(v),
                "v" => out.v = v.parse().ok(),
                _ => {}
            }
        }
        out
    }

    /// The fragment's text (`""` when it keeps nothing).
    pub fn to_text(&self) -> String {
        let mut parts = Vec::new();
        if let Some(t) = self.t {
            parts.push(format!("t={t:.2}"));
            if self.execution {
                parts.push("lane=execution".to_owned());
            }
        }
        if let Some(stage) = &self.stage {
            parts.push(format!("stage={}", encode(stage)));
        }
        if let Some(v) = self.v {
            parts.push(format!("v={v}"));
        }
        if parts.is_empty() { String::new() } else { format!("#{}", parts.join("&")) }
    }
}

/// A run opened from a share, a link or a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Shared {
    /// The run record.
    pub record: Value,
    /// The inputs, when the run was on a built-in task.
    pub inputs: Option<Inputs>,
    /// The engine version that made it, if known.
    pub engine_version: Option<String>,
    /// An uploaded demo's files, if the share kept them (`RunSource` JSON).
    pub demo: Option<Value>,
}

/// The id of a shared run's path (`/r/ID`, 32 hex characters).
pub fn run_id(path: &str) -> Option<&str> {
    let id = path.strip_prefix("/r/")?.trim_end_matches('/');
    (id.len() == 32 && id.bytes().all(|b| b.is_ascii_hexdigit())).then_some(id)
}

/// The share document of a finished run.
pub fn document(
    record: &Value,
    inputs: Option<&Inputs>,
    engine_version: &str,
    demo: Option<Value>,
) -> Value {
    json!({
        "schema_version": SCHEMA_VERSION,
        "engine_version": engine_version,
        "inputs": inputs.map(Inputs::to_json),
        "record": record,
        "demo": demo,
    })
}

fn check_record(record: &Value) -> Result<(), String> {
    match record["format"].as_str() {
        Some(RECORD_FORMAT) => {}
        Some(other) => return Err(format!("this is a `{other}` file, not a pddl-art run record")),
        None => return Err("this is not a pddl-art run record (it has no `format`)".into()),
    }
    match record["version"].as_u64() {
        Some(v) if v <= RECORD_VERSION => Ok(()),
        Some(v) => Err(format!(
            "the run record is version {v}; this page reads up to version {RECORD_VERSION} (a newer pddl-art wrote it)"
        )),
        None => Err("the run record has no `version`".into()),
    }
}

/// Reads a share document, or a bare run record (`run.json` as `pddl-art run` writes it).
pub fn read(text: &str) -> Result<Shared, String> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| format!("not JSON (line {}, column {}): {e}", e.line(), e.column()))?;
    if !value.is_object() {
        return Err("not a run record or a shared run (the JSON is not an object)".into());
    }
    if value.get("format").is_some() {
        check_record(&value)?;
        return Ok(Shared { record: value, inputs: None, engine_version: None, demo: None });
    }
    let Some(schema) = value["schema_version"].as_str() else {
        return Err("not a run record or a shared run (no `format`, no `schema_version`)".into());
    };
    let major = schema.split('.').next().and_then(|m| m.parse::<u64>().ok());
    if major != Some(1) {
        return Err(format!(
            "this shared run has schema_version {schema}; this page reads 1.x (open it with the pddl-art version that made it)"
        ));
    }
    let record = value["record"].clone();
    check_record(&record)?;
    Ok(Shared {
        record,
        inputs: Inputs::from_json(&value["inputs"]),
        engine_version: value["engine_version"].as_str().map(str::to_owned),
        demo: value.get("demo").filter(|d| !d.is_null()).cloned(),
    })
}

/// The proxy's share routes, from the page.
pub mod browser {
    use wasm_bindgen::JsCast;
    use wasm_bindgen_futures::JsFuture;
    use web_sys::{Request, RequestInit, Response};

    use crate::link::describe;

    async fn fetch(request: &Request) -> Result<(u16, String), String> {
        let window = web_sys::window().ok_or("no window")?;
        let response = JsFuture::from(window.fetch_with_request(request))
            .await
            .map_err(|e| format!("the proxy cannot be reached: {}", describe(&e)))?;
        let response: Response = response.unchecked_into();
        let body = response.text().map_err(|e| describe(&e))?;
        let body = JsFuture::from(body).await.map_err(|e| describe(&e))?;
        Ok((response.status(), body.as_string().unwrap_or_default()))
    }

    /// The message of the proxy's JSON error (`{"error": {"message": ...}}`), or the body.
    fn message_of(status: u16, body: &str) -> String {
        let parsed: Option<serde_json::Value> = serde_json::from_str(body).ok();
        let message = parsed
            .as_ref()
            .and_then(|v| v["error"]["message"].as_str().or_else(|| v["error"].as_str()))
            .map(str::to_owned)
            .unwrap_or_else(|| body.chars().take(300).collect());
        format!("the proxy answered {status}: {message}")
    }

    /// Stores `document` (JSON text); the shared run's path (`/r/ID`).
    pub async fn store(document: &str) -> Result<String, String> {
        let init = RequestInit::new();
        init.set_method("POST");
        init.set_body(&document.into());
        let request =
            Request::new_with_str_and_init("/api/runs", &init).map_err(|e| describe(&e))?;
        request.headers().set("content-type", "application/json").map_err(|e| describe(&e))?;
        let (status, body) = fetch(&request).await?;
        if status != 201 {
            return Err(message_of(status, &body));
        }
        let reply: serde_json::Value = serde_json::from_str(&body)
            .map_err(|e| format!("the proxy's answer is not JSON: {e}"))?;
        reply["url"]
            .as_str()
            .map(str::to_owned)
            .ok_or_else(|| "the proxy's answer names no url".into())
    }

    /// The stored share document `id`, as text.
    pub async fn load(id: &str) -> Result<String, String> {
        let request =
            Request::new_with_str(&format!("/api/runs/{id}")).map_err(|e| describe(&e))?;
        let (status, body) = fetch(&request).await?;
        if status != 200 {
            return Err(message_of(status, &body));
        }
        Ok(body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs() -> Inputs {
        Inputs {
            task: "check-oil".into(),
            seed: 3,
            style: "human".into(),
            provider: "openai/gpt-4o mini".into(),
            method: "pddl-art".into(),
            engine: "0.1.0+abc".into(),
        }
    }

    #[test]
    fn an_inputs_link_round_trips() {
        let query = inputs().to_query();
        assert_eq!(
            query,
            "?task=check-oil&seed=3&style=human&provider=openai%2Fgpt-4o%20mini&method=pddl-art&engine=0.1.0%2Babc"
        );
        assert_eq!(Inputs::from_query(&query), Ok(Some(inputs())));
        assert_eq!(Inputs::from_query("?x=1"), Ok(None));
        let minimal = Inputs::from_query("?task=oil-cap").ok().flatten();
        assert_eq!(minimal.map(|i| (i.seed, i.provider)), Some((0, "builtin".into())));
        let bad = Inputs::from_query("?task=a&seed=-1");
        assert_eq!(bad, Err("the link's seed `-1` is not a whole number from 0".into()));
    }

    #[test]
    fn the_fragment_keeps_time_stage_and_version() {
        let f = Fragment {
            t: Some(1.5),
            execution: false,
            stage: Some("cross_validation".into()),
            v: Some(2),
        };
        assert_eq!(f.to_text(), "#t=1.50&stage=cross_validation&v=2");
        assert_eq!(Fragment::parse(&f.to_text()), f);
        let on_execution = Fragment { t: Some(3.0), execution: true, stage: None, v: None };
        assert_eq!(on_execution.to_text(), "#t=3.00&lane=execution");
        assert_eq!(Fragment::parse(&on_execution.to_text()), on_execution);
        assert_eq!(Fragment::parse("#t=nan&v=x&zzz"), Fragment::default());
        assert_eq!(Fragment::default().to_text(), "");
    }

    #[test]
    fn run_ids_are_32_hex_characters() {
        let id = "0123456789abcdef0123456789ABCDEF";
        assert_eq!(run_id(&format!("/r/{id}")), Some(id));
        assert_eq!(run_id(&format!("/r/{id}/")), Some(id));
        assert_eq!(run_id("/r/123"), None);
        assert_eq!(run_id("/x/0123456789abcdef0123456789abcdef"), None);
    }

    #[test]
    fn a_document_reads_back_and_bare_records_open_too() {
        let record = json!({"format": "pddl-art-run", "version": 1, "events": []});
        let doc = document(&record, Some(&inputs()), "0.1.0", None);
        let shared = read(&doc.to_string()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(shared.record, record);
        assert_eq!(shared.inputs, Some(inputs()));
        assert_eq!(shared.engine_version.as_deref(), Some("0.1.0"));
        assert_eq!(read(&record.to_string()).map(|s| s.inputs), Ok(None));
    }

    #[test]
    fn unknown_versions_and_other_files_are_refused_in_words() {
        let record = json!({"format": "pddl-art-run", "version": 1});
        let newer = json!({"schema_version": "2.0", "record": record});
        assert!(read(&newer.to_string()).unwrap_err().contains("schema_version 2.0"));
        let future = json!({"format": "pddl-art-run", "version": 9});
        assert!(read(&future.to_string()).unwrap_err().contains("version 9"));
        let demo = json!({"format": "pddl-art-demo", "version": 1});
        assert!(read(&demo.to_string()).unwrap_err().contains("pddl-art-demo"));
        assert!(read("{").unwrap_err().starts_with("not JSON (line 1"));
        assert!(read("[1]").is_err());
        assert!(read("{}").is_err());
    }
}
