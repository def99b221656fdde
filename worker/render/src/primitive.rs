//! One drawable object of a scene: a shape, where it is, and its colour.

use serde::{Deserialize, Serialize};

use crate::pose::Pose;

/// The geometry of a primitive, in its own frame (centred on the origin).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Shape {
    /// An axis-aligned box with the given half extents along local x, y and z.
    Box {
        /// Half the size along each local axis, in metres.
        half_extents_m: [f32; 3],
    },
    /// A closed cylinder whose axis is local z.
    Cylinder {
        /// The radius, in metres.
        radius_m: f32,
        /// Half the length along local z, in metres.
        half_height_m: f32,
    },
    /// A sphere.
    Sphere {
        /// The radius, in metres.
        radius_m: f32,
    },
    /// A capsule (a cylinder with hemispherical ends) whose axis is local z; the
    /// hemisphere centres are at `z = ±half_height_m`, so its total length is
    /// `2 * (half_height_m + radius_m)` (the parry/rapier convention).
    Capsule {
        /// The radius, in metres.
        radius_m: f32,
        /// Half the length of the cylindrical part along local z, in metres.
        half_height_m: f32,
    },
}

impl Shape {
    /// Checks that every size is finite and not negative.
    ///
    /// # Errors
    /// A sentence naming the bad size.
    pub fn validate(&self) -> Result<(), String> {
        let sizes: Vec<(&str, f32)> = match *self {
            Shape::Box { half_extents_m } => {
                half_extents_m.iter().map(|h| ("half_extents_m", *h)).collect()
            }
            Shape::Cylinder { radius_m, half_height_m }
            | Shape::Capsule { radius_m, half_height_m } => {
                vec![("radius_m", radius_m), ("half_height_m", half_height_m)]
            }
            Shape::Sphere { radius_m } => vec![("radius_m", radius_m)],
        };
        match sizes.iter().find(|(_, v)| !v.is_finite() || *v < 0.0) {
            Some((name, value)) => Err(format!("{name} is {value}; sizes must be finite and >= 0")),
            None => Ok(()),
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_serialise_with_a_kind_tag() {
        let shape = Shape::Sphere { radius_m: 0.5 };
        let json = serde_json::to_string(&shape).unwrap();
        assert_eq!(json, r#"{"kind":"sphere","radius_m":0.5}"#);
        let back: Shape = serde_json::from_str(&json).unwrap();
        assert_eq!(back, shape);
    }

    #[test]
    fn negative_and_nan_sizes_are_rejected() {
        assert!(Shape::Sphere { radius_m: -1.0 }.validate().is_err());
        assert!(Shape::Box { half_extents_m: [1.0, f32::NAN, 1.0] }.validate().is_err());
        assert!(Shape::Capsule { radius_m: 0.0, half_height_m: 0.0 }.validate().is_ok());
    }
}
