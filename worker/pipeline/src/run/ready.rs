//! Running a future that never waits (the built-in, scripted and replay providers answer at
//! once) without an async runtime: one poll.

use std::future::Future;
use std::task::{Context, Poll, Waker};

/// The output of `future` if it is ready on its first poll, else `None` (it waits on
/// something: run it on a real executor).
pub fn now<F: Future>(future: F) -> Option<F::Output> {
    let mut future = std::pin::pin!(future);
    match future.as_mut().poll(&mut Context::from_waker(Waker::noop())) {
        Poll::Ready(v) => Some(v),
        Poll::Pending => None,
    }
}
