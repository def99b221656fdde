//! The scene's lighting: one directional key light and an ambient term.

use serde::{Deserialize, Serialize};

use crate::mat4::Vec3;

/// The frame a light direction is given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightFrame {
    /// The camera's frame: x to the right of the image, y up the image, z from the
    /// scene toward the viewer. A light given here moves with the camera, which makes
    /// the default independent of the world's up axis.
    #[default]
    Camera,
    /// The world frame.
    World,
}

/// Lambert lighting: `colour * (ambient + key * max(0, n · toward_key))`, computed in
/// linear RGB.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Lights {
    /// The direction from the scene toward the key light (any length but zero), in
    /// `key_frame`.
    pub toward_key: Vec3,
    /// The frame `toward_key` is given in.
    pub key_frame: LightFrame,
    /// The key light's linear RGB intensity.
    pub key_rgb: [f32; 3],
    /// The ambient light's linear RGB intensity, added everywhere.
    pub ambient_rgb: [f32; 3],
}

impl Default for Lights {
    /// A key light from above, a little left of and behind the viewer, plus ambient, so a
    /// white surface facing the light comes out almost white and nothing is black.
    fn default() -> Self {
        Lights {
            toward_key: [-0.35, 0.75, 0.55],
            key_frame: LightFrame::Camera,
            key_rgb: [0.75, 0.75, 0.75],
            ambient_rgb: [0.25, 0.25, 0.25],
        }
    }
}
