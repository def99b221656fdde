//! What a demo file says about a built-in scene: its articulations (doors) by name.

use scene::{PlaceKind, SceneSpec};

/// The doors of a scene, by their container's name, in the world's door order.
pub fn door_names(scene: &SceneSpec) -> Vec<String> {
    scene
        .places
        .iter()
        .filter(|p| matches!(p.kind, PlaceKind::Container { door: Some(_), .. }))
        .map(|p| p.name.clone())
        .collect()
}
