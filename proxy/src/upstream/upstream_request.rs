//! `UpstreamRequest`: the URL, headers and body of one provider call.

use axum::http::{HeaderMap, HeaderName, HeaderValue, header};
use bytes::Bytes;
use serde_json::Value;

use crate::config::EndpointKind;
use crate::model_route::ModelRoute;
use crate::proxy_error::ProxyError;
use crate::wire::chat_request::ChatRequest;
use crate::wire::{anthropic, gemini, openai};

/// A ready provider call. The key is only in `headers`, marked sensitive (so `Debug` hides
/// it); URLs never carry keys (Gemini's goes in `x-goog-api-key`, not `?key=`).
#[derive(Clone, Debug)]
pub struct UpstreamRequest {
    /// The full URL, from the configured base URL only.
    pub url: String,
    /// Content type and authentication headers.
    pub headers: HeaderMap,
    /// The JSON body.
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
        let typed = |body: &Value| -> Result<ChatRequest, ProxyError> {
            ChatRequest::deserialize_from(body).map_err(ProxyError::BadRequest)
        };
        let (url, body) = match endpoint.kind {
            EndpointKind::OpenAi => {
                if let Some(key) = &endpoint.key {
                    insert_secret(
                        &mut headers,
                        header::AUTHORIZATION,
                        &format!("Bearer {}", key.expose()),
                    )?;
                }
                (
                    format!("{base}/chat/completions"),
                    openai::request_body(client_body, &route.upstream_model),
                )
            }
            EndpointKind::Anthropic => {
                let request = typed(&client_body)?;
                if let Some(key) = &endpoint.key {
                    insert_secret(
                        &mut headers,
                        HeaderName::from_static("x-api-key"),
                        key.expose(),
                    )?;
                }
                headers.insert(
                    HeaderName::from_static("anthropic-version"),
                    HeaderValue::from_static(anthropic::ANTHROPIC_VERSION),
                );
                let body = anthropic::request_body(&request, &route.upstream_model, stream)
                    .map_err(ProxyError::BadRequest)?;
                (format!("{base}/v1/messages"), body)
            }
            EndpointKind::Gemini => {
                let request = typed(&client_body)?;
                if let Some(key) = &endpoint.key {
                    insert_secret(
                        &mut headers,
                        HeaderName::from_static("x-goog-api-key"),
                        key.expose(),
                    )?;
                }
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
        Ok(UpstreamRequest { url, headers, body: Bytes::from(body), stream })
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
