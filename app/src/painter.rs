//! The worker's pictures: a frame a model is shown, asked for as a scene
//! ([`protocol::FromWorker::Render`]) because the worker has no GPU, drawn here offscreen
//! with the page's renderer (WebGL2 on an `OffscreenCanvas`, apart from the 3D view's
//! canvas) and sent back as a PNG ([`ToWorker::Rendered`]), one at a time, in the order
//! asked.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use protocol::{Picture, ToWorker};

/// Draws the worker's pictures; `answer` sends each result.
pub struct Painter {
    answer: Rc<dyn Fn(ToWorker)>,
    inner: Rc<RefCell<Inner>>,
}

#[derive(Default)]
struct Inner {
    queue: VecDeque<(u64, scene::Scene)>,
    /// A drawing loop is running (it takes the queue until it is empty).
    busy: bool,
    #[cfg(target_arch = "wasm32")]
    renderer: Option<render::Renderer>,
}

impl Painter {
    /// A painter whose pictures go out through `answer`.
    pub fn new(answer: Rc<dyn Fn(ToWorker)>) -> Painter {
        Painter { answer, inner: Rc::default() }
    }

    /// Draws `scene` for request `request` (after those asked before it).
    pub fn paint(&self, request: u64, scene: scene::Scene) {
        let start = {
            let mut inner = self.inner.borrow_mut();
            inner.queue.push_back((request, scene));
            !std::mem::replace(&mut inner.busy, true)
        };
        if start {
            let (inner, answer) = (self.inner.clone(), self.answer.clone());
            drain(inner, answer);
        }
    }

    /// Refuses request `request` (its run is not the page's any more).
    pub fn refuse(&self, request: u64, reason: &str) {
        (self.answer)(ToWorker::Rendered {
            request,
            picture: Picture::Failed { reason: reason.to_owned() },
        });
    }
}

#[cfg(target_arch = "wasm32")]
fn drain(inner: Rc<RefCell<Inner>>, answer: Rc<dyn Fn(ToWorker)>) {
    wasm_bindgen_futures::spawn_local(async move {
        // The renderer is taken out while drawing, so that nothing borrows across an await.
        let mut renderer = inner.borrow_mut().renderer.take();
        loop {
            let Some((request, scene)) = inner.borrow_mut().queue.pop_front() else { break };
            if renderer.is_none() {
                match render::Renderer::new_headless_async().await {
                    Ok(r) => renderer = Some(r),
                    Err(e) => {
                        let reason = format!("no renderer for the model's frames: {e}");
                        answer(ToWorker::Rendered { request, picture: Picture::Failed { reason } });
                        continue;
                    }
                }
            }
            let Some(r) = renderer.as_mut() else { continue };
            let picture = match r.render_async(&scene).await.and_then(|image| image.to_png()) {
                Ok(bytes) => Picture::Png { bytes },
                Err(e) => Picture::Failed { reason: e.to_string() },
            };
            answer(ToWorker::Rendered { request, picture });
        }
        let mut state = inner.borrow_mut();
        state.renderer = renderer;
        state.busy = false;
    });
}

/// Natively the page only compiles and runs its tests: there is no GPU to draw with.
#[cfg(not(target_arch = "wasm32"))]
fn drain(inner: Rc<RefCell<Inner>>, answer: Rc<dyn Fn(ToWorker)>) {
    loop {
        let Some((request, _)) = inner.borrow_mut().queue.pop_front() else { break };
        let reason = "this build of the page has no renderer".to_owned();
        answer(ToWorker::Rendered { request, picture: Picture::Failed { reason } });
    }
    inner.borrow_mut().busy = false;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_request_is_answered_in_order() {
        let sent = Rc::new(RefCell::new(Vec::new()));
        let log = sent.clone();
        let painter = Painter::new(Rc::new(move |m| log.borrow_mut().push(m)));
        let scene = scene::Scene {
            objects: Vec::new(),
            camera: scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 8, 8),
            lights: scene::Lights::default(),
            background_rgb: [1.0; 3],
        };
        painter.paint(4, scene.clone());
        painter.paint(5, scene);
        painter.refuse(6, "not followed");
        let requests: Vec<u64> = sent
            .borrow()
            .iter()
            .map(|m| match m {
                ToWorker::Rendered { request, picture: Picture::Failed { .. } } => *request,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(requests, [4, 5, 6]);
    }
}
