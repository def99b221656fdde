//! `Config`: the providers, keys and limits of a proxy, read from the environment and a TOML file.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use serde::Deserialize;

use crate::secret::Secret;
use crate::upstream::retry_policy::RetryPolicy;

/// OpenAI's API root, the default of `OPENAI_BASE_URL`.
pub const OPENAI_DEFAULT_BASE_URL: &str = "https://api.openai.com/v1";
/// Anthropic's API root, the default of `ANTHROPIC_BASE_URL`.
pub const ANTHROPIC_DEFAULT_BASE_URL: &str = "https://api.anthropic.com";
/// Google's Generative Language API root, the default of `GEMINI_BASE_URL`.
pub const GEMINI_DEFAULT_BASE_URL: &str = "https://generativelanguage.googleapis.com";

/// The request body limit: a dozen 512x384 frames as base64 PNG data URLs plus the prompt.
///
/// A 512x384 RGBA PNG that does not compress at all is at most about 788,100 bytes (raw
/// pixels 786,432, one filter byte per row, zlib stored-block and chunk overhead); base64
/// makes that 1,050,800 bytes, so twelve frames are 12,609,864 bytes (12.0 MiB). 16 MiB
/// leaves 4.1 MiB for text, tools and JSON.
pub const DEFAULT_BODY_LIMIT_BYTES: usize = 16 * 1024 * 1024;

/// The largest shared run (`POST /api/runs`): a run record with a dozen frames and an
/// uploaded demo's files, base64 in JSON, with room to spare.
pub const DEFAULT_SHARE_LIMIT_BYTES: usize = 32 * 1024 * 1024;

/// The shortest bearer token accepted (e.g. `openssl rand -hex 16` gives 32 characters).
pub const MIN_TOKEN_LEN: usize = 16;

/// The wire format an endpoint speaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EndpointKind {
    /// OpenAI Chat Completions (OpenAI, Ollama, vLLM, llama.cpp and other compatible servers).
    OpenAi,
    /// Anthropic Messages.
    Anthropic,
    /// Google Gemini generateContent.
    Gemini,
}

impl EndpointKind {
    /// The kind's lowercase name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::OpenAi => "openai",
            Self::Anthropic => "anthropic",
            Self::Gemini => "gemini",
        }
    }
}

/// One upstream the proxy offers: clients name it as the prefix of `model`.
#[derive(Clone, Debug, PartialEq)]
pub struct Endpoint {
    /// The model prefix clients use (`openai` in `openai/gpt-4o`).
    pub name: String,
    /// The wire format it speaks.
    pub kind: EndpointKind,
    /// The API root, without a trailing slash (for OpenAI-compatible servers it ends in `/v1`).
    pub base_url: String,
    /// The API key; `None` for key-less local servers.
    pub key: Option<Secret>,
    /// The models offered under this name; `None` offers any model name.
    pub models: Option<Vec<String>>,
}

/// Request limits, timeouts and retries.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// The largest request body accepted (413 above).
    pub body_limit_bytes: usize,
    /// The largest non-streaming upstream reply read (502 above).
    pub upstream_body_limit_bytes: usize,
    /// Token-bucket size per client: requests allowed in a burst.
    pub rate_burst: u32,
    /// Token-bucket refill per client, in requests per second.
    pub rate_per_sec: f64,
    /// Upstream calls in flight at once, over all clients (503 above).
    pub max_concurrent: usize,
    /// Client connections open at once (one over it is closed at once).
    pub max_connections: usize,
    /// Time a client has to send a request's headers.
    pub header_read_timeout: Duration,
    /// Time a client has, after its headers, to send the whole request body (408 past it).
    pub body_read_timeout: Duration,
    /// Time to open a connection to an upstream.
    pub connect_timeout: Duration,
    /// Time for a whole non-streaming upstream call.
    pub request_timeout: Duration,
    /// Time until a streaming upstream sends its response headers.
    pub first_byte_timeout: Duration,
    /// Longest silence between two pieces of an upstream stream.
    pub stream_idle_timeout: Duration,
    /// Retries of failed upstream calls.
    pub retry: RetryPolicy,
    /// How long an upstream's own model list is reused by `GET /v1/models` (a failed one is
    /// asked again after at most 30 s); zero asks every time.
    pub models_cache_ttl: Duration,
    /// The largest shared run accepted by `POST /api/runs` (413 above).
    pub share_body_limit_bytes: usize,
    /// Shares per client in a burst (its own token bucket, apart from the API's).
    pub share_rate_burst: u32,
    /// Refill of the share bucket, in shares per hour.
    pub share_rate_per_hour: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            body_limit_bytes: DEFAULT_BODY_LIMIT_BYTES,
            upstream_body_limit_bytes: 32 * 1024 * 1024,
            rate_burst: 60,
            rate_per_sec: 10.0,
            max_concurrent: 128,
            max_connections: 512,
            header_read_timeout: Duration::from_secs(10),
            body_read_timeout: Duration::from_secs(60),
            connect_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(300),
            first_byte_timeout: Duration::from_secs(120),
            stream_idle_timeout: Duration::from_secs(120),
            retry: RetryPolicy::default(),
            models_cache_ttl: Duration::from_secs(600),
            share_body_limit_bytes: DEFAULT_SHARE_LIMIT_BYTES,
            share_rate_burst: 10,
            share_rate_per_hour: 30.0,
        }
    }
}

/// Everything the proxy serves: endpoints, the optional bearer token, limits.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Config {
    /// The offered endpoints, built-ins first, names unique.
    pub endpoints: Vec<Endpoint>,
    /// `PDDL_ART_PROXY_TOKEN`: when set, every API request must carry it as a bearer token.
    pub token: Option<Secret>,
    /// Limits, timeouts and retries.
    pub limits: Limits,
    /// The browser app's folder (`--app-dir`), served beside the API; `None` serves the API
    /// only.
    pub app_dir: Option<PathBuf>,
    /// The shared runs database (`--runs-db`, by default
    /// [`crate::runs_store::default_path`]); `None` turns sharing off (`--no-share`).
    pub runs_db: Option<PathBuf>,
    /// Human-readable notes about providers that are not offered and why (no key names or
    /// values beyond the variable names).
    pub notes: Vec<String>,
}

/// Why a configuration was rejected.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The TOML file did not parse or had unknown fields.
    #[error("config file: {0}")]
    Toml(String),
    /// A base URL was not an absolute http(s) URL without credentials, query or fragment.
    #[error("{name}: base URL `{url}` is not usable: {reason}")]
    BadBaseUrl {
        /// The endpoint's name.
        name: String,
        /// The URL as given.
        url: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An endpoint name was empty, had a character other than `[A-Za-z0-9._-]`, or was taken.
    #[error("endpoint name `{0}` is invalid or used twice (names are [A-Za-z0-9._-], unique)")]
    BadName(String),
    /// A limit had an impossible value.
    #[error("limits: {0}")]
    BadLimit(&'static str),
    /// `PDDL_ART_PROXY_TOKEN` is shorter than [`MIN_TOKEN_LEN`] characters.
    #[error("PDDL_ART_PROXY_TOKEN must be at least {MIN_TOKEN_LEN} characters long")]
    WeakToken,
    /// The listen address is not loopback and no bearer token is set.
    #[error(
        "refusing to listen on {0} without PDDL_ART_PROXY_TOKEN: beyond loopback a bearer token is required"
    )]
    TokenRequired(std::net::SocketAddr),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileConfig {
    #[serde(default)]
    endpoint: Vec<FileEndpoint>,
    #[serde(default)]
    limits: Option<FileLimits>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileEndpoint {
    name: String,
    base_url: String,
    #[serde(default)]
    kind: Option<EndpointKind>,
    #[serde(default)]
    key_env: Option<String>,
    #[serde(default)]
    models: Option<Vec<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLimits {
    body_limit_bytes: Option<usize>,
    rate_burst: Option<u32>,
    rate_per_sec: Option<f64>,
    max_concurrent: Option<usize>,
    max_connections: Option<usize>,
    header_read_timeout_secs: Option<f64>,
    body_read_timeout_secs: Option<f64>,
    connect_timeout_secs: Option<f64>,
    request_timeout_secs: Option<f64>,
    first_byte_timeout_secs: Option<f64>,
    stream_idle_timeout_secs: Option<f64>,
    max_retries: Option<u32>,
    models_cache_secs: Option<f64>,
    share_body_limit_bytes: Option<usize>,
    share_rate_burst: Option<u32>,
    share_rate_per_hour: Option<f64>,
}

impl Config {
    /// Builds the configuration from environment variables and an optional TOML text.
    ///
    /// Built-ins: `openai` (`OPENAI_API_KEY`, `OPENAI_BASE_URL`), `anthropic`
    /// (`ANTHROPIC_API_KEY`, `ANTHROPIC_BASE_URL`), `gemini` (`GEMINI_API_KEY`,
    /// `GEMINI_BASE_URL`). A provider without a key is not offered, except `openai` when
    /// `OPENAI_BASE_URL` points somewhere other than OpenAI (a key-less local server such as
    /// Ollama). File endpoints (`[[endpoint]]`) take their key from the variable named by
    /// `key_env`; without `key_env` they are key-less, with an unset one they are skipped.
    /// `PDDL_ART_PROXY_TOKEN` sets the bearer token. Empty variables count as unset.
    pub fn from_sources(
        env: &BTreeMap<String, String>,
        toml_text: Option<&str>,
    ) -> Result<Config, ConfigError> {
        let var = |name: &str| env.get(name).map(|v| v.trim()).filter(|v| !v.is_empty());
        let token = var("PDDL_ART_PROXY_TOKEN").map(Secret::new);
        if token.as_ref().is_some_and(|t| t.expose().chars().count() < MIN_TOKEN_LEN) {
            return Err(ConfigError::WeakToken);
        }
        let mut config = Config { token, ..Config::default() };

        let builtins = [
            ("openai", EndpointKind::OpenAi, "OPENAI", OPENAI_DEFAULT_BASE_URL),
            ("anthropic", EndpointKind::Anthropic, "ANTHROPIC", ANTHROPIC_DEFAULT_BASE_URL),
            ("gemini", EndpointKind::Gemini, "GEMINI", GEMINI_DEFAULT_BASE_URL),
        ];
        for (name, kind, prefix, default_url) in builtins {
            let key_var = format!("{prefix}_API_KEY");
            let url_var = format!("{prefix}_BASE_URL");
            let key = var(&key_var).map(Secret::new);
            let custom_url = var(&url_var);
            let base_url = normalize_url(name, custom_url.unwrap_or(default_url))?;
            let local = kind == EndpointKind::OpenAi
                && custom_url.is_some()
                && base_url != OPENAI_DEFAULT_BASE_URL;
            if key.is_none() && !local {
                config.notes.push(format!("{name}: not offered ({key_var} is not set)"));
                continue;
            }
            config.endpoints.push(Endpoint {
                name: name.to_owned(),
                kind,
                base_url,
                key,
                models: None,
            });
        }

        let file = match toml_text {
            Some(text) => {
                toml::from_str::<FileConfig>(text).map_err(|e| ConfigError::Toml(e.to_string()))?
            }
            None => FileConfig { endpoint: Vec::new(), limits: None },
        };
        let reserved = ["openai", "anthropic", "gemini"];
        for entry in file.endpoint {
            let taken = reserved.contains(&entry.name.as_str())
                || config.endpoints.iter().any(|e| e.name == entry.name);
            if !is_valid_name(&entry.name) || taken {
                return Err(ConfigError::BadName(entry.name));
            }
            let base_url = normalize_url(&entry.name, &entry.base_url)?;
            let key = match &entry.key_env {
                Some(key_env) => match var(key_env) {
                    Some(value) => Some(Secret::new(value)),
                    None => {
                        config
                            .notes
                            .push(format!("{}: not offered ({key_env} is not set)", entry.name));
                        continue;
                    }
                },
                None => None,
            };
            let models = entry.models.map(|models| {
                models.into_iter().map(|m| m.trim().to_owned()).filter(|m| !m.is_empty()).collect()
            });
            config.endpoints.push(Endpoint {
                name: entry.name,
                kind: entry.kind.unwrap_or(EndpointKind::OpenAi),
                base_url,
                key,
                models,
            });
        }
        if let Some(limits) = file.limits {
            apply_limits(&mut config.limits, &limits)?;
        }
        Ok(config)
    }

    /// Checks that the proxy may listen on `addr`: anything but a loopback address needs a
    /// bearer token.
    pub fn check_listen(&self, addr: std::net::SocketAddr) -> Result<(), ConfigError> {
        if addr.ip().is_loopback() || self.token.is_some() {
            Ok(())
        } else {
            Err(ConfigError::TokenRequired(addr))
        }
    }

    /// The endpoint clients call `name`.
    pub fn endpoint(&self, name: &str) -> Option<&Endpoint> {
        self.endpoints.iter().find(|e| e.name == name)
    }

    /// Every secret of this configuration (keys and token), for the [`crate::Redactor`].
    pub fn secrets(&self) -> Vec<Secret> {
        self.endpoints.iter().filter_map(|e| e.key.clone()).chain(self.token.clone()).collect()
    }
}

fn is_valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
}

fn normalize_url(name: &str, url: &str) -> Result<String, ConfigError> {
    let bad = |reason| ConfigError::BadBaseUrl {
        name: name.to_owned(),
        // A URL with credentials is not echoed.
        url: if url.contains('@') { "[redacted]".to_owned() } else { url.to_owned() },
        reason,
    };
    let parsed = reqwest::Url::parse(url).map_err(|_| bad("not an absolute URL"))?;
    if !matches!(parsed.scheme(), "http" | "https") {
        return Err(bad("the scheme must be http or https"));
    }
    if parsed.host_str().is_none() {
        return Err(bad("there is no host"));
    }
    if !parsed.username().is_empty() || parsed.password().is_some() {
        return Err(bad("credentials belong in a key variable, not in the URL"));
    }
    if parsed.query().is_some() || parsed.fragment().is_some() {
        return Err(bad("a query or fragment is not allowed"));
    }
    Ok(parsed.as_str().trim_end_matches('/').to_owned())
}

fn apply_limits(limits: &mut Limits, file: &FileLimits) -> Result<(), ConfigError> {
    let secs = |value: Option<f64>, what: &'static str| -> Result<Option<Duration>, ConfigError> {
        value
            .map(|s| {
                Duration::try_from_secs_f64(s)
                    .ok()
                    .filter(|d| !d.is_zero())
                    .ok_or(ConfigError::BadLimit(what))
            })
            .transpose()
    };
    if let Some(v) = file.body_limit_bytes {
        limits.body_limit_bytes = v;
    }
    if let Some(v) = file.rate_burst {
        if v == 0 {
            return Err(ConfigError::BadLimit("rate_burst must be at least 1"));
        }
        limits.rate_burst = v;
    }
    if let Some(v) = file.rate_per_sec {
        if !(v.is_finite() && v > 0.0) {
            return Err(ConfigError::BadLimit("rate_per_sec must be positive"));
        }
        limits.rate_per_sec = v;
    }
    if let Some(v) = file.max_concurrent {
        if v == 0 {
            return Err(ConfigError::BadLimit("max_concurrent must be at least 1"));
        }
        limits.max_concurrent = v;
    }
    if let Some(v) = file.max_connections {
        if v == 0 {
            return Err(ConfigError::BadLimit("max_connections must be at least 1"));
        }
        limits.max_connections = v;
    }
    if let Some(d) =
        secs(file.header_read_timeout_secs, "header_read_timeout_secs must be positive")?
    {
        limits.header_read_timeout = d;
    }
    if let Some(d) = secs(file.body_read_timeout_secs, "body_read_timeout_secs must be positive")? {
        limits.body_read_timeout = d;
    }
    if let Some(d) = secs(file.connect_timeout_secs, "connect_timeout_secs must be positive")? {
        limits.connect_timeout = d;
    }
    if let Some(d) = secs(file.request_timeout_secs, "request_timeout_secs must be positive")? {
        limits.request_timeout = d;
    }
    if let Some(d) = secs(file.first_byte_timeout_secs, "first_byte_timeout_secs must be positive")?
    {
        limits.first_byte_timeout = d;
    }
    if let Some(d) =
        secs(file.stream_idle_timeout_secs, "stream_idle_timeout_secs must be positive")?
    {
        limits.stream_idle_timeout = d;
    }
    if let Some(v) = file.max_retries {
        limits.retry.max_retries = v;
    }
    if let Some(v) = file.models_cache_secs {
        limits.models_cache_ttl = Duration::try_from_secs_f64(v)
            .map_err(|_| ConfigError::BadLimit("models_cache_secs must be 0 or more"))?;
    }
    if let Some(v) = file.share_body_limit_bytes {
        if v == 0 {
            return Err(ConfigError::BadLimit("share_body_limit_bytes must be at least 1"));
        }
        limits.share_body_limit_bytes = v;
    }
    if let Some(v) = file.share_rate_burst {
        if v == 0 {
            return Err(ConfigError::BadLimit("share_rate_burst must be at least 1"));
        }
        limits.share_rate_burst = v;
    }
    if let Some(v) = file.share_rate_per_hour {
        if !(v.is_finite() && v > 0.0) {
            return Err(ConfigError::BadLimit("share_rate_per_hour must be positive"));
        }
        limits.share_rate_per_hour = v;
    }
    Ok(())
}

/// Reads `--listen`: an address (`127.0.0.1:8080`, `[::1]:8080`) or a host name with a
/// port (`localhost:8080`), resolved; of a name's addresses a loopback one is preferred
/// (IPv4 first), so a name that resolves to loopback listens on loopback only.
pub fn parse_listen(text: &str) -> Result<std::net::SocketAddr, String> {
    use std::net::ToSocketAddrs;
    if let Ok(addr) = text.parse() {
        return Ok(addr);
    }
    let addrs: Vec<std::net::SocketAddr> = text
        .to_socket_addrs()
        .map_err(|e| format!("`{text}` is not HOST:PORT that resolves ({e})"))?
        .collect();
    let loopback = |v4: bool| addrs.iter().find(|a| a.ip().is_loopback() && a.is_ipv4() == v4);
    loopback(true)
        .or_else(|| loopback(false))
        .or_else(|| addrs.first())
        .copied()
        .ok_or_else(|| format!("`{text}` resolves to no address"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listen_takes_addresses_and_names_that_resolve_to_loopback() {
        assert_eq!(parse_listen("127.0.0.1:0").unwrap().to_string(), "127.0.0.1:0");
        assert_eq!(parse_listen("[::1]:8080").unwrap().to_string(), "[::1]:8080");
        let local = parse_listen("localhost:8080").unwrap();
        assert!(local.ip().is_loopback() && local.port() == 8080, "{local}");
        assert!(parse_listen("localhost").unwrap_err().contains("HOST:PORT"));
        assert!(parse_listen("no such host.invalid:1").is_err());
    }

    fn env(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs.iter().map(|(k, v)| ((*k).to_owned(), (*v).to_owned())).collect()
    }

    fn names(config: &Config) -> Vec<&str> {
        config.endpoints.iter().map(|e| e.name.as_str()).collect()
    }

    #[test]
    fn nothing_set_offers_nothing() {
        let config = Config::from_sources(&env(&[]), None).unwrap();
        assert!(config.endpoints.is_empty());
        assert_eq!(config.notes.len(), 3);
        assert!(config.token.is_none());
    }

    #[test]
    fn keys_offer_providers_with_default_urls() {
        let config = Config::from_sources(
            &env(&[
                ("OPENAI_API_KEY", "sk-o"),
                ("ANTHROPIC_API_KEY", "sk-a"),
                ("GEMINI_API_KEY", "g"),
            ]),
            None,
        )
        .unwrap();
        assert_eq!(names(&config), ["openai", "anthropic", "gemini"]);
        assert_eq!(config.endpoints[0].base_url, OPENAI_DEFAULT_BASE_URL);
        assert_eq!(config.endpoints[1].base_url, ANTHROPIC_DEFAULT_BASE_URL);
        assert_eq!(config.endpoints[2].base_url, GEMINI_DEFAULT_BASE_URL);
        assert_eq!(config.endpoints[1].key.as_ref().map(Secret::expose), Some("sk-a"));
    }

    #[test]
    fn openai_base_url_without_key_is_a_keyless_local_server() {
        let config =
            Config::from_sources(&env(&[("OPENAI_BASE_URL", "http://127.0.0.1:11434/v1/")]), None)
                .unwrap();
        assert_eq!(names(&config), ["openai"]);
        assert_eq!(config.endpoints[0].base_url, "http://127.0.0.1:11434/v1");
        assert!(config.endpoints[0].key.is_none());
        // OpenAI's own URL still needs a key.
        let config =
            Config::from_sources(&env(&[("OPENAI_BASE_URL", OPENAI_DEFAULT_BASE_URL)]), None)
                .unwrap();
        assert!(config.endpoints.is_empty());
        // Anthropic and Gemini always need one.
        let config =
            Config::from_sources(&env(&[("ANTHROPIC_BASE_URL", "http://127.0.0.1:9")]), None)
                .unwrap();
        assert!(config.endpoints.is_empty());
    }

    #[test]
    fn empty_variables_count_as_unset() {
        let config = Config::from_sources(
            &env(&[("OPENAI_API_KEY", " "), ("PDDL_ART_PROXY_TOKEN", "")]),
            None,
        )
        .unwrap();
        assert!(config.endpoints.is_empty());
        assert!(config.token.is_none());
    }

    #[test]
    fn file_endpoints_and_limits() {
        let text = r#"
            [[endpoint]]
            name = "ollama"
            base_url = "http://127.0.0.1:11434/v1"
            models = ["llava:13b", " qwen2.5vl:7b "]

            [[endpoint]]
            name = "vllm"
            base_url = "http://10.0.0.5:8000/v1"
            key_env = "VLLM_KEY"

            [[endpoint]]
            name = "lab-claude"
            kind = "anthropic"
            base_url = "http://10.0.0.6:8001"
            key_env = "LAB_KEY"

            [limits]
            rate_burst = 5
            request_timeout_secs = 1.5
            max_retries = 0
            models_cache_secs = 60
            share_body_limit_bytes = 1048576
            share_rate_burst = 3
            share_rate_per_hour = 6.5
            body_read_timeout_secs = 2.5
        "#;
        let config = Config::from_sources(
            &env(&[("LAB_KEY", "lab-secret-1"), ("PDDL_ART_PROXY_TOKEN", "tok-0123456789abcdef")]),
            Some(text),
        )
        .unwrap();
        assert_eq!(names(&config), ["ollama", "lab-claude"]);
        assert_eq!(
            config.endpoints[0].models.as_deref(),
            Some(&["llava:13b".to_owned(), "qwen2.5vl:7b".to_owned()][..])
        );
        assert_eq!(config.endpoints[1].kind, EndpointKind::Anthropic);
        assert!(config.notes.iter().any(|n| n.contains("vllm") && n.contains("VLLM_KEY")));
        assert_eq!(config.limits.rate_burst, 5);
        assert_eq!(config.limits.body_read_timeout, Duration::from_millis(2500));
        assert_eq!(config.limits.request_timeout, Duration::from_millis(1500));
        assert_eq!(config.limits.retry.max_retries, 0);
        assert_eq!(config.limits.models_cache_ttl, Duration::from_secs(60));
        assert_eq!(config.limits.share_body_limit_bytes, 1_048_576);
        assert_eq!(config.limits.share_rate_burst, 3);
        assert_eq!(config.limits.share_rate_per_hour, 6.5);
        assert_eq!(config.secrets().len(), 2);
    }

    #[test]
    fn short_tokens_are_refused() {
        let short = env(&[("PDDL_ART_PROXY_TOKEN", "hunter2")]);
        assert!(matches!(Config::from_sources(&short, None), Err(ConfigError::WeakToken)));
    }

    #[test]
    fn beyond_loopback_needs_a_token() {
        let open = Config::default();
        let with_token =
            Config { token: Some(Secret::new("tok-0123456789abcdef")), ..Config::default() };
        let local: std::net::SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let local6: std::net::SocketAddr = "[::1]:8080".parse().unwrap();
        let public: std::net::SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert!(open.check_listen(local).is_ok());
        assert!(open.check_listen(local6).is_ok());
        assert!(open.check_listen(public).is_err());
        assert!(with_token.check_listen(public).is_ok());
    }

    #[test]
    fn rejects_bad_files() {
        let cases = [
            "[[endpoint]]\nname = \"openai\"\nbase_url = \"http://x/v1\"",
            "[[endpoint]]\nname = \"a b\"\nbase_url = \"http://x/v1\"",
            "[[endpoint]]\nname = \"x\"\nbase_url = \"ftp://x/v1\"",
            "[[endpoint]]\nname = \"x\"\nbase_url = \"http://u:p@x/v1\"",
            "[[endpoint]]\nname = \"x\"\nbase_url = \"http://x/v1?key=1\"",
            "[[endpoint]]\nname = \"x\"\nbase_url = \"x/v1\"",
            "[[endpoint]]\nname = \"x\"\nbase_url = \"http://x/v1\"\n[[endpoint]]\nname = \"x\"\nbase_url = \"http://y/v1\"",
            "[[endpoint]]\nname = \"x\"\nurl = \"http://x/v1\"",
            "[limits]\nrate_per_sec = 0",
            "[limits]\nrequest_timeout_secs = -1",
            "[limits]\nmodels_cache_secs = -1",
            "[limits]\nshare_body_limit_bytes = 0",
            "[limits]\nshare_rate_burst = 0",
            "[limits]\nshare_rate_per_hour = 0",
            "not toml",
        ];
        for text in cases {
            assert!(Config::from_sources(&env(&[]), Some(text)).is_err(), "{text}");
        }
        let err = Config::from_sources(
            &env(&[]),
            Some("[[endpoint]]\nname = \"x\"\nbase_url = \"http://u:sk-secret@x/v1\""),
        )
        .unwrap_err();
        assert!(!err.to_string().contains("sk-secret"));
    }
}
