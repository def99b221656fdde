//! Places learned from the demonstration's trajectory alone, for a vocabulary that never
//! reads the scene's internal geometry: where the steps that name a place leave things
//! (`rests_at`), and each door as the gripper showed it (its angle at rest, how far it
//! turns, its hinge fitted to the handle's arc, and the space the closed door shuts).
//!
//! What is learned from one demonstration is then applied to any trajectory (the demo's,
//! an execution's), so both are judged by the same vocabulary.

use std::collections::BTreeMap;

use demo::format::TrajectoryPoint;
use demo::{Annotations, Demo};

use crate::entity::{DoorGeometry, Universe, handle_position};
use crate::error::InduceError;
use crate::geometry::{
    V3, add, axis_angle, conjugate, cross, dist, dot, norm, rotate, scale, sub, unit,
};
use crate::steps::{Occurrence, occurrences, step_names};
use crate::tracker::{Tracks, track};
use crate::vocabulary::{GRIPPER_CLOSED_BELOW, GRIPPER_OPEN_ABOVE};

/// `rests_at`: how close to where a step left the same object it must be, metres (the
/// demo's sensor noise is under a millimetre; a thread's travel is several).
pub const REST_EXACT_M: f64 = 0.005;
/// `rests_at`: the margin around the box of the positions where a place's steps released
/// things, metres.
pub const REST_MARGIN_M: f64 = 0.03;
/// `rests_at`: released positions at least this far apart make a box (a surface holds
/// things at several spots); closer ones are one spot, metres.
pub const REST_SPREAD_M: f64 = 0.02;
/// An object counts as resting at a step's start when it moved less than this over the
/// [`STILL_SAMPLES`] samples before it, metres.
pub const STILL_M: f64 = 0.003;
/// See [`STILL_M`].
pub const STILL_SAMPLES: usize = 5;
/// A door counts as opened by the gripper when it turns at least this far while the
/// gripper is closed on no object, radians.
pub const DOOR_TURN_RAD: f64 = 0.2;
/// The space a closed door shuts reaches this far beyond its width (the handle sits short
/// of the free edge), metres.
pub const DOOR_EDGE_M: f64 = 0.1;
/// ...and this far above and below the handle, metres (a door's height is not in the
/// trajectory).
pub const DOOR_HEIGHT_M: f64 = 0.7;

/// An oriented box.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Box3 {
    /// Its centre, metres.
    pub center: V3,
    /// Its axes (unit, orthogonal).
    pub axes: [V3; 3],
    /// Its half extents along the axes, metres.
    pub half: V3,
}

impl Box3 {
    /// An axis-aligned box.
    pub(crate) fn aligned(center: V3, half: V3) -> Box3 {
        Box3 { center, axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], half }
    }

    /// Whether `p` is inside (or on the boundary).
    pub(crate) fn contains(&self, p: V3) -> bool {
        let d = sub(p, self.center);
        (0..3).all(|a| dot(d, self.axes[a]).abs() <= self.half[a])
    }
}

/// Where the steps that name one place leave things.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Rests {
    /// The place's track, when it is a tracked object (positions are then in its frame).
    pub frame: Option<String>,
    /// The positions where steps naming the place left things (or found them resting).
    pub spots: Vec<V3>,
    /// The box around the positions where such steps released things (with
    /// [`REST_MARGIN_M`]), when they are spread over several spots.
    pub spread: Option<(V3, V3)>,
}

impl Rests {
    /// Whether an object at `rel` (in the place's frame) rests there; `held` says whether
    /// the gripper holds it.
    pub(crate) fn holds(&self, rel: V3, held: bool) -> bool {
        let exact = self.spots.iter().any(|p| dist(*p, rel) <= REST_EXACT_M);
        let spread = !held
            && self
                .spread
                .is_some_and(|(lo, hi)| (0..3).all(|a| (lo[a]..=hi[a]).contains(&rel[a])));
        exact || spread
    }
}

/// A door as the gripper showed it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LearnedDoor {
    /// Its angle at the first sample (closed), radians.
    pub closed_rad: f64,
    /// The farthest it turns from there in the demonstration, radians.
    pub excursion_rad: f64,
    /// Its hinge and handle, fitted to where the gripper held it, when it did.
    pub geometry: Option<DoorGeometry>,
    /// The space the closed door shuts, when the hinge is known.
    pub interior: Option<Box3>,
}

/// What a demonstration shows of its places, learned from its trajectory and its steps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LearnedPlaces {
    /// Per place (entity name, lower case).
    pub(crate) rests: BTreeMap<String, Rests>,
    /// Per articulation (its trajectory name).
    pub(crate) doors: BTreeMap<String, LearnedDoor>,
}

impl LearnedPlaces {
    /// The places with learned rests and the doors with a fitted hinge, for a summary.
    pub fn describe(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (name, r) in &self.rests {
            let spots = r.spots.len();
            let spread = if r.spread.is_some() { ", a box of released spots" } else { "" };
            out.push(format!("{name}: {spots} position(s) where its steps left things{spread}"));
        }
        let v = |a: V3| format!("({:.3}, {:.3}, {:.3})", a[0], a[1], a[2]);
        for (name, d) in &self.doors {
            let hinge = match &d.geometry {
                Some(g) => format!(
                    "hinge at {} about {}, handle {} from it",
                    v(g.hinge_m),
                    v(g.axis),
                    v(g.handle_in_door_m)
                ),
                None => "no hinge: the gripper never turned it".into(),
            };
            let shut = d.interior.as_ref().map_or(String::new(), |b| {
                format!("; it shuts the box at {} with half extents {}", v(b.center), v(b.half))
            });
            out.push(format!(
                "door {name}: closed at {:.2} rad, turns up to {:.2} rad, {hinge}{shut}",
                d.closed_rad, d.excursion_rad
            ));
        }
        out
    }
}

/// Learns the places of `demo` from its trajectory and its steps (`annotations`: recognised,
/// or annotated).
pub fn learn_places(demo: &Demo, annotations: &Annotations) -> Result<LearnedPlaces, InduceError> {
    let occurrences = occurrences(demo, annotations)?;
    let names = step_names(annotations);
    let universe = Universe::new(demo, None, &names)?;
    let tracks = track(&demo.trajectory, &universe);
    let trajectory = &demo.trajectory;
    let mut out = LearnedPlaces::default();
    // Per place, the spots where things were not held.
    let mut released: BTreeMap<String, Vec<V3>> = BTreeMap::new();
    for o in &occurrences {
        learn_rests(trajectory, &universe, &tracks, o, &mut out.rests, &mut released);
    }
    for (place, r) in &mut out.rests {
        r.spread = released.get(place).and_then(|spots| spread_box(spots));
    }
    for a in &demo.meta.articulations {
        if let Some(d) = learn_door(trajectory, &tracks, a) {
            out.doors.insert(a.clone(), d);
        }
    }
    Ok(out)
}

/// The box (with [`REST_MARGIN_M`]) around `released`, if they are spread over spots at
/// least [`REST_SPREAD_M`] apart.
fn spread_box(released: &[V3]) -> Option<(V3, V3)> {
    let first = released.first()?;
    if !released.iter().any(|p| dist(*p, *first) >= REST_SPREAD_M) {
        return None;
    }
    let mut lo = *first;
    let mut hi = *first;
    for p in released {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    Some((lo.map(|x| x - REST_MARGIN_M), hi.map(|x| x + REST_MARGIN_M)))
}

fn position(p: &TrajectoryPoint, track: &str) -> Option<V3> {
    p.objects.get(track).map(|r| r.xyz_m).filter(|x| x.iter().all(|v| v.is_finite()))
}

/// `track`'s position at sample `k` in the frame of `frame` (the world when `None`).
pub(crate) fn relative(p: &TrajectoryPoint, track: &str, frame: Option<&str>) -> Option<V3> {
    let at = position(p, track)?;
    match frame {
        None => Some(at),
        Some(f) => {
            let r = p.objects.get(f)?;
            let rel = rotate(conjugate(r.xyzw), sub(at, r.xyz_m));
            rel.iter().all(|v| v.is_finite()).then_some(rel)
        }
    }
}

fn still(trajectory: &[TrajectoryPoint], track: &str, k: usize) -> bool {
    let Some(here) = trajectory.get(k).and_then(|p| position(p, track)) else { return false };
    trajectory[k.saturating_sub(STILL_SAMPLES)..=k]
        .iter()
        .all(|p| position(p, track).is_some_and(|q| dist(q, here) < STILL_M))
}

/// Where step `o` leaves (or, not held, finds) each tracked object it names, relative to
/// each other thing it names.
fn learn_rests(
    trajectory: &[TrajectoryPoint],
    universe: &Universe,
    tracks: &Tracks,
    o: &Occurrence,
    rests: &mut BTreeMap<String, Rests>,
    released: &mut BTreeMap<String, Vec<V3>>,
) {
    let track_of = |name: &str| universe.tracks.iter().find(|t| t.eq_ignore_ascii_case(name));
    for object in &o.args {
        let Some(object_track) = track_of(object) else { continue };
        let ti = universe.tracks.iter().position(|t| t == object_track);
        for place in o.args.iter().filter(|p| *p != object) {
            let frame = track_of(place).cloned();
            for (k, at_end) in [(o.start, false), (o.end, true)] {
                let held = ti.is_some() && tracks.held.get(k).copied().flatten() == ti;
                // A step's start shows where it found the object only if it rests there.
                if !at_end && (held || !still(trajectory, object_track, k)) {
                    continue;
                }
                let Some(rel) =
                    trajectory.get(k).and_then(|p| relative(p, object_track, frame.as_deref()))
                else {
                    continue;
                };
                let r = rests.entry(place.clone()).or_insert_with(|| Rests {
                    frame: frame.clone(),
                    spots: Vec::new(),
                    spread: None,
                });
                r.spots.push(rel);
                if !held {
                    released.entry(place.clone()).or_default().push(rel);
                }
            }
        }
    }
}

/// The intervals in which the gripper is closed on no tracked object.
fn empty_grips(trajectory: &[TrajectoryPoint], tracks: &Tracks) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for (k, p) in trajectory.iter().enumerate() {
        let empty = tracks.held.get(k).copied().flatten().is_none();
        match start {
            None if p.gripper < GRIPPER_CLOSED_BELOW && empty => start = Some(k),
            Some(s) if p.gripper > GRIPPER_OPEN_ABOVE || !empty => {
                out.push((s, k.saturating_sub(1)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, trajectory.len().saturating_sub(1)));
    }
    out
}

fn angle(p: &TrajectoryPoint, articulation: &str) -> Option<f64> {
    p.articulations.get(articulation).copied().filter(|a| a.is_finite())
}

/// Door `articulation`: its closed angle and excursion, and its hinge fitted to the arc
/// the gripper followed while it turned the door the farthest.
fn learn_door(
    trajectory: &[TrajectoryPoint],
    tracks: &Tracks,
    articulation: &str,
) -> Option<LearnedDoor> {
    let closed_rad = trajectory.iter().find_map(|p| angle(p, articulation))?;
    // The angle farthest from closed: how far the door turns, and which way it opens.
    let farthest = trajectory
        .iter()
        .filter_map(|p| angle(p, articulation))
        .max_by(|x, y| (x - closed_rad).abs().total_cmp(&(y - closed_rad).abs()))
        .unwrap_or(closed_rad);
    let excursion_rad = (farthest - closed_rad).abs();
    let opening = if farthest >= closed_rad { 1.0 } else { -1.0 };
    let mut best: Option<(f64, usize, usize)> = None;
    for (s, e) in empty_grips(trajectory, tracks) {
        let (Some(a), Some(b)) =
            (angle(&trajectory[s], articulation), angle(&trajectory[e], articulation))
        else {
            continue;
        };
        let turn = (b - a).abs();
        if turn >= DOOR_TURN_RAD && best.is_none_or(|(t, _, _)| turn > t) {
            best = Some((turn, s, e));
        }
    }
    let geometry = best.and_then(|(_, s, e)| fit_hinge(&trajectory[s..=e], articulation));
    let interior = geometry.as_ref().and_then(|g| shut_space(g, closed_rad, opening));
    Some(LearnedDoor { closed_rad, excursion_rad, geometry, interior })
}

/// The centre of the circle through three points, and the unit normal of their plane.
pub(crate) fn circle_through(a: V3, b: V3, c: V3) -> Option<(V3, V3)> {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let n = cross(ab, ac);
    let n2 = dot(n, n);
    if n2 < 1e-10 || !n2.is_finite() {
        return None;
    }
    let t = sub(scale(ab, dot(ac, ac)), scale(ac, dot(ab, ab)));
    let center = add(a, scale(cross(n, t), 1.0 / (2.0 * n2)));
    Some((center, unit(n)))
}

/// The hinge of a door turned through the samples `held` (the gripper on its handle).
fn fit_hinge(held: &[TrajectoryPoint], articulation: &str) -> Option<DoorGeometry> {
    let first = held.first()?;
    let last = held.last()?;
    let (a0, a1) = (angle(first, articulation)?, angle(last, articulation)?);
    let half = (a0 + a1) / 2.0;
    let mid = held
        .iter()
        .filter_map(|p| Some((p, (angle(p, articulation)? - half).abs())))
        .min_by(|x, y| x.1.total_cmp(&y.1))?
        .0;
    let (p0, pm, p1) = (first.ee.xyz_m, mid.ee.xyz_m, last.ee.xyz_m);
    let (hinge, normal) = circle_through(p0, pm, p1)?;
    let radius = dist(p0, hinge);
    if !(0.05..=2.0).contains(&radius) {
        return None;
    }
    // The axis turns the handle the way the angle grows.
    let turned = |axis: V3| add(hinge, rotate(axis_angle(axis, a1 - a0), sub(p0, hinge)));
    let axis = if dist(turned(normal), p1) <= dist(turned(scale(normal, -1.0)), p1) {
        normal
    } else {
        scale(normal, -1.0)
    };
    let handle_in_door_m = rotate(axis_angle(axis, -a0), sub(p0, hinge));
    Some(DoorGeometry { hinge_m: hinge, axis, handle_in_door_m })
}

/// The space door `g` shuts when closed (at `closed_rad`): the box behind it, as wide and
/// as deep as the door (with [`DOOR_EDGE_M`]), [`DOOR_HEIGHT_M`] above and below the
/// handle. Behind is away from where the door swings to when it opens (`opening`: the sign
/// of the angle's change).
fn shut_space(g: &DoorGeometry, closed_rad: f64, opening: f64) -> Option<Box3> {
    let closed = handle_position(g, closed_rad);
    let swung = handle_position(g, closed_rad + 0.1 * opening);
    let radial = sub(closed, g.hinge_m);
    let width_v = sub(radial, scale(g.axis, dot(radial, g.axis)));
    let width = norm(width_v);
    if width < 0.05 {
        return None;
    }
    let u = unit(width_v);
    let t = cross(g.axis, u);
    let swing = dot(sub(swung, closed), t);
    let n = if swing > 0.0 { scale(t, -1.0) } else { t };
    let reach = width + DOOR_EDGE_M;
    let hinge_at_handle = add(g.hinge_m, scale(g.axis, dot(radial, g.axis)));
    let center = add(hinge_at_handle, add(scale(u, reach / 2.0), scale(n, reach / 2.0)));
    Some(Box3 { center, axes: [u, n, g.axis], half: [reach / 2.0, reach / 2.0, DOOR_HEIGHT_M] })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_circle_through_three_points_is_found() {
        let (c, n) = circle_through([1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [-1.0, 0.0, 0.5]).unwrap();
        assert!(dist(c, [0.0, 0.0, 0.5]) < 1e-12, "{c:?}");
        assert!(dist(n, [0.0, 0.0, 1.0]) < 1e-12, "{n:?}");
        assert!(circle_through([0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]).is_none());
    }

    #[test]
    fn a_box_contains_what_is_inside_it_along_its_own_axes() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let b = Box3 {
            center: [0.0; 3],
            axes: [[s, s, 0.0], [-s, s, 0.0], [0.0, 0.0, 1.0]],
            half: [1.0, 0.1, 0.1],
        };
        assert!(b.contains([0.6, 0.6, 0.0]));
        assert!(!b.contains([0.6, -0.6, 0.0]));
        assert!(Box3::aligned([0.0; 3], [1.0; 3]).contains([1.0, -1.0, 0.5]));
    }

    #[test]
    fn released_spots_far_apart_make_a_box_and_close_ones_do_not() {
        let one = spread_box(&[[0.0; 3], [0.01, 0.0, 0.0]]);
        assert!(one.is_none());
        let (lo, hi) = spread_box(&[[0.0; 3], [0.2, 0.1, 0.05]]).unwrap();
        assert!(dist(lo, [-0.03; 3]) < 1e-12 && dist(hi, [0.23, 0.13, 0.08]) < 1e-12);
        assert!(spread_box(&[]).is_none());
    }
}
