//! Yield points: where a long run lets its host do other work. A browser's Web Worker reads
//! its messages (a cancel among them) only between macrotasks, and a run whose provider
//! answers at once never waits on one; so the runner awaits the host's [`Pause`] between
//! stages and around every question, then checks its [`CancelToken`](super::CancelToken).
//! The pipeline knows no clock or timer: what a pause is belongs to the host.

use vlm::{BoxFuture, MaybeSync};

/// The host's turn. A host with nothing else to do returns at once ([`NoPause`]); a Web
/// Worker resolves the future from a new macrotask, after the messages already queued.
pub trait Pause: MaybeSync {
    /// Waits until the host has had its turn.
    fn pause(&self) -> BoxFuture<'_, ()>;
}

/// A host that needs no turn (native edges, tests): every pause is over at once.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoPause;

impl Pause for NoPause {
    fn pause(&self) -> BoxFuture<'_, ()> {
        Box::pin(std::future::ready(()))
    }
}
