//! HTTP transport for vlm: reqwest natively, fetch in the browser (an edge crate).
//!
//! [`HttpClient`] speaks OpenAI Chat Completions to `{base_url}/chat/completions`: by default
//! the pddl-art proxy on loopback, which holds the provider keys, or directly any
//! OpenAI-compatible server (Ollama, vLLM, llama.cpp). [`SystemClock`] gives transcripts
//! wall time. Everything else (wire format, errors, tool loop) is in `vlm`.

mod http_client;
mod system_clock;

pub use http_client::{DEFAULT_BASE_URL, HttpClient, HttpConfig, OLLAMA_BASE_URL, PROXY_TOKEN_ENV};
pub use system_clock::SystemClock;
