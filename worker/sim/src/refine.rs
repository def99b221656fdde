//! The refinement function Λ: a grounded high-level action becomes gripper motions, after
//! checking in the current physical state that it can be carried out. A refusal says, in
//! words a language model can act on, what makes the action impossible.

use rapier3d::math::{Pose, Rotation, Vector};
use scene::{ObjectKind, PlaceKind};

use crate::geometry::{ToPose, angle_between, backed_off, parts_bounds, vec3};
use crate::motion::Motion;
use crate::world::{Grip, World};

/// The default distance the gripper keeps before approaching or after leaving, metres.
const CLEARANCE_M: f32 = 0.10;
/// How close the tool must be to a pre-grasp pose to count as "at" the thing, metres.
const AT_TOLERANCE_M: f32 = 0.06;
/// Gripper opening when closed on an object.
const CLOSED_ON_OBJECT: f32 = 0.3;

/// A grounded action: a name and object names.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// The action's name.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
}

impl Step {
    /// A step from a name and arguments.
    pub fn new(action: &str, args: &[&str]) -> Step {
        Step { action: action.to_string(), args: args.iter().map(|a| a.to_string()).collect() }
    }

    /// Reads `(action arg ...)`.
    pub fn parse(text: &str) -> Option<Step> {
        let inner = text.trim().strip_prefix('(')?.strip_suffix(')')?;
        let mut words = inner.split_whitespace().map(|w| w.to_ascii_lowercase());
        let action = words.next()?;
        Some(Step { action, args: words.collect() })
    }
}

impl std::fmt::Display for Step {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.action)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// The actions Λ knows, with their arities. Tasks name a subset of them as their library.
pub const ACTIONS: &[(&str, usize)] = &[
    ("move_to", 1),
    ("grasp", 1),
    ("release", 1),
    ("place", 2),
    ("pull_out", 1),
    ("insert", 2),
    ("inspect", 1),
    ("unscrew", 1),
    ("screw", 2),
    ("pour", 2),
    ("open", 1),
    ("close", 1),
];

/// What an argument names.
enum Thing {
    Object(usize),
    Place(usize),
}

struct Ctx<'a> {
    w: &'a World,
}

impl Ctx<'_> {
    fn thing(&self, name: &str) -> Result<Thing, String> {
        if let Some(i) = self.w.scene.object_index(name) {
            return Ok(Thing::Object(i));
        }
        if let Some(p) = self.w.scene.places.iter().position(|p| p.name == name) {
            return Ok(Thing::Place(p));
        }
        let mut known: Vec<&str> = self.w.scene.objects.iter().map(|o| o.name.as_str()).collect();
        known.extend(self.w.scene.places.iter().map(|p| p.name.as_str()));
        Err(format!("there is no `{name}` in the scene (known: {})", known.join(", ")))
    }

    fn object(&self, name: &str) -> Result<usize, String> {
        match self.thing(name)? {
            Thing::Object(i) => Ok(i),
            Thing::Place(_) => {
                Err(format!("`{name}` is a place, not an object the gripper can hold"))
            }
        }
    }

    fn name(&self, i: usize) -> &str {
        &self.w.scene.objects[i].name
    }

    fn place_name(&self, p: usize) -> &str {
        &self.w.scene.places[p].name
    }

    fn grasp_pose(&self, i: usize) -> Pose {
        self.w.object_pose(i) * self.w.scene.objects[i].grasp.to_pose()
    }

    /// The container place whose interior holds object `i`'s origin.
    fn container_of(&self, i: usize) -> Option<usize> {
        let p = self.w.object_pose(i).translation;
        self.w.scene.places.iter().position(|pl| match &pl.kind {
            PlaceKind::Container { interior_center_m, interior_half_extents_m, .. } => {
                let c = vec3(*interior_center_m);
                let h = vec3(*interior_half_extents_m);
                let d = (p - c).abs();
                d.x <= h.x && d.y <= h.y && d.z <= h.z
            }
            _ => false,
        })
    }

    fn clearance_for(&self, i: usize) -> f32 {
        match self.container_of(i).map(|c| &self.w.scene.places[c].kind) {
            Some(PlaceKind::Container { clearance_m, .. }) => *clearance_m,
            _ => CLEARANCE_M,
        }
    }

    /// A reason the inside of `object`'s container cannot be reached, if it cannot.
    fn blocked(&self, i: usize) -> Option<String> {
        let c = self.container_of(i)?;
        let d = self.w.door_of(c)?;
        if self.door_open_enough(d) {
            return None;
        }
        Some(format!(
            "`{}` is inside `{}`, whose door is closed: open it first",
            self.name(i),
            self.place_name(c)
        ))
    }

    fn door_open_enough(&self, d: usize) -> bool {
        let door = &self.w.doors[d];
        self.w.door_angle(d).abs() >= 0.8 * door.open_angle_rad.abs()
    }

    fn door_closed(&self, d: usize) -> bool {
        self.w.door_angle(d).abs() <= 0.1
    }

    /// Where the tool grasps door `d`'s handle (approaching against the door's outside).
    fn handle_pose(&self, d: usize) -> Pose {
        let door = &self.w.doors[d];
        let door_pose = self.w.phys.bodies.get(door.body).map_or(Pose::IDENTITY, |b| *b.position());
        door_pose
            * Pose::from_parts(
                door.handle_in_door,
                Rotation::from_axis_angle(Vector::Y, std::f32::consts::FRAC_PI_2),
            )
    }

    fn at(&self, pose: &Pose) -> bool {
        let (d, _) = self.w.tcp_error(pose);
        d <= AT_TOLERANCE_M
    }

    fn held(&self) -> Option<usize> {
        self.w.held_object()
    }

    fn require_held(&self, i: usize) -> Result<(), String> {
        match (self.held(), self.w.held_door()) {
            (Some(h), _) if h == i => Ok(()),
            (Some(h), _) => {
                Err(format!("the gripper holds `{}`, not `{}`", self.name(h), self.name(i)))
            }
            (None, Some(_)) => {
                Err(format!("the gripper holds a door handle, not `{}`", self.name(i)))
            }
            (None, None) => {
                Err(format!("the gripper does not hold `{}`: grasp it first", self.name(i)))
            }
        }
    }

    fn require_empty(&self) -> Result<(), String> {
        if let Some(h) = self.held() {
            return Err(format!(
                "the gripper already holds `{}`: release or place it first",
                self.name(h)
            ));
        }
        if self.w.held_door().is_some() {
            return Err("the gripper holds a door handle".to_string());
        }
        Ok(())
    }

    /// A held object must be free to travel: not still fixed in a mount.
    fn require_free_to_move(&self) -> Result<(), String> {
        if let Some(h) = self.held()
            && let Some((p, _)) = self.w.mounts[h]
        {
            let how = match self.w.scene.places[p].kind {
                PlaceKind::Tube { .. } => "pull it out",
                _ => "unscrew it",
            };
            return Err(format!(
                "the gripper holds `{}`, which is still fixed in `{}`: {how} first",
                self.name(h),
                self.place_name(p)
            ));
        }
        Ok(())
    }

    /// Leaves the current location and travels to `to`: backs off along the tool axis (or
    /// straight up from a surface), rises to the scene's travel height, crosses above `to`
    /// and comes down to it.
    fn transit(&self, to: Pose, out: &mut Vec<Motion>) {
        let here = self.w.tcp;
        let near = self.held().or_else(|| self.nearest_object_at_tool());
        let back = match near {
            Some(i) if self.on_surface(i) => {
                Pose::from_parts(here.translation + Vector::Z * CLEARANCE_M, here.rotation)
            }
            Some(i) => backed_off(&here, self.clearance_for(i)),
            None => backed_off(&here, CLEARANCE_M),
        };
        out.push(Motion::To(back));
        if let Some(travel_z) = self.w.scene.travel_z_m {
            let up = |p: Vector| Vector::new(p.x, p.y, p.z.max(travel_z));
            let (from, dest) = (up(back.translation), up(to.translation));
            if from != back.translation {
                out.push(Motion::To(Pose::from_parts(from, back.rotation)));
            }
            if dest != to.translation {
                out.push(Motion::To(Pose::from_parts(dest, to.rotation)));
            }
        }
        out.push(Motion::To(to));
    }

    /// Whether object `i` rests on (or was just picked from) a surface rather than sitting
    /// in a container or a mount.
    fn on_surface(&self, i: usize) -> bool {
        if self.w.mounts[i].is_some() || self.container_of(i).is_some() {
            return false;
        }
        let p = self.w.object_pose(i).translation;
        self.w.scene.places.iter().any(|pl| match &pl.kind {
            PlaceKind::Surface { center_m, half_extents_m, top_z_m, .. } => {
                (p.x - center_m[0]).abs() <= half_extents_m[0] + 0.03
                    && (p.y - center_m[1]).abs() <= half_extents_m[1] + 0.03
                    && p.z >= *top_z_m
                    && p.z <= top_z_m + 0.35
            }
            _ => false,
        })
    }

    /// The object whose grasp pose the tool is at, if any (to know how far to back off).
    fn nearest_object_at_tool(&self) -> Option<usize> {
        (0..self.w.scene.objects.len()).find(|&i| self.w.tcp_error(&self.grasp_pose(i)).0 < 0.03)
    }

    /// Object `i`'s bounding box relative to its origin when turned by `rotation`.
    fn bounds(&self, i: usize, rotation: Rotation) -> (Vector, Vector) {
        parts_bounds(&self.w.scene.objects[i].parts, rotation)
    }

    /// A free spot (x, y) for object `i`, turned by `rotation`, inside the rectangle
    /// `center ± half` at floor height `floor_z`: the first, scanning from the rectangle's
    /// corner, whose footprint keeps 1.5 cm from every other object there.
    fn free_spot(
        &self,
        i: usize,
        rotation: Rotation,
        center: [f32; 2],
        half: [f32; 2],
        floor_z: f32,
    ) -> Option<(f32, f32)> {
        const STEP_M: f32 = 0.02;
        const GAP_M: f32 = 0.015;
        let (lo, hi) = self.bounds(i, rotation);
        let others: Vec<(Vector, Vector)> = (0..self.w.scene.objects.len())
            .filter(|&j| j != i && self.held() != Some(j))
            .map(|j| {
                let pose = self.w.object_pose(j);
                let (a, b) = self.bounds(j, pose.rotation);
                (pose.translation + a, pose.translation + b)
            })
            .filter(|(a, b)| a.z < floor_z + 0.3 && b.z > floor_z - 0.02)
            .collect();
        let (x0, x1) = (center[0] - half[0] - lo.x, center[0] + half[0] - hi.x);
        let (y0, y1) = (center[1] - half[1] - lo.y, center[1] + half[1] - hi.y);
        if x0 > x1 || y0 > y1 {
            return None;
        }
        let nx = ((x1 - x0) / STEP_M) as usize;
        let ny = ((y1 - y0) / STEP_M) as usize;
        // From the back (+x) forwards, so that later objects do not pass earlier ones.
        for iy in 0..=ny {
            for ix in 0..=nx {
                let x = x1 - STEP_M * ix as f32;
                let y = y0 + STEP_M * iy as f32;
                let clear = others.iter().all(|(a, b)| {
                    x + hi.x + GAP_M <= a.x
                        || x + lo.x - GAP_M >= b.x
                        || y + hi.y + GAP_M <= a.y
                        || y + lo.y - GAP_M >= b.y
                });
                if clear {
                    return Some((x, y));
                }
            }
        }
        None
    }

    /// The tool pose that puts object `i` at `object_pose`.
    fn tool_for(&self, i: usize, object_pose: &Pose) -> Pose {
        *object_pose * self.w.scene.objects[i].grasp.to_pose()
    }
}

/// Refines one step in the world's current state: its motions, or why it cannot be done.
pub fn refine(world: &World, step: &Step) -> Result<Vec<Motion>, String> {
    let cx = Ctx { w: world };
    let Some(&(_, arity)) = ACTIONS.iter().find(|(n, _)| *n == step.action) else {
        let names: Vec<&str> = ACTIONS.iter().map(|(n, _)| *n).collect();
        return Err(format!(
            "the robot has no action `{}` (it can: {})",
            step.action,
            names.join(", ")
        ));
    };
    if step.args.len() != arity {
        return Err(format!(
            "`{}` takes {arity} argument{}, but {} {} given",
            step.action,
            if arity == 1 { "" } else { "s" },
            step.args.len(),
            if step.args.len() == 1 { "was" } else { "were" }
        ));
    }
    let mut m = Vec::new();
    match step.action.as_str() {
        "move_to" => {
            cx.require_free_to_move()?;
            let target = match cx.thing(&step.args[0])? {
                Thing::Object(i) => {
                    if cx.held() == Some(i) {
                        return Err(format!("the gripper already holds `{}`", cx.name(i)));
                    }
                    if let Some(why) = cx.blocked(i) {
                        return Err(why);
                    }
                    backed_off(&cx.grasp_pose(i), cx.clearance_for(i))
                }
                Thing::Place(p) => match &world.scene.places[p].kind {
                    PlaceKind::Container { door: Some(_), .. } => {
                        let d = world.door_of(p).ok_or_else(|| "door missing".to_string())?;
                        backed_off(&cx.handle_pose(d), CLEARANCE_M)
                    }
                    PlaceKind::Container { interior_center_m, .. } => Pose::from_parts(
                        vec3(*interior_center_m) - Vector::X * 0.35,
                        world.tcp.rotation,
                    ),
                    PlaceKind::Surface { center_m, top_z_m, .. } => Pose::from_parts(
                        Vector::new(center_m[0], center_m[1], top_z_m + 0.3),
                        world.tcp.rotation,
                    ),
                    PlaceKind::Tube { seated, depth_m, .. } => {
                        let s = seated.to_pose();
                        Pose::from_parts(
                            s.translation + s.rotation * Vector::Z * (depth_m + 0.15),
                            world.tcp.rotation,
                        )
                    }
                    PlaceKind::Thread { seated, .. } => {
                        let s = seated.to_pose();
                        Pose::from_parts(
                            s.translation + s.rotation * Vector::Z * 0.2,
                            world.tcp.rotation,
                        )
                    }
                    PlaceKind::Area { center_m, .. } => {
                        Pose::from_parts(vec3(*center_m) + Vector::Z * 0.3, world.tcp.rotation)
                    }
                },
            };
            cx.transit(target, &mut m);
        }
        "grasp" => {
            let i = cx.object(&step.args[0])?;
            cx.require_empty()?;
            if let Some(why) = cx.blocked(i) {
                return Err(why);
            }
            let g = cx.grasp_pose(i);
            if !cx.at(&backed_off(&g, cx.clearance_for(i))) && !cx.at(&g) {
                return Err(format!("the gripper is not at `{}`: move to it first", cx.name(i)));
            }
            m.push(Motion::Gripper(1.0));
            m.push(Motion::To(g));
            m.push(Motion::Gripper(CLOSED_ON_OBJECT));
            m.push(Motion::Attach(Grip::Object(i)));
        }
        "release" => {
            let i = cx.object(&step.args[0])?;
            cx.require_held(i)?;
            m.push(Motion::Gripper(1.0));
            m.push(Motion::Detach);
            m.push(Motion::Wait(0.3));
            m.push(Motion::To(backed_off(&world.tcp, cx.clearance_for(i))));
        }
        "place" => {
            let i = cx.object(&step.args[0])?;
            cx.require_held(i)?;
            cx.require_free_to_move()?;
            let p = match cx.thing(&step.args[1])? {
                Thing::Place(p) => p,
                Thing::Object(_) => {
                    return Err(format!(
                        "`{}` is an object, not a place to put things on",
                        step.args[1]
                    ));
                }
            };
            let upright = world.scene.objects[i].pose.to_pose().rotation;
            // On a surface the object comes down from above; into a container it goes in
            // along the tool axis, past the door.
            let (spot_center, half, floor_z, into_container) = match &world.scene.places[p].kind {
                PlaceKind::Surface { center_m, half_extents_m, top_z_m, .. } => {
                    (*center_m, *half_extents_m, *top_z_m, None)
                }
                PlaceKind::Container {
                    interior_center_m: c,
                    interior_half_extents_m: h,
                    clearance_m,
                    ..
                } => {
                    if let Some(d) = world.door_of(p)
                        && !cx.door_open_enough(d)
                    {
                        return Err(format!(
                            "the door of `{}` is closed: open it first",
                            cx.place_name(p)
                        ));
                    }
                    ([c[0], c[1]], [h[0], h[1]], c[2] - h[2], Some(*clearance_m))
                }
                _ => {
                    return Err(format!(
                        "`{}` is not a surface or container to put things on",
                        cx.place_name(p)
                    ));
                }
            };
            let Some((x, y)) = cx.free_spot(i, upright, spot_center, half, floor_z) else {
                return Err(format!(
                    "there is no free room on `{}` for `{}`",
                    cx.place_name(p),
                    cx.name(i)
                ));
            };
            let z = floor_z - cx.bounds(i, upright).0.z + 0.004;
            let target = cx.tool_for(i, &Pose::from_parts(Vector::new(x, y, z), upright));
            let before = match into_container {
                Some(clearance) => backed_off(&target, clearance),
                None => {
                    Pose::from_parts(target.translation + Vector::Z * CLEARANCE_M, target.rotation)
                }
            };
            cx.transit(before, &mut m);
            m.push(Motion::To(target));
            m.push(Motion::Gripper(1.0));
            m.push(Motion::Detach);
            m.push(Motion::Wait(0.4));
            m.push(Motion::To(before));
        }
        "pull_out" => {
            let i = cx.object(&step.args[0])?;
            if world.kind(i) != ObjectKind::Dipstick {
                return Err(format!(
                    "`{}` is not something that is pulled out of a tube",
                    cx.name(i)
                ));
            }
            cx.require_held(i)?;
            let Some((p, _)) = world.mounts[i] else {
                return Err(format!("`{}` is not in its tube", cx.name(i)));
            };
            let PlaceKind::Tube { seated, depth_m, .. } = &world.scene.places[p].kind else {
                return Err(format!("`{}` is not in a tube", cx.name(i)));
            };
            let axis = seated.to_pose().rotation * Vector::Z;
            m.push(Motion::Unmount(i));
            m.push(Motion::To(Pose::from_parts(
                world.tcp.translation + axis * (depth_m + 0.06),
                world.tcp.rotation,
            )));
        }
        "insert" => {
            let i = cx.object(&step.args[0])?;
            let p = match cx.thing(&step.args[1])? {
                Thing::Place(p) => p,
                Thing::Object(_) => {
                    return Err(format!("`{}` is an object, not a tube", step.args[1]));
                }
            };
            let PlaceKind::Tube { seated, depth_m, accepts, .. } = &world.scene.places[p].kind
            else {
                return Err(format!("`{}` is not a tube", cx.place_name(p)));
            };
            if !accepts.contains(&world.scene.objects[i].name) {
                return Err(format!("`{}` does not fit in `{}`", cx.name(i), cx.place_name(p)));
            }
            cx.require_held(i)?;
            if world.mounts[i].is_some() {
                return Err(format!("`{}` is already in its tube", cx.name(i)));
            }
            if let Some(o) = world.occupant(p) {
                return Err(format!("`{}` already holds `{}`", cx.place_name(p), cx.name(o)));
            }
            let seated = seated.to_pose();
            let off = angle_between(world.object_pose(i).rotation, seated.rotation);
            if off > 0.6 {
                return Err(format!(
                    "`{}` is not aligned with `{}`: it is held {:.0}° off the tube's axis (grasp it upright)",
                    cx.name(i),
                    cx.place_name(p),
                    off.to_degrees()
                ));
            }
            let axis = seated.rotation * Vector::Z;
            let above =
                Pose::from_parts(seated.translation + axis * (depth_m + 0.06), seated.rotation);
            cx.transit(cx.tool_for(i, &above), &mut m);
            m.push(Motion::To(cx.tool_for(i, &seated)));
            m.push(Motion::Mount(i, p));
        }
        "inspect" => {
            let i = cx.object(&step.args[0])?;
            cx.require_held(i)?;
            if let Some((p, _)) = world.mounts[i] {
                return Err(format!(
                    "`{}` is still in `{}`: pull it out first",
                    cx.name(i),
                    cx.place_name(p)
                ));
            }
            let Some(zone) = world.scene.inspect_zone else {
                return Err("there is nowhere to inspect things in this scene".to_string());
            };
            let look = Pose::from_parts(vec3(zone.center_m), world.tcp.rotation);
            m.push(Motion::To(look));
            m.push(Motion::Arc { point: look.translation, axis: Vector::X, angle_rad: 1.1 });
            m.push(Motion::Wait(0.8));
            m.push(Motion::Arc { point: look.translation, axis: Vector::X, angle_rad: -1.1 });
        }
        "unscrew" => {
            let i = cx.object(&step.args[0])?;
            if world.kind(i) != ObjectKind::Threaded {
                return Err(format!("`{}` has no thread to unscrew", cx.name(i)));
            }
            cx.require_held(i)?;
            let Some((p, _)) = world.mounts[i] else {
                return Err(format!("`{}` is not screwed on anything", cx.name(i)));
            };
            let PlaceKind::Thread { seated, pitch_m, turns, .. } = &world.scene.places[p].kind
            else {
                return Err(format!("`{}` is not on a thread", cx.name(i)));
            };
            let s = seated.to_pose();
            let axis = s.rotation * Vector::Z;
            m.push(Motion::Unmount(i));
            m.push(Motion::Screw {
                point: s.translation,
                axis,
                angle_rad: -std::f32::consts::TAU * turns,
                travel_m: pitch_m * turns,
            });
            m.push(Motion::To(Pose::from_parts(
                world.tcp.translation + axis * (pitch_m * turns + 0.06),
                world.tcp.rotation,
            )));
        }
        "screw" => {
            let i = cx.object(&step.args[0])?;
            let p = match cx.thing(&step.args[1])? {
                Thing::Place(p) => p,
                Thing::Object(_) => {
                    return Err(format!("`{}` is an object, not a threaded mount", step.args[1]));
                }
            };
            let PlaceKind::Thread { seated, pitch_m, turns, accepts, .. } =
                &world.scene.places[p].kind
            else {
                return Err(format!("`{}` has no thread", cx.place_name(p)));
            };
            if !accepts.contains(&world.scene.objects[i].name) {
                return Err(format!("`{}` does not fit on `{}`", cx.name(i), cx.place_name(p)));
            }
            cx.require_held(i)?;
            if world.mounts[i].is_some() {
                return Err(format!("`{}` is already screwed on", cx.name(i)));
            }
            if let Some(o) = world.occupant(p) {
                return Err(format!(
                    "`{}` already has `{}` on it: unscrew that first",
                    cx.place_name(p),
                    cx.name(o)
                ));
            }
            let s = seated.to_pose();
            let axis = s.rotation * Vector::Z;
            let travel = pitch_m * turns;
            let start = Pose::from_parts(s.translation + axis * travel, s.rotation);
            cx.transit(
                cx.tool_for(i, &Pose::from_parts(start.translation + axis * 0.06, start.rotation)),
                &mut m,
            );
            m.push(Motion::To(cx.tool_for(i, &start)));
            m.push(Motion::Screw {
                point: s.translation,
                axis,
                angle_rad: std::f32::consts::TAU * turns,
                travel_m: -travel,
            });
            m.push(Motion::Mount(i, p));
        }
        "pour" => {
            let i = cx.object(&step.args[0])?;
            if world.kind(i) != ObjectKind::Container {
                return Err(format!("`{}` holds nothing to pour", cx.name(i)));
            }
            let p = match cx.thing(&step.args[1])? {
                Thing::Place(p) => p,
                Thing::Object(_) => {
                    return Err(format!(
                        "`{}` is an object, not a port to pour into",
                        step.args[1]
                    ));
                }
            };
            let PlaceKind::Thread { seated, oil_port: true, .. } = &world.scene.places[p].kind
            else {
                return Err(format!("`{}` is not an oil port", cx.place_name(p)));
            };
            cx.require_held(i)?;
            if let Some(o) = world.occupant(p) {
                return Err(format!(
                    "`{}` is closed by `{}`: unscrew it first",
                    cx.place_name(p),
                    cx.name(o)
                ));
            }
            if world.container_oil_l[i] <= 1e-3 {
                return Err(format!("`{}` is empty", cx.name(i)));
            }
            let port = seated.to_pose().translation;
            let spout = world.scene.objects[i].spout.map_or(Pose::IDENTITY, |s| s.to_pose());
            let upright = world.scene.objects[i].pose.to_pose().rotation;
            // The spout 12 cm above the port, then tilt about the spout.
            let spout_at = port + Vector::Z * 0.12;
            let object_pose = Pose::from_parts(spout_at - upright * spout.translation, upright);
            let tool = cx.tool_for(i, &object_pose);
            cx.transit(tool, &mut m);
            m.push(Motion::Arc { point: spout_at, axis: Vector::X, angle_rad: 1.9 });
            m.push(Motion::Pour(Some(i)));
            m.push(Motion::Wait(1.2));
            m.push(Motion::Pour(None));
            m.push(Motion::Arc { point: spout_at, axis: Vector::X, angle_rad: -1.9 });
        }
        "open" | "close" => {
            let p = match cx.thing(&step.args[0])? {
                Thing::Place(p) => p,
                Thing::Object(_) => return Err(format!("`{}` has no door", step.args[0])),
            };
            let Some(d) = world.door_of(p) else {
                return Err(format!("`{}` has no door", cx.place_name(p)));
            };
            cx.require_empty()?;
            let opening = step.action == "open";
            if opening && !cx.door_closed(d) {
                return Err(format!("`{}` is already open", cx.place_name(p)));
            }
            if !opening && cx.door_closed(d) {
                return Err(format!("`{}` is already closed", cx.place_name(p)));
            }
            let handle = cx.handle_pose(d);
            if !cx.at(&backed_off(&handle, CLEARANCE_M)) && !cx.at(&handle) {
                return Err(format!(
                    "the gripper is not at the door of `{}`: move to it first",
                    cx.place_name(p)
                ));
            }
            let door = &world.doors[d];
            let angle = if opening { door.open_angle_rad } else { -world.door_angle(d) };
            m.push(Motion::Gripper(1.0));
            m.push(Motion::To(handle));
            m.push(Motion::Gripper(0.2));
            m.push(Motion::Attach(Grip::Door(d)));
            m.push(Motion::Arc { point: door.hinge_point, axis: door.axis, angle_rad: angle });
            m.push(Motion::Gripper(1.0));
            m.push(Motion::Detach);
            let end = crate::geometry::rotated_about(&handle, door.hinge_point, door.axis, angle);
            m.push(Motion::To(backed_off(&end, CLEARANCE_M)));
        }
        other => return Err(format!("the robot cannot `{other}`")),
    }
    Ok(m)
}
