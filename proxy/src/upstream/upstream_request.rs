//! `UpstreamRequest`: the URL, headers and body of one provider call.

use axum::http::{HeaderMap, HeaderName, HeaderValue, Method, header};
use bytes::Bytes;
use serde_json::Value;

use crate::config::{Endpoint, EndpointKind};
use crate::model_route::ModelRoute;
use crate::proxy_error::ProxyError;
use crate::wire::chat_request::ChatRequest;
use crate::wire::{anthropic, gemini, model_list, openai};

/// A ready provider call. The key is only in `headers`, marked sensitive (so `Debug` hides
/// it); URLs never carry keys (Gemini's goes in `x-goog-api-key`, not `?key=`).
#[derive(Clone, Debug)]
pub struct UpstreamRequest {
    /// `POST` for completions, `GET` for model lists.
    pub method: Method,
    /// The full URL, from the configured base URL only.
    pub url: String,
    /// Content type and authentication headers.
    pub headers: HeaderMap,
    /// The JSON body (empty for a `GET`).
    pub body: Bytes,
    /// Whether the reply is an event stream.
    pub stream: bool,
}

impl UpstreamRequest {
    /// Builds the call for `route` from the client's OpenAI-shaped body.
    pub fn build(
        route: &ModelRoute,
        client_body: Value,
        stream: bool,
    ) -> Result<UpstreamRequest, ProxyError> {
        let endpoint = &route.endpoint;
        let base = endpoint.base_url.as_str();
        let mut headers = HeaderMap::new();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
        insert_auth(&mut headers, endpoint)?;
        let typed = |body: &Value| -> Result<ChatRequest, ProxyError> {
            ChatRequest::deserialize_from(body).map_err(ProxyError::BadRequest)
        };
        let (url, body) = match endpoint.kind {
            EndpointKind::OpenAi => (
                format!("{base}/chat/completions"),
                openai::request_body(client_body, &route.upstream_model),
            ),
            EndpointKind::Anthropic => {
                let request = typed(&client_body)?;
                let body = anthropic::request_body(&request, &route.upstream_model, stream)
                    .map_err(ProxyError::BadRequest)?;
                (format!("{base}/v1/messages"), body)
            }
            EndpointKind::Gemini => {
                let request = typed(&client_body)?;
                let body = gemini::request_body(&request).map_err(ProxyError::BadRequest)?;
                let model = &route.upstream_model;
                let url = if stream {
                    format!("{base}/v1beta/models/{model}:streamGenerateContent?alt=sse")
                } else {
                    format!("{base}/v1beta/models/{model}:generateContent")
                };
                (url, body)
            }
        };
        let body = serde_json::to_vec(&body)
            .map_err(|_| ProxyError::BadRequest("the request could not be encoded".to_owned()))?;
        Ok(UpstreamRequest { method: Method::POST, url, headers, body: Bytes::from(body), stream })
    }

    /// The call for the endpoint's own model list (`GET`; see [`model_list::list_path`]),
    /// with the same key headers as a completion.
    pub fn model_list(endpoint: &Endpoint) -> Result<UpstreamRequest, ProxyError> {
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT, HeaderValue::from_static("application/json"));
        insert_auth(&mut headers, endpoint)?;
        Ok(UpstreamRequest {
            method: Method::GET,
            url: format!("{}{}", endpoint.base_url, model_list::list_path(endpoint.kind)),
            headers,
            body: Bytes::new(),
            stream: false,
        })
    }
}

/// The endpoint's key header (marked sensitive), and Anthropic's version header: OpenAI
/// `Authorization: Bearer`, Anthropic `x-api-key`, Gemini `x-goog-api-key` (never `?key=`).
fn insert_auth(headers: &mut HeaderMap, endpoint: &Endpoint) -> Result<(), ProxyError> {
    if endpoint.kind == EndpointKind::Anthropic {
        headers.insert(
            HeaderName::from_static("anthropic-version"),
            HeaderValue::from_static(anthropic::ANTHROPIC_VERSION),
        );
    }
    let Some(key) = &endpoint.key else {
        return Ok(());
    };
    match endpoint.kind {
        EndpointKind::OpenAi => {
            insert_secret(headers, header::AUTHORIZATION, &format!("Bearer {}", key.expose()))
        }
        EndpointKind::Anthropic => {
            insert_secret(headers, HeaderName::from_static("x-api-key"), key.expose())
        }
        EndpointKind::Gemini => {
            insert_secret(headers, HeaderName::from_static("x-goog-api-key"), key.expose())
        }
    }
}

fn insert_secret(headers: &mut HeaderMap, name: HeaderName, value: &str) -> Result<(), ProxyError> {
    let mut value = HeaderValue::from_str(value).map_err(|_| ProxyError::UpstreamMalformed {
        endpoint: "config".to_owned(),
        detail: "a configured key is not a valid header value".to_owned(),
    })?;
    value.set_sensitive(true);
    headers.insert(name, value);
    Ok(())
}
