//! Helpers shared by the integration tests: a tiny executor and fixture messages.

#![allow(dead_code)]

use std::future::Future;
use std::pin::pin;
use std::task::{Context, Poll, Waker};

use vlm::{ImageType, Part};

/// Runs a future that never waits on I/O (scripted and replay clients are always ready).
pub fn block_on<F: Future>(future: F) -> F::Output {
    let mut future = pin!(future);
    let mut cx = Context::from_waker(Waker::noop());
    for _ in 0..1000 {
        if let Poll::Ready(out) = future.as_mut().poll(&mut cx) {
            return out;
        }
    }
    panic!("the future did not complete: it waits on something a test cannot provide");
}

/// A PNG signature and four bytes (base64 `iVBORw0KGgowMTIz`).
pub const PNG: &[u8] = b"\x89PNG\r\n\x1a\n0123";

/// A JPEG signature and four bytes (base64 `/9j/4GpwZw==`).
pub const JPEG: &[u8] = b"\xff\xd8\xff\xe0jpg";

/// The PNG fixture as an image part.
pub fn png_part() -> Part {
    Part::image(ImageType::Png, PNG)
}

/// The JPEG fixture as an image part.
pub fn jpeg_part() -> Part {
    Part::image(ImageType::Jpeg, JPEG)
}
