//! Triangle meshes of the primitive shapes, tessellated deterministically on the CPU.

use std::f32::consts::{PI, TAU};

use scene::{Shape, mat4::Vec3};

/// The number of segments around the axis of round shapes.
pub const ROUND_SEGMENTS: u32 = 32;
/// The number of latitude bands of a sphere (a capsule has one more, its cylinder).
pub const SPHERE_BANDS: u32 = 16;

/// An indexed triangle mesh in the shape's frame. Triangles wind counter-clockwise when
/// seen from outside; normals are unit length (smooth on curved surfaces, flat on faces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, in metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

/// One ring of vertices of a surface of revolution about local z.
#[derive(Clone, Copy, Debug)]
struct Ring {
    /// The distance from the axis, in metres.
    radius_m: f32,
    /// The height along the axis, in metres.
    z_m: f32,
    /// The normal's component away from the axis.
    normal_radial: f32,
    /// The normal's component along the axis.
    normal_z: f32,
    /// Whether the ring is a single point on the axis (its triangles would be degenerate).
    pole: bool,
}

impl Mesh {
    /// Tessellates a shape.
    #[must_use]
    pub fn from_shape(shape: &Shape) -> Mesh {
        match *shape {
            Shape::Box { half_extents_m } => Mesh::cuboid(half_extents_m),
            Shape::Cylinder { radius_m, half_height_m } => Mesh::cylinder(radius_m, half_height_m),
            Shape::Sphere { radius_m } => Mesh::capsule_like(radius_m, None),
            Shape::Capsule { radius_m, half_height_m } => {
                Mesh::capsule_like(radius_m, Some(half_height_m))
            }
        }
    }

    /// The number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    fn push_vertex(&mut self, position: Vec3, normal: Vec3) -> u32 {
        // Meshes stay far below u32::MAX vertices; saturating keeps this panic-free.
        let index = u32::try_from(self.positions.len()).unwrap_or(u32::MAX);
        self.positions.push(position);
        self.normals.push(normal);
        index
    }

    /// A box: 6 faces of 4 vertices with flat normals, 12 triangles.
    fn cuboid(half_extents_m: Vec3) -> Mesh {
        let [hx, hy, hz] = half_extents_m;
        // (normal, u, v) with u x v = normal, so (-u-v, +u-v, +u+v, -u+v) is counter-clockwise.
        let faces: [(Vec3, Vec3, Vec3); 6] = [
            ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            ([-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            ([0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        let mut mesh = Mesh::default();
        for (n, u, v) in faces {
            let corner = |su: f32, sv: f32| -> Vec3 {
                [
                    (n[0] + su * u[0] + sv * v[0]) * hx,
                    (n[1] + su * u[1] + sv * v[1]) * hy,
                    (n[2] + su * u[2] + sv * v[2]) * hz,
                ]
            };
            let first = mesh.push_vertex(corner(-1.0, -1.0), n);
            mesh.push_vertex(corner(1.0, -1.0), n);
            mesh.push_vertex(corner(1.0, 1.0), n);
            mesh.push_vertex(corner(-1.0, 1.0), n);
            mesh.indices.extend([first, first + 1, first + 2, first, first + 2, first + 3]);
        }
        mesh
    }

    /// A closed cylinder: a smooth side and two flat caps, `4 * ROUND_SEGMENTS` triangles.
    fn cylinder(radius_m: f32, half_height_m: f32) -> Mesh {
        let mut mesh = Mesh::default();
        let side =
            |z_m: f32| Ring { radius_m, z_m, normal_radial: 1.0, normal_z: 0.0, pole: false };
        mesh.lathe(&[side(half_height_m), side(-half_height_m)]);
        mesh.disc(radius_m, half_height_m, 1.0);
        mesh.disc(radius_m, -half_height_m, -1.0);
        mesh
    }

    /// A UV sphere (`half_height_m` is `None`) or a capsule: hemispheres at `±half_height_m`
    /// joined by a cylinder. Smooth normals throughout.
    fn capsule_like(radius_m: f32, half_height_m: Option<f32>) -> Mesh {
        let bands = SPHERE_BANDS;
        let ring = |polar_rad: f32, z_offset_m: f32, pole: bool| {
            let (sin, cos) = polar_rad.sin_cos();
            Ring {
                radius_m: radius_m * sin,
                z_m: radius_m * cos + z_offset_m,
                normal_radial: sin,
                normal_z: cos,
                pole,
            }
        };
        let polar = |i: u32| PI * i as f32 / bands as f32;
        let mut rings = Vec::new();
        match half_height_m {
            None => {
                rings.extend((0..=bands).map(|i| ring(polar(i), 0.0, i == 0 || i == bands)));
            }
            Some(h) => {
                let half = bands / 2;
                rings.extend((0..=half).map(|i| ring(polar(i), h, i == 0)));
                rings.extend((half..=bands).map(|i| ring(polar(i), -h, i == bands)));
            }
        }
        // Make the equator rings exact (sin(pi/2) may round) so the capsule side is vertical.
        for r in &mut rings {
            if (r.normal_z).abs() < 1e-6 {
                r.normal_z = 0.0;
                r.normal_radial = 1.0;
                r.radius_m = radius_m;
            }
        }
        let mut mesh = Mesh::default();
        mesh.lathe(&rings);
        mesh
    }

    /// Appends a surface of revolution through `rings`, from the top (+z) down.
    fn lathe(&mut self, rings: &[Ring]) {
        let segments = ROUND_SEGMENTS;
        let first = u32::try_from(self.positions.len()).unwrap_or(u32::MAX);
        for ring in rings {
            for j in 0..=segments {
                // The seam vertex is repeated (j = segments) with the exact angle 0.
                let azimuth_rad =
                    if j == segments { 0.0 } else { TAU * j as f32 / segments as f32 };
                let (sin, cos) = azimuth_rad.sin_cos();
                let position = [ring.radius_m * cos, ring.radius_m * sin, ring.z_m];
                let normal = [ring.normal_radial * cos, ring.normal_radial * sin, ring.normal_z];
                self.push_vertex(position, normal);
            }
        }
        let stride = segments + 1;
        for (i, pair) in rings.windows(2).enumerate() {
            let row = first + i as u32 * stride;
            for j in 0..segments {
                let (a, b) = (row + j, row + j + 1);
                let (c, d) = (a + stride, b + stride);
                // Seen from outside, a-b runs to the right along the upper ring.
                if !pair[1].pole {
                    self.indices.extend([a, c, d]);
                }
                if !pair[0].pole {
                    self.indices.extend([a, d, b]);
                }
            }
        }
    }

    /// Appends a flat disc at height `z_m` facing `normal_z` (+1 up, -1 down).
    fn disc(&mut self, radius_m: f32, z_m: f32, normal_z: f32) {
        let segments = ROUND_SEGMENTS;
        let normal = [0.0, 0.0, normal_z];
        let centre = self.push_vertex([0.0, 0.0, z_m], normal);
        for j in 0..=segments {
            let azimuth_rad = if j == segments { 0.0 } else { TAU * j as f32 / segments as f32 };
            let (sin, cos) = azimuth_rad.sin_cos();
            self.push_vertex([radius_m * cos, radius_m * sin, z_m], normal);
        }
        for j in 0..segments {
            let (a, b) = (centre + 1 + j, centre + 2 + j);
            if normal_z > 0.0 {
                self.indices.extend([centre, a, b]);
            } else {
                self.indices.extend([centre, b, a]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::mat4::{add, cross, dot, length, scale, sub};

    const S: usize = ROUND_SEGMENTS as usize;
    const B: usize = SPHERE_BANDS as usize;

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::Box { half_extents_m: [0.3, 0.2, 0.1] },
            Shape::Cylinder { radius_m: 0.05, half_height_m: 0.1 },
            Shape::Sphere { radius_m: 0.07 },
            Shape::Capsule { radius_m: 0.04, half_height_m: 0.1 },
        ]
    }

    #[test]
    fn vertex_and_triangle_counts() {
        let counts: Vec<(usize, usize)> = shapes()
            .iter()
            .map(|s| {
                let m = Mesh::from_shape(s);
                (m.positions.len(), m.triangle_count())
            })
            .collect();
        assert_eq!(
            counts,
            vec![
                (24, 12),
                (4 * (S + 1) + 2, 4 * S),
                ((B + 1) * (S + 1), S * (2 * B - 2)),
                ((B + 2) * (S + 1), 2 * S * B),
            ]
        );
    }

    #[test]
    fn normals_are_unit_and_indices_in_range() {
        for shape in shapes() {
            let m = Mesh::from_shape(&shape);
            assert_eq!(m.positions.len(), m.normals.len());
            for n in &m.normals {
                assert!((length(*n) - 1.0).abs() < 1e-5, "{shape:?}: |n| = {}", length(*n));
            }
            assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()));
        }
    }

    #[test]
    fn triangles_wind_counter_clockwise_seen_from_outside() {
        for shape in shapes() {
            let m = Mesh::from_shape(&shape);
            for t in m.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
                let face_normal = cross(sub(b, a), sub(c, a));
                let vertex_normals = [0, 1, 2].map(|k| m.normals[t[k] as usize]);
                let mean = scale(
                    add(add(vertex_normals[0], vertex_normals[1]), vertex_normals[2]),
                    1.0 / 3.0,
                );
                assert!(length(face_normal) > 1e-9, "{shape:?}: degenerate triangle {t:?}");
                assert!(dot(face_normal, mean) > 0.0, "{shape:?}: triangle {t:?} winds inward");
                // Every shape is convex and centred on the origin: faces point away from it.
                let centroid = scale(add(add(a, b), c), 1.0 / 3.0);
                assert!(dot(face_normal, centroid) > 0.0, "{shape:?}: triangle {t:?} faces inward");
            }
        }
    }

    #[test]
    fn tessellation_is_deterministic_and_sized() {
        let shape = Shape::Capsule { radius_m: 0.04, half_height_m: 0.1 };
        assert_eq!(Mesh::from_shape(&shape), Mesh::from_shape(&shape));
        let m = Mesh::from_shape(&shape);
        let top = m.positions.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
        let widest = m.positions.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f32::max);
        assert!((top - 0.14).abs() < 1e-6 && (widest - 0.04).abs() < 1e-6);
    }
}
