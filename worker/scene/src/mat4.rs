//! Column-major 4x4 matrices and the small vector helpers the camera and tessellation use.

/// A 3-vector of metres or a direction.
pub type Vec3 = [f32; 3];

/// Adds two vectors.
#[must_use]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Subtracts `b` from `a`.
#[must_use]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Scales a vector.
#[must_use]
pub fn scale(a: Vec3, factor: f32) -> Vec3 {
    [a[0] * factor, a[1] * factor, a[2] * factor]
}

/// The dot product.
#[must_use]
pub fn dot(a: Vec3, b: Vec3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The right-handed cross product.
#[must_use]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The Euclidean length.
#[must_use]
pub fn length(a: Vec3) -> f32 {
    dot(a, a).sqrt()
}

/// The unit vector along `a`, or `None` when `a` is (nearly) zero or not finite.
#[must_use]
pub fn normalize(a: Vec3) -> Option<Vec3> {
    let len = length(a);
    (len.is_finite() && len > 1e-12).then(|| scale(a, 1.0 / len))
}

/// Whether every component is finite.
#[must_use]
pub fn is_finite(a: Vec3) -> bool {
    a.iter().all(|c| c.is_finite())
}

/// A 4x4 matrix stored as four columns, the layout WGSL's `mat4x4<f32>` expects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat4 {
    /// The columns.
    pub cols: [[f32; 4]; 4],
}

impl Mat4 {
    /// The identity.
    pub const IDENTITY: Mat4 = Mat4 {
        cols: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };

    /// Builds a matrix from its rows (easier to read in code than columns).
    #[must_use]
    pub fn from_rows(rows: [[f32; 4]; 4]) -> Mat4 {
        let mut cols = [[0.0; 4]; 4];
        for (r, row) in rows.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                cols[c][r] = *value;
            }
        }
        Mat4 { cols }
    }

    /// The product `self * rhs` (apply `rhs` first).
    #[must_use]
    pub fn mul(&self, rhs: &Mat4) -> Mat4 {
        let mut cols = [[0.0; 4]; 4];
        for (c, col) in cols.iter_mut().enumerate() {
            *col = self.transform(rhs.cols[c]);
        }
        Mat4 { cols }
    }

    /// The product of this matrix and a column vector.
    #[must_use]
    pub fn transform(&self, v: [f32; 4]) -> [f32; 4] {
        let mut out = [0.0; 4];
        for (c, col) in self.cols.iter().enumerate() {
            for (r, value) in col.iter().enumerate() {
                out[r] += value * v[c];
            }
        }
        out
    }

    /// The 64 little-endian bytes of the columns, as a uniform buffer holds them.
    #[must_use]
    pub fn to_le_bytes(&self) -> Vec<u8> {
        self.cols.iter().flatten().flat_map(|v| v.to_le_bytes()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_rows_and_transform_agree() {
        let m = Mat4::from_rows([
            [1.0, 2.0, 3.0, 4.0],
            [5.0, 6.0, 7.0, 8.0],
            [9.0, 10.0, 11.0, 12.0],
            [13.0, 14.0, 15.0, 16.0],
        ]);
        assert_eq!(m.transform([1.0, 0.0, 0.0, 1.0]), [5.0, 13.0, 21.0, 29.0]);
        assert_eq!(m.mul(&Mat4::IDENTITY), m);
        assert_eq!(Mat4::IDENTITY.mul(&m), m);
    }

    #[test]
    fn cross_is_right_handed() {
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(normalize([0.0, 0.0, 0.0]), None);
        assert_eq!(normalize([0.0, 3.0, 4.0]), Some([0.0, 0.6, 0.8]));
    }
}
