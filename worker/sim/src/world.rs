//! The simulated world: rapier3d bodies for fixtures, objects and doors, a kinematic
//! gripper that holds what it closes on through a fixed joint, mounts (tubes, threads) as
//! fixed joints to their fixture, hinged doors as revolute joints, and the oil in the
//! engine. Deterministic: the same inputs give bit-identical states on every target.

use rapier3d::prelude::*;
use scene::{ObjectKind, Part, PlaceKind, SceneSpec, Shape};

use crate::geometry::{ToPose, angle_between, vec3};
use crate::sample::{Sample, pose7};

/// Physics steps per second.
pub const STEPS_PER_SEC: u32 = 120;
/// Physics steps per recorded sample (samples are taken at 30 Hz).
pub const STEPS_PER_SAMPLE: u32 = 4;

/// Collision groups: static fixtures, the engine, free objects, doors. Held and mounted
/// objects collide with nothing (the refinement's paths keep them clear).
const G_STATIC: Group = Group::GROUP_1;
const G_ENGINE: Group = Group::GROUP_2;
const G_OBJECT: Group = Group::GROUP_3;
const G_DOOR: Group = Group::GROUP_4;

/// Where oil is flowing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flow {
    /// No oil is flowing.
    #[default]
    None,
    /// Oil flows through the open port into the engine.
    IntoEngine,
    /// Oil is spilling outside the engine.
    Spilling,
}

/// What the gripper is closed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grip {
    /// An object (index into the scene's objects).
    Object(usize),
    /// A door (index into the world's doors).
    Door(usize),
}

/// A container's door in the world.
#[derive(Clone, Debug)]
pub(crate) struct Door {
    /// The container place's index.
    pub(crate) place: usize,
    pub(crate) body: RigidBodyHandle,
    pub(crate) hinge: ImpulseJointHandle,
    pub(crate) closed_rotation: Rotation,
    pub(crate) axis: Vector,
    pub(crate) hinge_point: Vector,
    pub(crate) open_angle_rad: f32,
    pub(crate) handle_in_door: Vector,
}

/// The simulated world.
pub struct World {
    pub(crate) scene: SceneSpec,
    pub(crate) phys: PhysicsWorld,
    fixture_bodies: Vec<RigidBodyHandle>,
    pub(crate) object_bodies: Vec<RigidBodyHandle>,
    pub(crate) doors: Vec<Door>,
    gripper: RigidBodyHandle,
    /// The commanded tool pose (the gripper follows it exactly; it is kinematic).
    pub(crate) tcp: Pose,
    /// Gripper opening, 0 closed .. 1 open.
    pub(crate) opening: f32,
    pub(crate) grip: Option<(Grip, ImpulseJointHandle)>,
    /// Per object: the mount (place index) it is fixed to, and the joint.
    pub(crate) mounts: Vec<Option<(usize, ImpulseJointHandle)>>,
    pub(crate) engine_oil_l: f32,
    pub(crate) container_oil_l: Vec<f32>,
    /// The container being poured from (tipped), if any.
    pub(crate) pouring: Option<usize>,
    /// Where the oil went in the last step.
    pub(crate) flow: Flow,
    /// Oil spilled outside the engine, litres.
    pub(crate) spilled_oil_l: f32,
    pub(crate) steps: u64,
}

/// Builds a collider for one part.
fn collider(part: &Part) -> ColliderBuilder {
    let local = part.pose.to_pose();
    let builder = match part.shape {
        Shape::Box { half_extents_m: [x, y, z] } => ColliderBuilder::cuboid(x, y, z),
        Shape::Cylinder { radius_m, half_height_m } => {
            // Parry's cylinders stand on y; ours on z.
            let to_z = Pose::from_rotation(Rotation::from_axis_angle(
                Vector::X,
                std::f32::consts::FRAC_PI_2,
            ));
            return ColliderBuilder::cylinder(half_height_m, radius_m).position(local * to_z);
        }
        Shape::Sphere { radius_m } => ColliderBuilder::ball(radius_m),
        Shape::Capsule { radius_m, half_height_m } => {
            ColliderBuilder::capsule_z(half_height_m, radius_m)
        }
    };
    builder.position(local)
}

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

fn free_object_groups() -> InteractionGroups {
    groups(G_OBJECT, G_STATIC | G_ENGINE | G_OBJECT | G_DOOR)
}

fn no_collisions() -> InteractionGroups {
    groups(Group::NONE, Group::NONE)
}

/// Why a world cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A reference the scene's validation should have caught.
    #[error("scene `{scene}`: {message}")]
    Scene {
        /// The scene.
        scene: String,
        /// What is missing.
        message: String,
    },
}

impl World {
    /// Builds the world of a (validated) scene, objects at their initial poses.
    pub fn new(scene: &SceneSpec) -> Result<World, WorldError> {
        let mut phys = PhysicsWorld { gravity: Vector::new(0.0, 0.0, -9.81), ..Default::default() };
        phys.integration_parameters.dt = 1.0 / STEPS_PER_SEC as f32;
        phys.integration_parameters.num_solver_iterations = 8;
        let mut fixture_bodies = Vec::new();
        for f in &scene.fixtures {
            let body = phys.insert_body(RigidBodyBuilder::fixed().pose(f.pose.to_pose()));
            let g = if f.engine { groups(G_ENGINE, G_OBJECT) } else { groups(G_STATIC, G_OBJECT) };
            for part in &f.parts {
                phys.insert_collider(collider(part).collision_groups(g).friction(0.9), Some(body));
            }
            fixture_bodies.push(body);
        }
        let mut object_bodies = Vec::new();
        for o in &scene.objects {
            let body = phys.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(o.pose.to_pose())
                    .linear_damping(0.5)
                    .angular_damping(2.0)
                    .ccd_enabled(true),
            );
            let volume: f32 = o.parts.iter().map(|p| shape_volume(&p.shape)).sum::<f32>().max(1e-6);
            let density = o.mass_kg / volume;
            for part in &o.parts {
                let c = collider(part)
                    .density(density)
                    .friction(0.9)
                    .restitution(0.0)
                    .collision_groups(free_object_groups());
                phys.insert_collider(c, Some(body));
            }
            object_bodies.push(body);
        }
        let gripper = phys
            .insert_body(RigidBodyBuilder::kinematic_position_based().pose(scene.home.to_pose()));
        let mut world = World {
            scene: scene.clone(),
            phys,
            fixture_bodies,
            object_bodies,
            doors: Vec::new(),
            gripper,
            tcp: scene.home.to_pose(),
            opening: 1.0,
            grip: None,
            mounts: vec![None; scene.objects.len()],
            engine_oil_l: scene.oil.map_or(0.0, |o| o.engine_l),
            container_oil_l: scene.objects.iter().map(|o| o.oil_l).collect(),
            pouring: None,
            flow: Flow::None,
            spilled_oil_l: 0.0,
            steps: 0,
        };
        for (pi, place) in scene.places.iter().enumerate() {
            if let PlaceKind::Container { fixture, door: Some(d), .. } = &place.kind {
                let fi = world.fixture_index(fixture)?;
                let hinge_point = vec3(d.hinge_m);
                let axis = vec3(d.axis).normalize_or_zero();
                let body = world.phys.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(hinge_point)
                        .angular_damping(4.0)
                        .linear_damping(1.0),
                );
                for part in &d.parts {
                    let c =
                        collider(part).density(300.0).collision_groups(groups(G_DOOR, G_OBJECT));
                    world.phys.insert_collider(c, Some(body));
                }
                let fixture_pose = *world.phys.bodies[world.fixture_bodies[fi]].position();
                let anchor_in_fixture = fixture_pose.inverse_transform_point(hinge_point);
                let (lo, hi) = if d.open_angle_rad < 0.0 {
                    (d.open_angle_rad, 0.0)
                } else {
                    (0.0, d.open_angle_rad)
                };
                let joint = RevoluteJointBuilder::new(axis)
                    .local_anchor1(anchor_in_fixture)
                    .local_anchor2(Vector::ZERO)
                    .limits([lo, hi])
                    .motor_position(0.0, 50.0, 10.0)
                    .contacts_enabled(false);
                let hinge = world.phys.insert_impulse_joint(world.fixture_bodies[fi], body, joint);
                world.doors.push(Door {
                    place: pi,
                    body,
                    hinge,
                    closed_rotation: Rotation::IDENTITY,
                    axis,
                    hinge_point,
                    open_angle_rad: d.open_angle_rad,
                    handle_in_door: vec3(d.handle_m),
                });
            }
        }
        for (oi, o) in scene.objects.iter().enumerate() {
            if let Some(m) = &o.mounted_on {
                let pi = scene.places.iter().position(|p| &p.name == m).ok_or_else(|| {
                    WorldError::Scene {
                        scene: scene.name.clone(),
                        message: format!("unknown mount `{m}`"),
                    }
                })?;
                world.mount(oi, pi)?;
            }
        }
        Ok(world)
    }

    fn fixture_index(&self, name: &str) -> Result<usize, WorldError> {
        self.scene.fixtures.iter().position(|f| f.name == name).ok_or_else(|| WorldError::Scene {
            scene: self.scene.name.clone(),
            message: format!("unknown fixture `{name}`"),
        })
    }

    /// An independent copy of the world in its current state, to try steps in without
    /// changing this one. The copy's solver starts with fresh scratch buffers (contacts and
    /// their warm-start impulses are copied), so it runs deterministically but not
    /// necessarily bit for bit like the original would.
    pub fn fork(&self) -> World {
        let p = &self.phys;
        let phys = PhysicsWorld {
            gravity: p.gravity,
            integration_parameters: p.integration_parameters,
            islands: p.islands.clone(),
            broad_phase: p.broad_phase.clone(),
            narrow_phase: p.narrow_phase.clone(),
            bodies: p.bodies.clone(),
            colliders: p.colliders.clone(),
            impulse_joints: p.impulse_joints.clone(),
            multibody_joints: p.multibody_joints.clone(),
            soft_bodies: p.soft_bodies.clone(),
            ccd_solver: p.ccd_solver.clone(),
            ..PhysicsWorld::default()
        };
        World {
            scene: self.scene.clone(),
            phys,
            fixture_bodies: self.fixture_bodies.clone(),
            object_bodies: self.object_bodies.clone(),
            doors: self.doors.clone(),
            gripper: self.gripper,
            tcp: self.tcp,
            opening: self.opening,
            grip: self.grip,
            mounts: self.mounts.clone(),
            engine_oil_l: self.engine_oil_l,
            container_oil_l: self.container_oil_l.clone(),
            pouring: self.pouring,
            flow: self.flow,
            spilled_oil_l: self.spilled_oil_l,
            steps: self.steps,
        }
    }

    /// The scene this world was built from.
    pub fn scene(&self) -> &SceneSpec {
        &self.scene
    }

    /// Advances one physics step, moving the gripper to the commanded tool pose.
    pub fn step(&mut self) {
        if let Some(body) = self.phys.bodies.get_mut(self.gripper) {
            body.set_next_kinematic_position(self.tcp);
        }
        self.flow = Flow::None;
        if let Some(c) = self.pouring {
            self.flow = self.flow_from(c);
            let dt = 1.0 / STEPS_PER_SEC as f32;
            let rate = self.scene.oil.map_or(0.0, |o| o.flow_l_per_s) * dt;
            let moved = rate.min(self.container_oil_l.get(c).copied().unwrap_or(0.0));
            match self.flow {
                Flow::None => {}
                Flow::IntoEngine => {
                    self.container_oil_l[c] -= moved;
                    self.engine_oil_l += moved;
                }
                Flow::Spilling => {
                    self.container_oil_l[c] -= moved;
                    self.spilled_oil_l += moved;
                }
            }
        }
        self.phys.step();
        self.steps += 1;
    }

    /// Where oil from container `c` goes now: nowhere unless it is tipped over (more than
    /// 60° from upright) and has oil; into the engine when its spout is within 3 cm
    /// (horizontally, and at most 20 cm above) of an open oil port; elsewhere it spills.
    fn flow_from(&self, c: usize) -> Flow {
        let pose = self.object_pose(c);
        let tilt = libm::acosf((pose.rotation * Vector::Z).z.clamp(-1.0, 1.0));
        if tilt < std::f32::consts::FRAC_PI_3
            || self.container_oil_l.get(c).is_none_or(|l| *l <= 0.0)
        {
            return Flow::None;
        }
        let spout = pose * self.scene.objects[c].spout.map_or(Vector::ZERO, |s| vec3(s.xyz_m));
        let into_port = self.scene.places.iter().enumerate().any(|(p, place)| match &place.kind {
            PlaceKind::Thread { seated, oil_port: true, .. } => {
                let port = vec3(seated.xyz_m);
                let horizontal = Vector::new(spout.x - port.x, spout.y - port.y, 0.0).length();
                let above = spout.z - port.z;
                self.occupant(p).is_none() && horizontal <= 0.03 && (0.0..=0.2).contains(&above)
            }
            _ => false,
        });
        if into_port { Flow::IntoEngine } else { Flow::Spilling }
    }

    /// The gripper's tool pose in the world.
    pub fn tcp(&self) -> Pose {
        self.tcp
    }

    /// Seconds simulated since the world was built.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 / f64::from(STEPS_PER_SEC)
    }

    /// The current pose of object `i`.
    pub fn object_pose(&self, i: usize) -> Pose {
        self.phys.bodies.get(self.object_bodies[i]).map_or(Pose::IDENTITY, |b| *b.position())
    }

    /// The hinge angle of door `d`, radians (signed about its axis; 0 closed).
    pub fn door_angle(&self, d: usize) -> f32 {
        let door = &self.doors[d];
        let rot = self.phys.bodies.get(door.body).map_or(Rotation::IDENTITY, |b| *b.rotation());
        let rel = rot * door.closed_rotation.inverse();
        let s = Vector::new(rel.x, rel.y, rel.z).dot(door.axis);
        2.0 * libm::atan2f(s, rel.w)
    }

    /// The world position of door `d`'s handle.
    pub fn handle_position(&self, d: usize) -> Vector {
        let door = &self.doors[d];
        self.phys
            .bodies
            .get(door.body)
            .map_or(door.hinge_point, |b| b.position().transform_point(door.handle_in_door))
    }

    /// The door of container place `place`, if it has one.
    pub fn door_of(&self, place: usize) -> Option<usize> {
        self.doors.iter().position(|d| d.place == place)
    }

    /// Closes the gripper on `grip`, holding it through a fixed joint from here on.
    pub(crate) fn attach(&mut self, grip: Grip) {
        let body = match grip {
            Grip::Object(i) => self.object_bodies[i],
            Grip::Door(d) => self.doors[d].body,
        };
        let body_pose = self.phys.bodies.get(body).map_or(Pose::IDENTITY, |b| *b.position());
        let gripper_in_body = body_pose.inverse() * self.tcp;
        let joint = FixedJointBuilder::new()
            .local_frame1(Pose::IDENTITY)
            .local_frame2(gripper_in_body)
            .contacts_enabled(false);
        let handle = self.phys.insert_impulse_joint(self.gripper, body, joint);
        match grip {
            Grip::Object(i) => self.set_object_collisions(i, false),
            Grip::Door(d) => self.set_door_motor(d, None),
        }
        self.grip = Some((grip, handle));
    }

    /// Opens the gripper's hold (the object stays where it is, subject to physics).
    pub(crate) fn detach(&mut self) {
        if let Some((grip, handle)) = self.grip.take() {
            self.phys.remove_impulse_joint(handle);
            match grip {
                Grip::Object(i) => {
                    if self.mounts[i].is_none() {
                        self.set_object_collisions(i, true);
                    }
                    if let Some(b) = self.phys.bodies.get_mut(self.object_bodies[i]) {
                        b.set_linvel(Vector::ZERO, true);
                        b.set_angvel(Vector::ZERO, true);
                    }
                }
                Grip::Door(d) => {
                    let angle = self.door_angle(d);
                    self.set_door_motor(d, Some(angle));
                }
            }
        }
    }

    fn set_door_motor(&mut self, d: usize, target: Option<f32>) {
        let hinge = self.doors[d].hinge;
        if let Some(j) = self.phys.impulse_joints.get_mut(hinge, true) {
            match target {
                Some(a) => j.data.set_motor_position(JointAxis::AngX, a, 50.0, 10.0),
                None => j.data.set_motor_position(JointAxis::AngX, 0.0, 0.0, 0.5),
            };
        }
    }

    fn set_object_collisions(&mut self, i: usize, on: bool) {
        let g = if on { free_object_groups() } else { no_collisions() };
        let colliders: Vec<ColliderHandle> = self
            .phys
            .bodies
            .get(self.object_bodies[i])
            .map(|b| b.colliders().to_vec())
            .unwrap_or_default();
        for c in colliders {
            if let Some(col) = self.phys.colliders.get_mut(c) {
                col.set_collision_groups(g);
            }
        }
    }

    /// Fixes object `i` to mount place `place` at the place's seated pose.
    pub(crate) fn mount(&mut self, i: usize, place: usize) -> Result<(), WorldError> {
        let (fixture, seated) = match &self.scene.places[place].kind {
            PlaceKind::Tube { fixture, seated, .. } | PlaceKind::Thread { fixture, seated, .. } => {
                (fixture.clone(), seated.to_pose())
            }
            _ => {
                return Err(WorldError::Scene {
                    scene: self.scene.name.clone(),
                    message: format!("`{}` is not a mount", self.scene.places[place].name),
                });
            }
        };
        let fi = self.fixture_index(&fixture)?;
        let fixture_pose =
            self.phys.bodies.get(self.fixture_bodies[fi]).map_or(Pose::IDENTITY, |b| *b.position());
        let joint = FixedJointBuilder::new()
            .local_frame1(fixture_pose.inverse() * seated)
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false);
        let handle =
            self.phys.insert_impulse_joint(self.fixture_bodies[fi], self.object_bodies[i], joint);
        self.set_object_collisions(i, false);
        self.mounts[i] = Some((place, handle));
        Ok(())
    }

    /// Frees object `i` from its mount (it stays held if the gripper holds it).
    pub(crate) fn unmount(&mut self, i: usize) {
        if let Some((_, handle)) = self.mounts[i].take() {
            self.phys.remove_impulse_joint(handle);
            let held = matches!(self.grip, Some((Grip::Object(h), _)) if h == i);
            if !held {
                self.set_object_collisions(i, true);
            }
        }
    }

    /// The object the gripper holds, if any.
    pub fn held_object(&self) -> Option<usize> {
        match self.grip {
            Some((Grip::Object(i), _)) => Some(i),
            _ => None,
        }
    }

    /// The door the gripper holds, if any.
    pub fn held_door(&self) -> Option<usize> {
        match self.grip {
            Some((Grip::Door(d), _)) => Some(d),
            _ => None,
        }
    }

    /// The object fastened or inserted in mount place `place`, if any.
    pub fn occupant(&self, place: usize) -> Option<usize> {
        self.mounts.iter().position(|m| m.is_some_and(|(p, _)| p == place))
    }

    /// The current state, as recorded.
    pub fn sample(&self) -> Sample {
        Sample {
            t_s: self.time_s() as f32,
            tcp: pose7(&self.tcp),
            gripper: self.opening,
            objects: (0..self.object_bodies.len()).map(|i| pose7(&self.object_pose(i))).collect(),
            doors: (0..self.doors.len()).map(|d| self.door_angle(d)).collect(),
            held: self.held_object().map(|i| i as u16),
            held_door: self.held_door().map(|d| d as u16),
            mounts: self.mounts.iter().map(|m| m.map(|(p, _)| p as u16)).collect(),
            engine_oil_l: self.engine_oil_l,
            container_oil_l: self.container_oil_l.clone(),
            flow: self.flow,
            spilled_oil_l: self.spilled_oil_l,
        }
    }

    /// The kind of object `i`.
    pub fn kind(&self, i: usize) -> ObjectKind {
        self.scene.objects[i].kind
    }

    /// How far the gripper's tool pose is from `pose` (metres, radians).
    pub fn tcp_error(&self, pose: &Pose) -> (f32, f32) {
        (
            (self.tcp.translation - pose.translation).length(),
            angle_between(self.tcp.rotation, pose.rotation),
        )
    }
}

fn shape_volume(shape: &Shape) -> f32 {
    use std::f32::consts::PI;
    match *shape {
        Shape::Box { half_extents_m: [x, y, z] } => 8.0 * x * y * z,
        Shape::Cylinder { radius_m, half_height_m } => {
            PI * radius_m * radius_m * 2.0 * half_height_m
        }
        Shape::Sphere { radius_m } => 4.0 / 3.0 * PI * radius_m.powi(3),
        Shape::Capsule { radius_m, half_height_m } => {
            PI * radius_m * radius_m * 2.0 * half_height_m + 4.0 / 3.0 * PI * radius_m.powi(3)
        }
    }
}
