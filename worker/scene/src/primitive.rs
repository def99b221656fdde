//! One drawable object of a scene: a shape, where it is, and its colour.

use serde::{Deserialize, Serialize};

use crate::{pose::Pose, shape::Shape};

/// A shape placed in the world with a colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Primitive {
    /// The geometry, in the shape's own frame.
    pub shape: Shape,
    /// Where the shape's frame is in the world.
    pub world_from_shape: Pose,
    /// The colour as sRGB components in `[0, 1]` (what a colour picker shows); alpha below 1
    /// draws the primitive translucent, after the opaque ones.
    pub color_rgba: [f32; 4],
    /// A name for the object (for example the simulator's body name); it is not drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
}

impl Primitive {
    /// An opaque, unlabelled primitive.
    #[must_use]
    pub fn new(shape: Shape, world_from_shape: Pose, color_rgb: [f32; 3]) -> Primitive {
        let [r, g, b] = color_rgb;
        Primitive { shape, world_from_shape, color_rgba: [r, g, b, 1.0], label: None }
    }

    /// The same primitive with a label.
    #[must_use]
    pub fn with_label(self, label: impl Into<String>) -> Primitive {
        Primitive { label: Some(label.into()), ..self }
    }

    /// Whether the primitive is drawn with blending (alpha below 1).
    #[must_use]
    pub fn is_translucent(&self) -> bool {
        self.color_rgba[3] < 1.0
    }
}
