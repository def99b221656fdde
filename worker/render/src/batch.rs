//! The CPU side of drawing a scene: world-space vertices, indices and uniforms, ready to
//! upload (no GPU types here, so it is tested without an adapter).

use scene::{
    LightFrame, Scene,
    mat4::{Mat4, Vec3, add, dot, normalize, scale, sub},
};

use crate::{error::RenderError, mesh::Mesh};

/// The bytes of one vertex: position (3 f32), normal (3 f32), linear RGBA colour (4 f32).
pub const VERTEX_STRIDE_BYTES: u64 = 40;
/// The bytes of the uniform block `Globals` in `shader.wgsl`.
pub const UNIFORM_BYTES: u64 = 112;

/// A scene flattened into one vertex and index list: opaque primitives first, then the
/// translucent ones from far to near.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// Interleaved little-endian vertices, [`VERTEX_STRIDE_BYTES`] each.
    pub vertex_bytes: Vec<u8>,
    /// Triangle indices into the vertices.
    pub indices: Vec<u32>,
    /// The number of indices (from the start) that belong to opaque primitives.
    pub opaque_index_count: u32,
    /// The column-major world-to-clip matrix.
    pub clip_from_world: Mat4,
    /// The unit direction toward the key light, in the world.
    pub toward_key_world: Vec3,
    /// The key light's linear RGB.
    pub key_rgb: [f32; 3],
    /// The ambient light's linear RGB.
    pub ambient_rgb: [f32; 3],
    /// The background as sRGB components.
    pub background_srgb: [f32; 3],
}

/// Converts one sRGB component in `[0, 1]` to linear light.
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.0 };
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

impl Batch {
    /// Flattens `scene`.
    ///
    /// # Errors
    /// [`RenderError::InvalidScene`] for a bad camera, a degenerate pose, a negative or
    /// non-finite size or colour, or more vertices than 32-bit indices reach.
    pub fn build(scene: &Scene) -> Result<Batch, RenderError> {
        let camera = &scene.camera;
        camera.validate()?;
        let axes = camera.axes()?;
        let clip_from_world = camera.clip_from_world()?;

        let mut placed = Vec::with_capacity(scene.objects.len());
        for (index, object) in scene.objects.iter().enumerate() {
            let context = |what: String| match &object.label {
                Some(label) => RenderError::invalid(format!("object {index} ({label}): {what}")),
                None => RenderError::invalid(format!("object {index}: {what}")),
            };
            object.shape.validate().map_err(context)?;
            let pose = object
                .world_from_shape
                .normalized()
                .ok_or_else(|| context("world_from_shape is degenerate".to_owned()))?;
            if !object.color_rgba.iter().all(|c| c.is_finite()) {
                return Err(context("color_rgba is not finite".to_owned()));
            }
            let alpha = object.color_rgba[3].clamp(0.0, 1.0);
            if alpha <= 0.0 {
                continue;
            }
            // Distance along the view direction, for sorting translucent objects.
            let depth_m = -dot(sub(pose.translation_m, camera.eye_m), axes.back);
            placed.push((index, pose, alpha, depth_m));
        }
        // Opaque objects in scene order, then translucent ones far to near (stable, so ties
        // keep scene order and the result is deterministic).
        let (opaque, mut translucent): (Vec<_>, Vec<_>) =
            placed.into_iter().partition(|(_, _, alpha, _)| *alpha >= 1.0);
        translucent.sort_by(|a, b| b.3.total_cmp(&a.3));

        let mut batch = Batch {
            vertex_bytes: Vec::new(),
            indices: Vec::new(),
            opaque_index_count: 0,
            clip_from_world,
            toward_key_world: [0.0, 0.0, 1.0],
            key_rgb: scene.lights.key_rgb.map(|c| c.max(0.0)),
            ambient_rgb: scene.lights.ambient_rgb.map(|c| c.max(0.0)),
            background_srgb: scene
                .background_rgb
                .map(|c| if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.0 }),
        };
        for (position, (index, pose, alpha, _)) in opaque.iter().chain(&translucent).enumerate() {
            if position == opaque.len() {
                batch.opaque_index_count = index_count(&batch.indices)?;
            }
            let object = &scene.objects[*index];
            let [r, g, b, _] = object.color_rgba;
            let color = [srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), *alpha];
            let mesh = Mesh::from_shape(&object.shape);
            let first = u32::try_from(batch.vertex_bytes.len() as u64 / VERTEX_STRIDE_BYTES)
                .map_err(|_| RenderError::invalid("the scene has too many vertices"))?;
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let p = pose.transform_point(*p);
                let n = pose.rotate(*n);
                for value in p.iter().chain(&n).chain(&color) {
                    batch.vertex_bytes.extend_from_slice(&value.to_le_bytes());
                }
            }
            for i in &mesh.indices {
                let i = first
                    .checked_add(*i)
                    .ok_or_else(|| RenderError::invalid("the scene has too many vertices"))?;
                batch.indices.push(i);
            }
        }
        if translucent.is_empty() {
            batch.opaque_index_count = index_count(&batch.indices)?;
        }

        let lights = &scene.lights;
        let toward = normalize(lights.toward_key)
            .ok_or_else(|| RenderError::invalid("lights.toward_key is zero or not finite"))?;
        batch.toward_key_world = match lights.key_frame {
            LightFrame::World => toward,
            LightFrame::Camera => add(
                add(scale(axes.right, toward[0]), scale(axes.up, toward[1])),
                scale(axes.back, toward[2]),
            ),
        };
        if !batch.key_rgb.iter().chain(&batch.ambient_rgb).all(|c| c.is_finite()) {
            return Err(RenderError::invalid("light intensities must be finite"));
        }
        Ok(batch)
    }

    /// The number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> u64 {
        self.vertex_bytes.len() as u64 / VERTEX_STRIDE_BYTES
    }

    /// The uniform block `Globals` of `shader.wgsl`; `encode_srgb` asks the shader to
    /// encode its output (for render targets that are not `*Srgb` formats).
    #[must_use]
    pub fn uniform_bytes(&self, encode_srgb: bool) -> Vec<u8> {
        let mut bytes = self.clip_from_world.to_le_bytes();
        let [tx, ty, tz] = self.toward_key_world;
        let [kr, kg, kb] = self.key_rgb;
        let [ar, ag, ab] = self.ambient_rgb;
        let flag = if encode_srgb { 1.0 } else { 0.0 };
        for value in [tx, ty, tz, 0.0, kr, kg, kb, 0.0, ar, ag, ab, flag] {
            bytes.extend_from_slice(&f32::to_le_bytes(value));
        }
        bytes
    }

    /// The clear colour: linear for an sRGB target (the hardware encodes it), else sRGB.
    #[must_use]
    pub fn clear_rgb(&self, target_is_srgb: bool) -> [f64; 3] {
        self.background_srgb.map(|c| f64::from(if target_is_srgb { srgb_to_linear(c) } else { c }))
    }
}

fn index_count(indices: &[u32]) -> Result<u32, RenderError> {
    u32::try_from(indices.len())
        .map_err(|_| RenderError::invalid("the scene has too many triangles"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::{Camera, Pose, Primitive, Shape};

    fn scene() -> Scene {
        let camera = Camera::look_at([3.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.9, 64, 48);
        let mut scene = Scene::new(camera);
        let cube = Shape::Box { half_extents_m: [0.1; 3] };
        scene.objects.push(Primitive::new(cube, Pose::IDENTITY, [1.0, 0.0, 0.0]));
        let mut near =
            Primitive::new(cube, Pose::from_translation([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        near.color_rgba[3] = 0.5;
        let mut far =
            Primitive::new(cube, Pose::from_translation([-1.0, 0.0, 0.0]), [0.0, 0.0, 1.0]);
        far.color_rgba[3] = 0.5;
        scene.objects.extend([near, far]);
        scene.objects.push(Primitive::new(cube, Pose::IDENTITY, [1.0, 1.0, 1.0]));
        scene
    }

    fn vertex_color(batch: &Batch, vertex: u32) -> [f32; 4] {
        let start = vertex as usize * VERTEX_STRIDE_BYTES as usize + 24;
        let f = |k: usize| {
            let b = &batch.vertex_bytes[start + 4 * k..start + 4 * k + 4];
            f32::from_le_bytes([b[0], b[1], b[2], b[3]])
        };
        [f(0), f(1), f(2), f(3)]
    }

    #[test]
    fn opaque_first_then_translucent_far_to_near() {
        let batch = Batch::build(&scene()).unwrap();
        assert_eq!(batch.vertex_count(), 4 * 24);
        assert_eq!(batch.indices.len(), 4 * 36);
        assert_eq!(batch.opaque_index_count, 2 * 36);
        let first_of_object = |k: usize| batch.indices[k * 36];
        assert_eq!(vertex_color(&batch, first_of_object(0)), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(vertex_color(&batch, first_of_object(1)), [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(vertex_color(&batch, first_of_object(2)), [0.0, 0.0, 1.0, 0.5], "far one first");
        assert_eq!(vertex_color(&batch, first_of_object(3)), [0.0, 1.0, 0.0, 0.5]);
        assert_eq!(batch.uniform_bytes(false).len() as u64, UNIFORM_BYTES);
    }

    #[test]
    fn the_default_key_light_is_above_and_in_front() {
        let batch = Batch::build(&scene()).unwrap();
        let toward = batch.toward_key_world;
        assert!(toward[2] > 0.0 && toward[0] > 0.0, "{toward:?}");
    }

    #[test]
    fn bad_objects_are_named_in_the_error() {
        let mut scene = scene();
        scene.objects[1].world_from_shape.rotation_xyzw = [0.0; 4];
        scene.objects[1].label = Some("mug".to_owned());
        let error = Batch::build(&scene).unwrap_err().to_string();
        assert!(error.contains("object 1 (mug)"), "{error}");
    }

    #[test]
    fn srgb_conversion_matches_known_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.5) - 0.214).abs() < 1e-3);
        assert_eq!(srgb_to_linear(f32::NAN), 0.0);
    }
}
