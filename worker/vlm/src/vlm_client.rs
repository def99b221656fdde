//! The client trait every model transport implements, and the `Send`-on-native-only markers.
//!
//! The trait returns a boxed future so that it is object safe: the tool loop, the recorder
//! and the pipeline take `&dyn VlmClient` (or any `C: VlmClient + ?Sized`). Natively the
//! future is `Send` (it can run on a multi-threaded runtime); on wasm it need not be, since
//! browser futures (fetch) are not.

use std::future::Future;
use std::pin::Pin;

use crate::{ChatRequest, ChatResponse, VlmError};

/// `Send` natively; nothing on wasm (browser futures and values are single-threaded).
#[cfg(not(target_arch = "wasm32"))]
pub trait MaybeSend: Send {}
#[cfg(not(target_arch = "wasm32"))]
impl<T: Send + ?Sized> MaybeSend for T {}

/// `Send` natively; nothing on wasm (browser futures and values are single-threaded).
#[cfg(target_arch = "wasm32")]
pub trait MaybeSend {}
#[cfg(target_arch = "wasm32")]
impl<T: ?Sized> MaybeSend for T {}

/// `Sync` natively; nothing on wasm.
#[cfg(not(target_arch = "wasm32"))]
pub trait MaybeSync: Sync {}
#[cfg(not(target_arch = "wasm32"))]
impl<T: Sync + ?Sized> MaybeSync for T {}

/// `Sync` natively; nothing on wasm.
#[cfg(target_arch = "wasm32")]
pub trait MaybeSync {}
#[cfg(target_arch = "wasm32")]
impl<T: ?Sized> MaybeSync for T {}

/// A boxed future that is `Send` natively and need not be on wasm.
#[cfg(not(target_arch = "wasm32"))]
pub type BoxFuture<'a, T> = Pin<Box<dyn Future<Output = T> + Send + 'a>>;

/// A boxed future that is `Send` natively and need not be on wasm.
#[cfg(target_arch = "wasm32")]
pub type BoxFuture<'a, T> = Pin<Box<dyn Future<Output = T> + 'a>>;

/// A chat model behind some transport (HTTP, a replayed transcript, scripted test data).
///
/// Contract: one call is one exchange; the client does not retry on its own (the proxy
/// retries upstream, and the caller decides about `RateLimited`); errors are values, and
/// nothing panics on any reply. Dropping the future abandons the exchange.
pub trait VlmClient: MaybeSend + MaybeSync {
    /// Sends `req` and waits for the whole reply.
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>>;
}

impl<C: VlmClient + ?Sized> VlmClient for &C {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        (**self).chat(req)
    }
}

impl<C: VlmClient + ?Sized> VlmClient for std::sync::Arc<C> {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        (**self).chat(req)
    }
}

impl<C: VlmClient + ?Sized> VlmClient for Box<C> {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        (**self).chat(req)
    }
}
