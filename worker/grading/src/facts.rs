//! Facts about a simulated state, computed from the scene's geometry and the mechanisms'
//! state: what success criteria are made of. Ground truth, for grading only: the pipeline
//! and its providers never see them.
//!
//! A fact is written `name arg ...`, e.g. `in_tube dipstick dipstick_tube`.

use scene::{PlaceKind, SceneSpec};
use sim::geometry::vec3;
use sim::math::Vector;
use sim::sample::{Sample, from_pose7};

/// Why a fact cannot be evaluated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("fact `{fact}`: {message}")]
pub struct FactError {
    /// The fact as written.
    pub fact: String,
    /// What is wrong with it.
    pub message: String,
}

/// The facts this module knows, with their argument counts and meaning.
pub const FACTS: &[(&str, usize, &str)] = &[
    ("holding", 1, "the gripper holds the object"),
    ("hand_empty", 0, "the gripper holds nothing"),
    ("in_tube", 2, "the object is inserted in the tube"),
    ("out_of", 2, "the object is not in the tube"),
    ("fastened", 2, "the part is screwed on the mount"),
    ("free", 1, "nothing is fastened on or inserted in the mount"),
    ("on", 2, "the object rests on the surface"),
    ("inside", 2, "the object is inside the container"),
    ("open", 1, "the container's door is open"),
    ("closed", 1, "the container's door is closed"),
    ("away", 2, "the object is outside the area"),
    ("inspecting", 1, "the object is held in the inspection zone"),
    ("oil_full", 0, "the engine's oil is at the full level"),
    ("spilled", 0, "more than 10 ml of oil was spilled outside the engine"),
];

fn err(fact: &str, message: impl Into<String>) -> FactError {
    FactError { fact: fact.to_string(), message: message.into() }
}

/// Evaluates one fact on one state.
pub fn holds(scene: &SceneSpec, s: &Sample, fact: &str) -> Result<bool, FactError> {
    let words: Vec<&str> = fact.split_whitespace().collect();
    let Some((&name, args)) = words.split_first() else { return Err(err(fact, "empty fact")) };
    let Some(&(_, arity, _)) = FACTS.iter().find(|(n, _, _)| *n == name) else {
        let names: Vec<&str> = FACTS.iter().map(|(n, _, _)| *n).collect();
        return Err(err(fact, format!("unknown fact (known: {})", names.join(", "))));
    };
    if args.len() != arity {
        return Err(err(fact, format!("takes {arity} arguments")));
    }
    if s.objects.len() != scene.objects.len() || s.mounts.len() != scene.objects.len() {
        return Err(err(
            fact,
            format!(
                "the state has {} objects but scene `{}` has {}",
                s.objects.len(),
                scene.name,
                scene.objects.len()
            ),
        ));
    }
    let obj = |n: &str| scene.object_index(n).ok_or_else(|| err(fact, format!("no object `{n}`")));
    let place = |n: &str| {
        scene
            .places
            .iter()
            .position(|p| p.name == n)
            .ok_or_else(|| err(fact, format!("no place `{n}`")))
    };
    let pos = |i: usize| from_pose7(&s.objects[i]).translation;
    Ok(match name {
        "holding" => s.held == Some(obj(args[0])? as u16),
        "hand_empty" => s.held.is_none() && s.held_door.is_none(),
        "in_tube" | "fastened" => s.mounts[obj(args[0])?] == Some(place(args[1])? as u16),
        "out_of" => s.mounts[obj(args[0])?] != Some(place(args[1])? as u16),
        "free" => {
            let p = place(args[0])? as u16;
            !s.mounts.contains(&Some(p))
        }
        "on" => {
            let i = obj(args[0])?;
            let p = place(args[1])?;
            let PlaceKind::Surface { center_m, half_extents_m, top_z_m, .. } =
                &scene.places[p].kind
            else {
                return Err(err(fact, format!("`{}` is not a surface", args[1])));
            };
            let q = pos(i);
            s.held != Some(i as u16)
                && (q.x - center_m[0]).abs() <= half_extents_m[0] + 0.03
                && (q.y - center_m[1]).abs() <= half_extents_m[1] + 0.03
                && q.z >= *top_z_m
                && q.z <= top_z_m + 0.25
        }
        "inside" => {
            let i = obj(args[0])?;
            let p = place(args[1])?;
            let PlaceKind::Container { interior_center_m, interior_half_extents_m, .. } =
                &scene.places[p].kind
            else {
                return Err(err(fact, format!("`{}` is not a container", args[1])));
            };
            let d = (pos(i) - vec3(*interior_center_m)).abs();
            let h = vec3(*interior_half_extents_m);
            s.held != Some(i as u16) && d.x <= h.x && d.y <= h.y && d.z <= h.z
        }
        "open" | "closed" => {
            let p = place(args[0])?;
            let Some(PlaceKind::Container { door: Some(door), .. }) =
                scene.places.get(p).map(|x| &x.kind)
            else {
                return Err(err(fact, format!("`{}` has no door", args[0])));
            };
            let d = door_index(scene, p).ok_or_else(|| err(fact, "door missing"))?;
            let a = s.doors.get(d).copied().unwrap_or(0.0).abs();
            if name == "open" { a >= 0.8 * door.open_angle_rad.abs() } else { a <= 0.1 }
        }
        "away" => {
            let i = obj(args[0])?;
            let p = place(args[1])?;
            let PlaceKind::Area { center_m, radius_m } = &scene.places[p].kind else {
                return Err(err(fact, format!("`{}` is not an area", args[1])));
            };
            (pos(i) - vec3(*center_m)).length() > *radius_m
        }
        "inspecting" => {
            let i = obj(args[0])?;
            let Some(zone) = scene.inspect_zone else { return Ok(false) };
            let tcp = Vector::new(s.tcp[0], s.tcp[1], s.tcp[2]);
            s.held == Some(i as u16)
                && s.mounts[i].is_none()
                && (tcp - vec3(zone.center_m)).length() <= zone.radius_m
        }
        "oil_full" => scene.oil.is_some_and(|o| s.engine_oil_l >= o.full_l - 1e-3),
        "spilled" => s.spilled_oil_l > 0.01,
        _ => false,
    })
}

/// The index among the world's doors of container place `p` (doors are built in place
/// order).
pub fn door_index(scene: &SceneSpec, p: usize) -> Option<usize> {
    if !matches!(scene.places.get(p)?.kind, PlaceKind::Container { door: Some(_), .. }) {
        return None;
    }
    Some(
        scene.places[..p]
            .iter()
            .filter(|q| matches!(q.kind, PlaceKind::Container { door: Some(_), .. }))
            .count(),
    )
}
