//! The clock the transcript takes time from, injected by the caller (the engine reads none).

use std::sync::Mutex;

use crate::vlm_client::{MaybeSend, MaybeSync};

/// A source of wall time in milliseconds (any fixed origin: the caller's choice).
pub trait Clock: MaybeSend + MaybeSync {
    /// The current time in milliseconds.
    fn now_ms(&self) -> f64;
}

impl<K: Clock + ?Sized> Clock for &K {
    fn now_ms(&self) -> f64 {
        (**self).now_ms()
    }
}

impl<K: Clock + ?Sized> Clock for std::sync::Arc<K> {
    fn now_ms(&self) -> f64 {
        (**self).now_ms()
    }
}

/// A deterministic clock: starts at `start_ms` and advances by `step_ms` on every reading
/// (for tests and replays).
#[derive(Debug)]
pub struct StepClock {
    next_ms: Mutex<f64>,
    step_ms: f64,
}

impl StepClock {
    /// A clock that reads `start_ms`, then `start_ms + step_ms`, and so on.
    pub fn new(start_ms: f64, step_ms: f64) -> StepClock {
        StepClock { next_ms: Mutex::new(start_ms), step_ms }
    }
}

impl Clock for StepClock {
    fn now_ms(&self) -> f64 {
        let mut next = self.next_ms.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let now = *next;
        *next += self.step_ms;
        now
    }
}
