//! The geometry of a part or primitive: a box, cylinder, sphere or capsule in its own frame.

use serde::{Deserialize, Serialize};

/// The geometry of a primitive, in its own frame (centred on the origin). Serialised with a
/// `kind` tag: `{"kind": "box", "half_extents_m": [0.1, 0.1, 0.1]}`.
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
        let back: Shape =
            serde_json::from_str(r#"{ "kind": "box", "half_extents_m": [3, 0.5, 0.02] }"#).unwrap();
        assert_eq!(back, Shape::Box { half_extents_m: [3.0, 0.5, 0.02] });
    }

    #[test]
    fn negative_and_nan_sizes_are_rejected() {
        assert!(Shape::Sphere { radius_m: -1.0 }.validate().is_err());
        assert!(Shape::Box { half_extents_m: [1.0, f32::NAN, 1.0] }.validate().is_err());
        assert!(Shape::Capsule { radius_m: 0.0, half_height_m: 0.0 }.validate().is_ok());
    }
}
