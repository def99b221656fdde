//! `pddl-art render TASK|DEMO --frame K --out PNG`: one picture of a task's expert execution
//! (rendered headless with wgpu), or one frame of a demo.

use std::path::Path;

use render::{RenderError, Renderer};
use scene::{Camera, SceneSpec};
use sim::Sample;

use crate::exit;
use crate::output::{errln, outln};
use crate::sim_inputs;

/// A headless renderer for one scene's camera.
pub struct Frames<'a> {
    renderer: Renderer,
    scene: &'a SceneSpec,
    camera: Camera,
}

impl<'a> Frames<'a> {
    /// A renderer for `scene`, or the exit code after saying why there is none.
    pub fn new(scene: &'a SceneSpec) -> Result<Frames<'a>, u8> {
        let renderer = Renderer::new_headless().map_err(|e| render_error(&e))?;
        Ok(Frames { renderer, scene, camera: scene.camera.to_camera() })
    }

    /// The PNG of the world in state `sample`.
    pub fn png(&mut self, sample: &Sample) -> Result<Vec<u8>, RenderError> {
        let picture = sim::frame::frame(self.scene, sample, self.camera);
        self.renderer.render(&picture)?.to_png()
    }
}

/// Prints why rendering failed and returns the exit code.
pub fn render_error(e: &RenderError) -> u8 {
    errln!("error: cannot render: {e}");
    if matches!(e, RenderError::NoAdapter { .. }) {
        errln!(
            "hint: without a GPU, install Mesa's software Vulkan: apt-get install mesa-vulkan-drivers"
        );
    }
    exit::RENDER_FAILED
}

/// `pddl-art render`.
pub fn run(source: &str, frame: usize, out: &Path) -> u8 {
    let as_path = Path::new(source);
    let png = if grading::builtin_task(source).is_ok() || !as_path.exists() {
        let task = match sim_inputs::task(source) {
            Ok(t) => t,
            Err(code) => {
                errln!(
                    "(`{source}` is neither a built-in task nor an existing demo folder or zip)"
                );
                return code;
            }
        };
        let steps = match task.expert_steps() {
            Ok(s) => s,
            Err(e) => {
                errln!("error: {e}");
                return exit::INTERNAL;
            }
        };
        let run = match task.scenario.execute(&steps) {
            Ok(r) => r,
            Err(e) => {
                errln!("error: the simulation failed (a bug in pddl-art): {e}");
                return exit::INTERNAL;
            }
        };
        let Some(sample) = run.samples.get(frame) else {
            errln!(
                "error: --frame {frame} is past the end: the expert execution of `{source}` has samples 0..={} (30 per second)",
                run.samples.len().saturating_sub(1)
            );
            return exit::USAGE;
        };
        let mut frames = match Frames::new(&task.scenario.scene) {
            Ok(f) => f,
            Err(code) => return code,
        };
        match frames.png(sample) {
            Ok(p) => p,
            Err(e) => return render_error(&e),
        }
    } else {
        let demo = match sim_inputs::demo(as_path) {
            Ok(d) => d.demo,
            Err(code) => return code,
        };
        let Some(f) = demo.frames.get(frame) else {
            errln!(
                "error: --frame {frame} is past the end: the demo has frames 0..={}",
                demo.frames.len().saturating_sub(1)
            );
            return exit::USAGE;
        };
        f.png.clone()
    };
    if let Err(e) = std::fs::write(out, &png) {
        errln!("error: cannot write `{}`: {e}", out.display());
        return exit::INPUT_IO;
    }
    outln!("wrote {} ({} bytes)", out.display(), png.len());
    exit::OK
}
