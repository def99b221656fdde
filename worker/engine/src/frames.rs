//! Frames for the model: demo frames from the demo, execution frames rendered by the edge's
//! [`Renderer`] (the engine has no GPU).

use std::sync::Arc;

use pipeline::{FrameRef, FrameSource};
use scene::SceneSpec;
use vlm::{BoxFuture, MaybeSend, MaybeSync};

/// Draws pictures: the edge's GPU (wgpu natively, WebGL2 in a browser, where reading pixels
/// back is asynchronous). Calls come one at a time.
pub trait Renderer: MaybeSend + MaybeSync {
    /// The PNG of `picture`.
    fn png<'a>(&'a self, picture: &'a scene::Scene) -> BoxFuture<'a, Result<Vec<u8>, String>>;
}

/// Demo frames from the demo; execution frames rendered on demand, if a renderer is given.
pub struct Frames<'a> {
    /// The demo whose frames are shown.
    pub demo: &'a demo::Demo,
    /// The scene executions run in.
    pub scene: Option<&'a SceneSpec>,
    /// Renders execution frames; none: they are not available.
    pub renderer: Option<Arc<dyn Renderer + 'a>>,
}

impl FrameSource for Frames<'_> {
    fn png<'a>(
        &'a self,
        frame: FrameRef,
        execution: Option<&'a sim::Execution>,
    ) -> BoxFuture<'a, Option<Vec<u8>>> {
        Box::pin(async move {
            match frame {
                FrameRef::Demo { index, .. } => self.demo.frames.get(index).map(|f| f.png.clone()),
                FrameRef::Execution { sample } => {
                    let (scene, renderer) = (self.scene?, self.renderer.as_ref()?);
                    let s = execution?.samples.get(sample)?;
                    let picture = sim::frame::frame(scene, s, scene.camera.to_camera());
                    renderer.png(&picture).await.ok()
                }
            }
        })
    }
}
