//! The worker's [`Pause`]: a macrotask. A future that wakes itself is polled again in a
//! microtask, before any message event, so a run that never waits on the network would
//! keep the worker's `onmessage` (and the page's cancel) waiting to its end. Here each pause
//! posts a message on a fresh `MessageChannel` and waits for it to arrive: a task queued
//! after the messages already there, without `setTimeout`'s clamp of 4 ms once nested.

use std::future::Future;
use std::pin::Pin;

use pipeline::Pause;
use wasm_bindgen::JsValue;
use wasm_bindgen_futures::JsFuture;

/// Pauses until the worker's event loop has run its queued tasks.
#[derive(Clone, Copy, Debug, Default)]
pub struct Macrotask;

impl Pause for Macrotask {
    fn pause(&self) -> Pin<Box<dyn Future<Output = ()> + '_>> {
        Box::pin(async {
            // Without a channel (never in a worker) the pause is a microtask: the run goes on.
            let Ok(channel) = web_sys::MessageChannel::new() else { return };
            let (port1, port2) = (channel.port1(), channel.port2());
            let arrived = js_sys::Promise::new(&mut |resolve, _reject| {
                // Setting `onmessage` starts the port.
                port1.set_onmessage(Some(&resolve));
            });
            if port2.post_message(&JsValue::NULL).is_ok() {
                let _ = JsFuture::from(arrived).await;
            }
            port1.set_onmessage(None);
            port1.close();
            port2.close();
        })
    }
}
