//! The page's end of the worker: a module Web Worker (`worker.js`) spoken to in
//! [`protocol`] JSON text. The worker can be ended and started afresh (a run whose search
//! does not yield is stopped that way).

use protocol::{FromWorker, ToWorker};
use wasm_bindgen::JsCast;
use wasm_bindgen::closure::Closure;

/// What the page hears from the worker.
#[derive(Debug)]
pub enum Incoming {
    /// A message of the protocol.
    Message(FromWorker),
    /// Text the page could not read as one (a worker of another build, a bug).
    Unreadable(String),
    /// The worker's script failed (it could not load, or threw).
    Crashed(String),
}

/// This page's build id: the worker's must be the same (`worker/web`'s `build_id`; both
/// binaries are built by app/build.sh with the same `PDDL_ART_BUILD_ID`).
pub fn build_id() -> String {
    match option_env!("PDDL_ART_BUILD_ID") {
        Some(id) => format!("{}+{id}", env!("CARGO_PKG_VERSION")),
        None => env!("CARGO_PKG_VERSION").to_owned(),
    }
}

/// A running worker.
pub struct Link {
    worker: web_sys::Worker,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl Link {
    /// Starts the worker at `url` (a module worker) and says hello; every message it sends
    /// goes to `on_incoming`.
    pub fn spawn(
        url: &str,
        on_incoming: impl Fn(Incoming) + Clone + 'static,
    ) -> Result<Link, String> {
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        let worker = web_sys::Worker::new_with_options(url, &options)
            .map_err(|e| format!("the worker cannot start: {}", describe(&e)))?;
        let heard = on_incoming.clone();
        let on_message = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(
            move |event: web_sys::MessageEvent| {
                let incoming = match event.data().as_string() {
                    Some(text) => match FromWorker::from_json(&text) {
                        Ok(message) => Incoming::Message(message),
                        Err(e) => Incoming::Unreadable(e.to_string()),
                    },
                    None => Incoming::Unreadable("a message that is not text".into()),
                };
                heard(incoming);
            },
        );
        let on_error =
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |event: web_sys::ErrorEvent| {
                let message = event.message();
                on_incoming(Incoming::Crashed(if message.is_empty() {
                    "the worker's script could not be loaded".into()
                } else {
                    message
                }));
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        let link = Link { worker, _on_message: on_message, _on_error: on_error };
        link.send(&ToWorker::hello(&build_id()));
        Ok(link)
    }

    /// Sends a message (the worker queues what arrives before its wasm is ready).
    pub fn send(&self, message: &ToWorker) {
        // Posting a string cannot fail on a live worker; a terminated one drops it.
        let _ = self.worker.post_message(&message.to_json().into());
    }

    /// Ends the worker at once (whatever it is doing).
    pub fn terminate(&self) {
        self.worker.terminate();
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
        self.worker.terminate();
    }
}

/// A JavaScript error in words.
pub fn describe(value: &wasm_bindgen::JsValue) -> String {
    value
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| value.as_string())
        .unwrap_or_else(|| format!("{value:?}"))
}

/// A download link's target: `text` as a Blob URL (revoke it with [`revoke`]).
pub fn blob_url(text: &str, mime: &str) -> Option<String> {
    let parts = js_sys::Array::of1(&text.into());
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &options).ok()?;
    web_sys::Url::create_object_url_with_blob(&blob).ok()
}

/// A Blob URL of `bytes` (an image), typed `mime`.
pub fn bytes_url(bytes: &[u8], mime: &str) -> Option<String> {
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes).into());
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).ok()?;
    web_sys::Url::create_object_url_with_blob(&blob).ok()
}

/// Frees a Blob URL.
pub fn revoke(url: &str) {
    let _ = web_sys::Url::revoke_object_url(url);
}

/// Marks a moment for the benchmarks (`performance.mark`).
pub fn mark(name: &str) {
    if let Some(performance) = web_sys::window().and_then(|w| w.performance()) {
        let _ = performance.mark(name);
    }
}

fn location() -> Option<web_sys::Location> {
    web_sys::window().map(|w| w.location())
}

/// The page's path (`/`, `/r/ID`).
pub fn location_path() -> String {
    location().and_then(|l| l.pathname().ok()).unwrap_or_default()
}

/// The page's query (`?task=...`, or empty).
pub fn location_search() -> String {
    location().and_then(|l| l.search().ok()).unwrap_or_default()
}

/// The page's fragment (`#t=...`, or empty).
pub fn location_hash() -> String {
    location().and_then(|l| l.hash().ok()).unwrap_or_default()
}

/// `url` (a path) on this page's origin.
pub fn absolute(url: &str) -> String {
    match location().and_then(|l| l.origin().ok()) {
        Some(origin) if url.starts_with('/') => format!("{origin}{url}"),
        _ => url.to_owned(),
    }
}

/// Replaces the address shown (no navigation, no history entry).
pub fn replace_url(url: &str) {
    if let Some(history) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = history.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(url));
    }
}

/// A file's text (UTF-8).
pub async fn file_text(file: &web_sys::File) -> Result<String, String> {
    let text = wasm_bindgen_futures::JsFuture::from(file.text())
        .await
        .map_err(|e| format!("cannot be read: {}", describe(&e)))?;
    text.as_string().ok_or_else(|| "cannot be read as text".into())
}
