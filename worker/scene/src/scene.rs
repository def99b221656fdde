//! A drawable scene, what one image is drawn from: primitives, a camera, lights and a
//! background colour.

use serde::{Deserialize, Serialize};

use crate::{camera::Camera, lights::Lights, primitive::Primitive};

/// Everything one image is drawn from. It is plain data (serde-serialisable) so that a
/// simulator or a page can produce it without depending on the GPU code.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The objects to draw.
    pub objects: Vec<Primitive>,
    /// The viewpoint and image size.
    pub camera: Camera,
    /// The lighting.
    #[serde(default)]
    pub lights: Lights,
    /// The colour where nothing is drawn, as sRGB components in `[0, 1]`.
    #[serde(default = "default_background_rgb")]
    pub background_rgb: [f32; 3],
}

fn default_background_rgb() -> [f32; 3] {
    Scene::DEFAULT_BACKGROUND_RGB
}

impl Scene {
    /// A light grey-blue.
    pub const DEFAULT_BACKGROUND_RGB: [f32; 3] = [0.82, 0.86, 0.90];

    /// An empty scene seen by `camera`, with default lights and background.
    #[must_use]
    pub fn new(camera: Camera) -> Scene {
        Scene {
            objects: Vec::new(),
            camera,
            lights: Lights::default(),
            background_rgb: Scene::DEFAULT_BACKGROUND_RGB,
        }
    }
}
