//! The proxy's HTTP routes.

pub mod chat_completions;
pub mod models;
