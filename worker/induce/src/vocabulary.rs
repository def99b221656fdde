//! The geometric predicate vocabulary evaluated on trajectory samples: the thresholds, and
//! an observer, which turns one sample (end-effector pose, gripper opening, object poses,
//! articulation angles, plus the scene's static places) into the atoms that hold.

use demo::format::{PoseRecord, TrajectoryPoint};
use demo::{Annotations, Demo};
use scene::SceneSpec;

use crate::entity::{Door, DoorGeometry, Shape, Universe, handle_position};
use crate::error::InduceError;
use crate::fact::{Fact, FactSet};
use crate::geometry::{V3, along_and_lateral, dist, from_f32, rotate, sub};
use crate::learned::{LearnedPlaces, Rests, relative};
use crate::predicate::Predicate;
use crate::tracker::{Tracks, track};

/// The gripper counts as closed below this opening (0 closed .. 1 open)...
pub const GRIPPER_CLOSED_BELOW: f64 = 0.45;
/// ...and as open again above this one.
pub const GRIPPER_OPEN_ABOVE: f64 = 0.65;
/// When the gripper closes, it holds the nearest object whose origin is this close to the
/// tool centre point, metres.
pub const GRASP_REACH_M: f64 = 0.06;
/// A held object that ends up this far from where it sat in the gripper has slipped out,
/// metres.
pub const HOLD_SLIP_M: f64 = 0.03;
/// `at`: how far from the tool's approach axis a thing may be, metres.
pub const AT_LATERAL_M: f64 = 0.06;
/// `at`: how far ahead of the tool centre point a thing may be, metres (a pre-grasp pose
/// backs off up to 42 cm from what it reaches for in the kitchen's fridge).
pub const AT_REACH_M: f64 = 0.5;
/// `at`: how far behind the tool centre point a thing may be, metres.
pub const AT_BEHIND_M: f64 = 0.03;
/// `blocks`: how far from an approach corridor's centre line an object blocks it, metres.
pub const BLOCK_LATERAL_M: f64 = 0.06;
/// `blocks`: objects closer than this in front of the target do not count, metres.
pub const BLOCK_MIN_M: f64 = 0.03;
/// `in_tube`: the largest distance from the tube's axis, metres.
pub const TUBE_LATERAL_M: f64 = 0.02;
/// `in_tube`, `fastened`: slack below the seated position, metres.
pub const SEAT_SLACK_M: f64 = 0.02;
/// `fastened`: the largest distance from the thread's axis, metres.
pub const THREAD_LATERAL_M: f64 = 0.01;
/// `on` a surface: margin around the usable area, metres.
pub const SURFACE_MARGIN_M: f64 = 0.03;
/// `on` a surface: the highest an object's origin may be above the top, metres.
pub const SURFACE_HEIGHT_M: f64 = 0.25;
/// `on` between objects (no scene): the largest horizontal offset, metres.
pub const STACK_LATERAL_M: f64 = 0.05;
/// `on` between objects (no scene): the height range of the upper object's origin above
/// the lower one's, metres.
pub const STACK_HEIGHT_M: [f64; 2] = [0.01, 0.15];
/// `near` (no scene): the largest distance between two objects' origins, metres.
pub const NEAR_M: f64 = 0.10;

/// What the vocabulary knows of the places a demonstration's steps name.
#[derive(Clone, Copy, Debug)]
pub enum Places<'a> {
    /// The built-in scene's static places (tubes, mounts, surfaces, containers, doors, the
    /// inspection zone): what the oracle reads.
    Scene(&'a SceneSpec),
    /// What the demonstration's trajectory showed of them ([`crate::learn_places`]): where
    /// the steps leave things, and the doors as the gripper turned them.
    Learned(&'a LearnedPlaces),
    /// Nothing: objects are related to each other (`on`, `near`).
    Unknown,
}

impl<'a> Places<'a> {
    /// The scene, for a scene or nothing.
    pub fn from_scene(scene: Option<&'a SceneSpec>) -> Places<'a> {
        scene.map_or(Places::Unknown, Places::Scene)
    }

    pub(crate) fn scene(self) -> Option<&'a SceneSpec> {
        match self {
            Places::Scene(s) => Some(s),
            Places::Learned(_) | Places::Unknown => None,
        }
    }
}

/// A thing the approach axis can hit first (for `at`).
#[derive(Clone, Debug)]
enum Target {
    /// A tracked object.
    Object(String),
    /// A door's handle.
    Handle(DoorGeometry, String),
}

/// Evaluates the vocabulary on the samples of one demonstration.
#[derive(Clone, Debug)]
pub(crate) struct Observer<'a> {
    demo: &'a Demo,
    /// The PDDL objects.
    pub universe: Universe,
    tracks: Tracks,
    targets: Vec<(Target, Option<usize>)>,
    inspect_zone: Option<(V3, f64)>,
    /// Learned rests, per place (entity index); `Some` (maybe empty) with learned places.
    rests: Option<Vec<(usize, Rests)>>,
}

impl<'a> Observer<'a> {
    /// An observer of `demo` for the objects of its task and the names `step_names` (of
    /// `annotations`, whose steps type the objects by their roles when there is no scene).
    pub(crate) fn new(
        demo: &'a Demo,
        annotations: &Annotations,
        places: Places<'_>,
        step_names: &[String],
    ) -> Result<Observer<'a>, InduceError> {
        if demo.trajectory.is_empty() {
            return Err(InduceError::EmptyTrajectory);
        }
        let scene = places.scene();
        let mut universe = Universe::new(demo, scene, step_names)?;
        if let Places::Learned(l) = places {
            universe.learn_doors(l);
        }
        if scene.is_none() {
            let steps: Vec<(String, Vec<String>)> = annotations
                .steps
                .iter()
                .filter_map(|s| sim::Step::parse_lowercase(&s.step).ok())
                .map(|s| (s.name, s.args))
                .collect();
            universe.split_by_roles(&steps);
        }
        let tracks = track(&demo.trajectory, &universe);
        let mut targets: Vec<(Target, Option<usize>)> = universe
            .tracks
            .iter()
            .map(|t| (Target::Object(t.clone()), universe.of_track(t)))
            .collect();
        for (i, e) in universe.entities.iter().enumerate() {
            if let Shape::Container {
                door: Some(Door { geometry: Some(g), articulation, .. }),
                ..
            } = &e.shape
            {
                targets.push((Target::Handle(g.clone(), articulation.clone()), Some(i)));
            }
        }
        let inspect_zone = scene
            .and_then(|s| s.inspect_zone)
            .map(|z| (from_f32(z.center_m), f64::from(z.radius_m)));
        let rests = match places {
            Places::Learned(l) => Some(
                l.rests
                    .iter()
                    .filter_map(|(name, r)| Some((universe.find(name)?, r.clone())))
                    .collect(),
            ),
            Places::Scene(_) | Places::Unknown => None,
        };
        Ok(Observer { demo, universe, tracks, targets, inspect_zone, rests })
    }

    /// How many samples the trajectory has.
    pub(crate) fn len(&self) -> usize {
        self.demo.trajectory.len()
    }

    /// The time of sample `k`, seconds.
    pub(crate) fn time_s(&self, k: usize) -> f64 {
        self.demo.trajectory.get(k).map_or(0.0, |p| p.t_s)
    }

    fn pose<'p>(&self, p: &'p TrajectoryPoint, entity: usize) -> Option<&'p PoseRecord> {
        match &self.universe.entities.get(entity)?.shape {
            Shape::Object { track } => p.objects.get(track).filter(|r| finite(r)),
            _ => None,
        }
    }

    /// The atoms that hold at sample `k` (none past the end).
    pub(crate) fn observe(&self, k: usize) -> FactSet {
        let mut out = FactSet::new();
        let Some(p) = self.demo.trajectory.get(k) else { return out };
        let held_track = self.tracks.held.get(k).copied().flatten();
        let held = held_track
            .and_then(|i| self.universe.tracks.get(i))
            .and_then(|t| self.universe.of_track(t));
        if held_track.is_none() {
            out.insert(Fact::geo(Predicate::HandEmpty, &[]));
        }
        if let Some(h) = held {
            out.insert(Fact::geo(Predicate::Holding, &[h]));
        }
        let ee = p.ee.xyz_m;
        if let Some(target) = self.first_on_axis(p) {
            out.insert(Fact::geo(Predicate::At, &[target]));
        }
        if let (Some(h), Some((center, radius))) = (held, self.inspect_zone)
            && dist(ee, center) <= radius
        {
            out.insert(Fact::geo(Predicate::Inspecting, &[h]));
        }
        let n = self.universe.len();
        let objects: Vec<(usize, V3)> =
            (0..n).filter_map(|i| self.pose(p, i).map(|r| (i, r.xyz_m))).collect();
        for (j, e) in self.universe.entities.iter().enumerate() {
            match &e.shape {
                Shape::Tube { seat_m, axis, depth_m, accepts } => {
                    for &(i, o) in objects.iter().filter(|(i, _)| self.fits(accepts, *i)) {
                        let (along, lateral) = along_and_lateral(*seat_m, *axis, o);
                        if lateral <= TUBE_LATERAL_M
                            && (-SEAT_SLACK_M..=depth_m / 2.0).contains(&along)
                        {
                            out.insert(Fact::geo(Predicate::InTube, &[i, j]));
                        }
                    }
                }
                Shape::Thread { seat_m, axis, travel_m, accepts } => {
                    for &(i, o) in objects.iter().filter(|(i, _)| self.fits(accepts, *i)) {
                        let (along, lateral) = along_and_lateral(*seat_m, *axis, o);
                        if lateral <= THREAD_LATERAL_M
                            && (-SEAT_SLACK_M..travel_m / 2.0).contains(&along)
                        {
                            out.insert(Fact::geo(Predicate::Fastened, &[i, j]));
                        }
                    }
                }
                Shape::Surface { center_m, half_m, top_z_m } => {
                    for &(i, o) in objects.iter().filter(|(i, _)| Some(*i) != held) {
                        if (o[0] - center_m[0]).abs() <= half_m[0] + SURFACE_MARGIN_M
                            && (o[1] - center_m[1]).abs() <= half_m[1] + SURFACE_MARGIN_M
                            && (*top_z_m..=top_z_m + SURFACE_HEIGHT_M).contains(&o[2])
                        {
                            out.insert(Fact::geo(Predicate::On, &[i, j]));
                        }
                    }
                }
                Shape::Container { interior_m, door } => {
                    if let Some(interior) = interior_m {
                        for &(i, o) in objects.iter().filter(|(i, _)| Some(*i) != held) {
                            if interior.contains(o) {
                                out.insert(Fact::geo(Predicate::Inside, &[i, j]));
                            }
                        }
                    }
                    if let Some(door) = door
                        && self
                            .tracks
                            .open
                            .get(&door.articulation)
                            .and_then(|s| s.get(k))
                            .copied()
                            .unwrap_or(false)
                    {
                        out.insert(Fact::geo(Predicate::Open, &[j]));
                    }
                }
                Shape::Object { .. } | Shape::Opaque => {}
            }
        }
        self.blocks(p, held, &objects, &mut out);
        match &self.rests {
            Some(rests) => self.rests_at(p, held, rests, &mut out),
            None if !self.universe.has_scene => self.object_relations(held, &objects, &mut out),
            None => {}
        }
        out
    }

    /// `rests_at ?o ?p` for the learned places `?p`.
    fn rests_at(
        &self,
        p: &TrajectoryPoint,
        held: Option<usize>,
        rests: &[(usize, Rests)],
        out: &mut FactSet,
    ) {
        for (j, r) in rests {
            for (i, e) in self.universe.entities.iter().enumerate() {
                let Shape::Object { track } = &e.shape else { continue };
                if i == *j {
                    continue;
                }
                let Some(rel) = relative(p, track, r.frame.as_deref()) else { continue };
                if r.holds(rel, held == Some(i)) {
                    out.insert(Fact::geo(Predicate::RestsAt, &[i, *j]));
                }
            }
        }
    }

    /// Whether object `i` fits a mount that takes `accepts`.
    fn fits(&self, accepts: &[String], i: usize) -> bool {
        accepts.iter().any(|a| *a == self.universe.name(i))
    }

    /// The PDDL object first on the tool's approach axis, if the first thing there is one.
    fn first_on_axis(&self, p: &TrajectoryPoint) -> Option<usize> {
        let ee = p.ee.xyz_m;
        let forward = rotate(p.ee.xyzw, self.tracks.tool_axis);
        let mut best: Option<(f64, Option<usize>)> = None;
        for (target, entity) in &self.targets {
            let point = match target {
                Target::Object(t) => match p.objects.get(t).filter(|r| finite(r)) {
                    Some(r) => r.xyz_m,
                    None => continue,
                },
                Target::Handle(g, articulation) => match p.articulations.get(articulation) {
                    Some(a) if a.is_finite() => handle_position(g, *a),
                    _ => continue,
                },
            };
            let (along, lateral) = along_and_lateral(ee, forward, point);
            if lateral <= AT_LATERAL_M
                && (-AT_BEHIND_M..=AT_REACH_M).contains(&along)
                && best.is_none_or(|(b, _)| along < b)
            {
                best = Some((along, *entity));
            }
        }
        best.and_then(|(_, e)| e)
    }

    /// `blocks ?a ?b` for every object `?b` whose approach direction is known.
    fn blocks(
        &self,
        p: &TrajectoryPoint,
        held: Option<usize>,
        objects: &[(usize, V3)],
        out: &mut FactSet,
    ) {
        for &(b, b_pos) in objects.iter().filter(|(i, _)| Some(*i) != held) {
            let Shape::Object { track } = &self.universe.entities[b].shape else { continue };
            let (Some(approach), Some(pose)) =
                (self.tracks.approach.get(track), p.objects.get(track))
            else {
                continue;
            };
            // The corridor runs from the object back against the approach direction.
            let back = rotate(pose.xyzw, approach.map(|x| -x));
            for &(a, a_pos) in objects.iter().filter(|(i, _)| Some(*i) != held && *i != b) {
                let (along, lateral) = along_and_lateral(b_pos, back, a_pos);
                if lateral <= BLOCK_LATERAL_M && along > BLOCK_MIN_M && along <= AT_REACH_M {
                    out.insert(Fact::geo(Predicate::Blocks, &[a, b]));
                }
            }
        }
    }

    /// `on` and `near` between objects, for demos without a scene.
    fn object_relations(&self, held: Option<usize>, objects: &[(usize, V3)], out: &mut FactSet) {
        for &(a, pa) in objects.iter().filter(|(i, _)| Some(*i) != held) {
            for &(b, pb) in objects.iter().filter(|(i, _)| Some(*i) != held && *i != a) {
                let d = sub(pa, pb);
                let horizontal = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if horizontal <= STACK_LATERAL_M
                    && (STACK_HEIGHT_M[0]..=STACK_HEIGHT_M[1]).contains(&d[2])
                {
                    out.insert(Fact::geo(Predicate::On, &[a, b]));
                }
                if dist(pa, pb) <= NEAR_M {
                    out.insert(Fact::geo(Predicate::Near, &[a, b]));
                }
            }
        }
    }
}

fn finite(r: &PoseRecord) -> bool {
    r.xyz_m.iter().chain(&r.xyzw).all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use demo::DemoFile;

    use super::*;
    use crate::testing::{point, stacking};

    fn atoms(f: &DemoFile, k: usize) -> Vec<String> {
        let o = Observer::new(&f.demo, &f.annotations, Places::Unknown, &[]).unwrap();
        crate::testing::names_of(&o.universe, &o.observe(k))
    }

    #[test]
    fn stacking_shows_approach_grasp_carry_and_release() {
        let demo = stacking();
        assert_eq!(atoms(&demo, 0), ["(hand_empty)"]);
        assert_eq!(atoms(&demo, 9), ["(hand_empty)", "(at cube)"]);
        assert_eq!(atoms(&demo, 14), ["(holding cube)", "(at cube)"]);
        assert_eq!(atoms(&demo, 22), ["(holding cube)", "(at cube)"]);
        assert_eq!(
            atoms(&demo, 34),
            [
                "(hand_empty)",
                "(at cube)",
                "(on cube plate)",
                "(near cube plate)",
                "(near plate cube)"
            ]
        );
    }

    #[test]
    fn holding_has_hysteresis_and_notices_a_slip() {
        let mut demo = stacking();
        // Half open is not open yet: the cube is still held.
        demo.demo.trajectory[20].gripper = 0.55;
        assert!(atoms(&demo, 20).contains(&"(holding cube)".to_string()));
        assert!(atoms(&demo, 21).contains(&"(holding cube)".to_string()));
        // The cube stays behind while the closed gripper moves on: it slipped.
        let mut slipped = stacking();
        for k in 18..30 {
            let ee = slipped.demo.trajectory[k].ee.xyz_m;
            slipped.demo.trajectory[k] = point(k, ee, 0.25, [0.1, 0.0, 0.02]);
        }
        assert!(!atoms(&slipped, 25).iter().any(|a| a.starts_with("(holding")));
        assert!(atoms(&slipped, 25).contains(&"(hand_empty)".to_string()));
    }
}
