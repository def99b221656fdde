//! A whole scene file: fixtures (static bodies), objects (movable rigid bodies), places
//! (tubes, threaded mounts, surfaces, containers with hinged doors, work areas), the oil, the
//! camera; reading and validating its JSON.

use serde::{Deserialize, Serialize};

use crate::{
    camera::CameraSpec,
    error::SceneError,
    fixture::FixtureSpec,
    object::ObjectSpec,
    oil::OilSpec,
    place::{PlaceKind, PlaceSpec},
    pose_spec::PoseSpec,
};

/// Where held objects are inspected (in front of the camera).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InspectZone {
    /// Centre, metres.
    pub center_m: [f32; 3],
    /// Radius, metres.
    pub radius_m: f32,
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneSpec {
    /// Its name.
    pub name: String,
    /// What it shows, in words.
    pub description: String,
    /// Static bodies.
    pub fixtures: Vec<FixtureSpec>,
    /// Movable objects.
    pub objects: Vec<ObjectSpec>,
    /// Named places.
    pub places: Vec<PlaceSpec>,
    /// Where held objects are inspected.
    #[serde(default)]
    pub inspect_zone: Option<InspectZone>,
    /// The gripper's initial tool pose.
    pub home: PoseSpec,
    /// Oil in the engine, if the scene has one.
    #[serde(default)]
    pub oil: Option<OilSpec>,
    /// The camera demonstrations are recorded with.
    pub camera: CameraSpec,
    /// The height the gripper travels at between places (above everything a held object
    /// could hit), metres; none means straight lines.
    #[serde(default)]
    pub travel_z_m: Option<f32>,
}

impl SceneSpec {
    /// Reads and validates a scene file's text.
    pub fn from_json(name: &str, text: &str) -> Result<SceneSpec, SceneError> {
        let scene: SceneSpec = serde_json::from_str(text)
            .map_err(|e| SceneError::Json { name: name.to_string(), message: e.to_string() })?;
        scene.validate()?;
        Ok(scene)
    }

    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid { scene: self.name.clone(), message }
    }

    /// Checks names and references.
    pub fn validate(&self) -> Result<(), SceneError> {
        let mut names: Vec<&str> = Vec::new();
        for n in self
            .fixtures
            .iter()
            .map(|f| f.name.as_str())
            .chain(self.objects.iter().map(|o| o.name.as_str()))
        {
            if names.contains(&n) {
                return Err(self.invalid(format!("`{n}` is declared twice")));
            }
            names.push(n);
        }
        for p in &self.places {
            if self.places.iter().filter(|q| q.name == p.name).count() > 1 {
                return Err(self.invalid(format!("place `{}` is declared twice", p.name)));
            }
            let fixture = match &p.kind {
                PlaceKind::Tube { fixture, .. }
                | PlaceKind::Thread { fixture, .. }
                | PlaceKind::Surface { fixture, .. }
                | PlaceKind::Container { fixture, .. } => Some(fixture),
                PlaceKind::Area { .. } => None,
            };
            if let Some(f) = fixture
                && !self.fixtures.iter().any(|x| &x.name == f)
            {
                return Err(self.invalid(format!("place `{}` names unknown fixture `{f}`", p.name)));
            }
            if let PlaceKind::Tube { accepts, .. } | PlaceKind::Thread { accepts, .. } = &p.kind {
                for a in accepts {
                    if !self.objects.iter().any(|o| &o.name == a) {
                        return Err(self
                            .invalid(format!("place `{}` accepts unknown object `{a}`", p.name)));
                    }
                }
            }
        }
        for o in &self.objects {
            if !(o.mass_kg.is_finite() && o.mass_kg > 0.0) {
                return Err(self.invalid(format!("object `{}` needs a positive mass", o.name)));
            }
            if o.parts.is_empty() {
                return Err(self.invalid(format!("object `{}` has no parts", o.name)));
            }
            if let Some(m) = &o.mounted_on {
                let ok = self.places.iter().any(|p| {
                    &p.name == m
                        && matches!(&p.kind, PlaceKind::Tube { accepts, .. } | PlaceKind::Thread { accepts, .. } if accepts.contains(&o.name))
                });
                if !ok {
                    return Err(self.invalid(format!(
                        "object `{}` is mounted on `{m}`, which is not a tube or thread that accepts it",
                        o.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// The place called `name`.
    pub fn place(&self, name: &str) -> Option<&PlaceSpec> {
        self.places.iter().find(|p| p.name == name)
    }

    /// The index of the object called `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"{
      "name": "bench", "description": "a table and a cup",
      "fixtures": [ { "name": "table", "pose": { "xyz_m": [0, 0, 0.4] },
        "parts": [ { "shape": { "kind": "box", "half_extents_m": [0.5, 0.4, 0.02] }, "color": [0.6, 0.5, 0.4, 1] } ] } ],
      "objects": [ { "name": "cup", "kind": "item", "mass_kg": 0.2, "pose": { "xyz_m": [0, 0, 0.47] },
        "parts": [ { "shape": { "kind": "cylinder", "radius_m": 0.04, "half_height_m": 0.05 }, "color": [1, 1, 1, 1] } ],
        "grasp": { "xyz_m": [0, 0, 0], "rpy_rad": [3.14159265, 0, 0] } } ],
      "places": [ { "name": "top", "surface": { "fixture": "table", "center_m": [0, 0], "half_extents_m": [0.5, 0.4], "top_z_m": 0.42 } } ],
      "home": { "xyz_m": [0, 0, 1] },
      "camera": { "eye_m": [1, -1, 1], "target_m": [0, 0, 0.4], "fov_y_rad": 0.8, "width_px": 64, "height_px": 48 }
    }"#;

    #[test]
    fn a_scene_file_is_read_with_its_parts_and_places() {
        let scene = SceneSpec::from_json("bench", SCENE).unwrap();
        assert_eq!(
            scene.objects[0].parts[0].shape,
            crate::Shape::Cylinder { radius_m: 0.04, half_height_m: 0.05 }
        );
        assert_eq!(scene.fixtures[0].parts[0].pose, PoseSpec::default());
        assert!(matches!(scene.place("top").unwrap().kind, PlaceKind::Surface { .. }));
        assert_eq!(scene.object_index("cup"), Some(0));
    }

    #[test]
    fn bad_scenes_are_errors_in_words() {
        let e = SceneSpec::from_json("x", "{").unwrap_err().to_string();
        assert!(e.starts_with("scene `x` is not valid JSON for a scene: "), "{e}");
        let text = SCENE.replace(r#""fixture": "table""#, r#""fixture": "shelf""#);
        let e = SceneSpec::from_json("bench", &text).unwrap_err();
        assert_eq!(e.to_string(), "scene `bench`: place `top` names unknown fixture `shelf`");
        let text = SCENE.replace(r#""mass_kg": 0.2"#, r#""mass_kg": 0"#);
        let e = SceneSpec::from_json("bench", &text).unwrap_err();
        assert_eq!(e.to_string(), "scene `bench`: object `cup` needs a positive mass");
    }
}
