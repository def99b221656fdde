//! Pictures drawn by the page. The worker has no GPU (and links no renderer): a frame a model
//! is shown travels to the page as a scene ([`FromWorker::Render`]) and comes back as a PNG
//! ([`protocol::ToWorker::Rendered`]); the run awaits it as the engine's [`Renderer`].

use std::collections::BTreeMap;
use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex, PoisonError};
use std::task::{Context, Poll, Waker};

use engine::Renderer;
use protocol::{FromWorker, Picture};
use vlm::BoxFuture;

use crate::session::Post;

/// The pictures asked of the page and not yet answered, shared by a session and its runs.
#[derive(Clone, Default)]
pub struct Pictures {
    inner: Arc<Mutex<Waiting>>,
}

#[derive(Default)]
struct Waiting {
    next: u64,
    requests: BTreeMap<u64, Request>,
}

struct Request {
    run: u64,
    answer: Option<Result<Vec<u8>, String>>,
    waker: Option<Waker>,
}

impl Pictures {
    fn lock(&self) -> std::sync::MutexGuard<'_, Waiting> {
        // A panic while holding the lock leaves plain data behind: keep using it.
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The page's answer to `request`; false when no such picture is awaited (answered
    /// already, or its run has ended).
    pub fn answer(&self, request: u64, picture: Picture) -> bool {
        let answer = match picture {
            Picture::Png { bytes } if bytes.starts_with(b"\x89PNG\r\n\x1a\n") => Ok(bytes),
            Picture::Png { .. } => Err("the page's picture is not a PNG".to_owned()),
            Picture::Failed { reason } => Err(format!("the page could not render it: {reason}")),
        };
        let mut waiting = self.lock();
        let Some(r) = waiting.requests.get_mut(&request).filter(|r| r.answer.is_none()) else {
            return false;
        };
        r.answer = Some(answer);
        if let Some(waker) = r.waker.take() {
            waker.wake();
        }
        true
    }

    /// Ends every picture `run` awaits with `reason` (the run was cancelled: the page may
    /// never answer).
    pub fn abandon(&self, run: u64, reason: &str) {
        let mut waiting = self.lock();
        for r in waiting.requests.values_mut().filter(|r| r.run == run && r.answer.is_none()) {
            r.answer = Some(Err(reason.to_owned()));
            if let Some(waker) = r.waker.take() {
                waker.wake();
            }
        }
    }

    /// The number of pictures awaited.
    pub fn awaited(&self) -> usize {
        self.lock().requests.len()
    }

    /// The renderer of `run`, which asks the page through `post`.
    pub fn renderer(&self, run: u64, post: Post) -> PageRenderer {
        PageRenderer { pictures: self.clone(), run, post }
    }
}

/// The engine's renderer in a Web Worker: each picture is drawn by the page.
pub struct PageRenderer {
    pictures: Pictures,
    run: u64,
    post: Post,
}

impl Renderer for PageRenderer {
    fn png<'a>(&'a self, picture: &'a scene::Scene) -> BoxFuture<'a, Result<Vec<u8>, String>> {
        let request = {
            let mut waiting = self.pictures.lock();
            let request = waiting.next;
            waiting.next += 1;
            waiting.requests.insert(request, Request { run: self.run, answer: None, waker: None });
            request
        };
        (self.post)(FromWorker::Render {
            run: self.run,
            request,
            scene: Box::new(picture.clone()),
        });
        Box::pin(Answer { pictures: self.pictures.clone(), request })
    }
}

/// The page's answer to one request, when it comes.
struct Answer {
    pictures: Pictures,
    request: u64,
}

impl Future for Answer {
    type Output = Result<Vec<u8>, String>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let mut waiting = self.pictures.lock();
        let Some(r) = waiting.requests.get_mut(&self.request) else {
            return Poll::Ready(Err("the picture was answered already".to_owned()));
        };
        match r.answer.take() {
            Some(answer) => {
                waiting.requests.remove(&self.request);
                Poll::Ready(answer)
            }
            None => {
                r.waker = Some(cx.waker().clone());
                Poll::Pending
            }
        }
    }
}

impl Drop for Answer {
    fn drop(&mut self) {
        // An abandoned wait (its run dropped) asks for nothing more.
        self.pictures.lock().requests.remove(&self.request);
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use std::sync::Mutex;

    use super::*;

    const PNG: &[u8] = b"\x89PNG\r\n\x1a\nrest";

    fn empty_scene() -> scene::Scene {
        scene::Scene {
            objects: Vec::new(),
            camera: scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48),
            lights: scene::Lights::default(),
            background_rgb: [1.0; 3],
        }
    }

    #[test]
    fn a_picture_is_asked_of_the_page_and_awaited_until_it_answers() {
        let posted = Arc::new(Mutex::new(Vec::new()));
        let log = posted.clone();
        let post: Post = Arc::new(move |m| log.lock().unwrap().push(m));
        let pictures = Pictures::default();
        let renderer = pictures.renderer(7, post);
        let scene = empty_scene();
        let mut first = renderer.png(&scene);
        let mut second = renderer.png(&scene);
        let mut cx = Context::from_waker(Waker::noop());
        assert!(first.as_mut().poll(&mut cx).is_pending());
        let requests: Vec<(u64, u64)> = posted
            .lock()
            .unwrap()
            .iter()
            .map(|m| match m {
                FromWorker::Render { run, request, .. } => (*run, *request),
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(requests, [(7, 0), (7, 1)]);
        // Answers in any order; a second answer, or one for nothing asked, is not taken.
        assert!(pictures.answer(1, Picture::Failed { reason: "no WebGL2".into() }));
        assert!(!pictures.answer(1, Picture::Png { bytes: PNG.to_vec() }));
        assert!(!pictures.answer(9, Picture::Png { bytes: PNG.to_vec() }));
        assert!(first.as_mut().poll(&mut cx).is_pending());
        assert!(pictures.answer(0, Picture::Png { bytes: PNG.to_vec() }));
        assert_eq!(first.as_mut().poll(&mut cx), Poll::Ready(Ok(PNG.to_vec())));
        let Poll::Ready(Err(reason)) = second.as_mut().poll(&mut cx) else { panic!() };
        assert_eq!(reason, "the page could not render it: no WebGL2");
        assert_eq!(pictures.awaited(), 0);
    }

    #[test]
    fn a_picture_that_is_not_a_png_or_never_comes_ends_in_words() {
        let post: Post = Arc::new(|_| {});
        let pictures = Pictures::default();
        let renderer = pictures.renderer(3, post.clone());
        let other = pictures.renderer(4, post);
        let scene = empty_scene();
        let mut cx = Context::from_waker(Waker::noop());
        let mut garbage = renderer.png(&scene);
        assert!(garbage.as_mut().poll(&mut cx).is_pending());
        assert!(pictures.answer(0, Picture::Png { bytes: b"GIF89a".to_vec() }));
        let Poll::Ready(Err(reason)) = garbage.as_mut().poll(&mut cx) else { panic!() };
        assert!(reason.contains("not a PNG"), "{reason}");
        let mut cancelled = renderer.png(&scene);
        let mut kept = other.png(&scene);
        assert!(cancelled.as_mut().poll(&mut cx).is_pending());
        pictures.abandon(3, "the run was cancelled");
        assert_eq!(
            cancelled.as_mut().poll(&mut cx),
            Poll::Ready(Err("the run was cancelled".into()))
        );
        assert!(kept.as_mut().poll(&mut cx).is_pending(), "another run's picture is still awaited");
        drop(kept);
        assert_eq!(pictures.awaited(), 0, "a dropped wait asks for nothing more");
    }
}
