//! Upstream calls: the request for each wire format, and the client that sends it with retries.

pub mod retry_policy;
pub mod upstream_client;
pub mod upstream_request;
