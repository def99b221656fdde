//! The scene vocabulary the simulator, the renderer, the matcher, the demo format and the
//! browser share: rigid poses and quaternions, shapes, scene files (fixtures, objects with
//! parts, places, oil, camera), and drawable scenes (primitives, a camera, lights); and the
//! one seeded generator and digest the engine's crates use (`rng`).
//!
//! Two kinds of scene: a [`SceneSpec`] describes a world as a scene file writes it (bodies
//! made of [`Part`]s placed by [`PoseSpec`]s, the mechanisms' places); a [`Scene`] is what one
//! image is drawn from ([`Primitive`]s placed by [`Pose`]s, a [`Camera`], [`Lights`]). The
//! simulator turns the first into the second for a state (`sim::frame`); the renderer draws
//! the second.
//!
//! **API boundary.** Plain serde data and small scalar math: no physics, no GPU, no I/O, so
//! a page can read and draw a scene without linking either.
//!
//! ```
//! use scene::{Pose, Primitive, Scene, SceneSpec, Shape};
//!
//! let camera = scene::CameraSpec {
//!     eye_m: [1.5, -1.5, 1.2],
//!     target_m: [0.0, 0.0, 0.3],
//!     fov_y_rad: 0.8,
//!     width_px: 64,
//!     height_px: 48,
//! };
//! let mut picture = Scene::new(camera.to_camera());
//! let cube = Shape::Box { half_extents_m: [0.1; 3] };
//! picture.objects.push(Primitive::new(cube, Pose::from_translation([0.0, 0.0, 0.3]), [1.0; 3]));
//! let pixel = picture.camera.project_to_pixel(camera.target_m).unwrap();
//! assert!((pixel[0] - 31.5).abs() < 1e-3 && (pixel[1] - 23.5).abs() < 1e-3);
//! assert!(SceneSpec::from_json("empty", "{}").is_err());
//! ```

pub mod camera;
pub mod error;
pub mod fixture;
pub mod lights;
pub mod mat4;
pub mod object;
pub mod oil;
pub mod part;
pub mod place;
pub mod pose;
pub mod pose_spec;
pub mod primitive;
pub mod rng;
pub mod scene;
pub mod shape;
pub mod spec;

pub use camera::{Camera, CameraAxes, CameraSpec, Intrinsics};
pub use error::{CameraError, SceneError};
pub use fixture::FixtureSpec;
pub use lights::{LightFrame, Lights};
pub use mat4::{Mat4, Vec3};
pub use object::{ObjectKind, ObjectSpec};
pub use oil::{GaugeSpec, OilSpec};
pub use part::Part;
pub use place::{DoorSpec, PlaceKind, PlaceSpec};
pub use pose::{
    Pose, QUAT_IDENTITY, quat_conjugate, quat_from_axis_angle, quat_mul, quat_normalize,
    quat_rotate,
};
pub use pose_spec::PoseSpec;
pub use primitive::Primitive;
pub use rng::{Fnv1a64, SplitMix64, seeded_index};
pub use scene::Scene;
pub use shape::Shape;
pub use spec::{InspectZone, SceneSpec};
