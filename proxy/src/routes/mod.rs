//! The proxy's HTTP routes.

pub mod app_files;
pub mod chat_completions;
pub mod models;
pub mod runs;
