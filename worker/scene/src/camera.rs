//! The camera: a look-at viewpoint with a pinhole projection and its matrices, and the
//! camera of a scene file.

use serde::{Deserialize, Serialize};

use crate::{
    error::CameraError,
    mat4::{Mat4, Vec3, add, cross, dot, is_finite, normalize, sub},
    pose::Pose,
};

/// Pinhole intrinsics in pixels, in the OpenCV convention: the centre of the top-left
/// pixel is `(0, 0)`, u grows to the right and v downward.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along u, in pixels.
    pub fx: f32,
    /// Focal length along v, in pixels.
    pub fy: f32,
    /// Principal point u, in pixels.
    pub cx: f32,
    /// Principal point v, in pixels.
    pub cy: f32,
}

/// A right-handed camera looking from `eye_m` at `target_m`, with `up` pointing up the
/// image. Nothing assumes which world axis is up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// The centre of projection in the world, in metres.
    pub eye_m: Vec3,
    /// A point the optical axis passes through, in metres.
    pub target_m: Vec3,
    /// A world direction that appears upward in the image (any length; not parallel to the
    /// viewing direction).
    pub up: Vec3,
    /// The vertical field of view, in radians (ignored when `intrinsics_px` is set).
    pub fov_y_rad: f32,
    /// The image width, in pixels.
    pub width_px: u32,
    /// The image height, in pixels.
    pub height_px: u32,
    /// The near clipping distance, in metres.
    pub near_m: f32,
    /// The far clipping distance, in metres.
    pub far_m: f32,
    /// Exact pinhole intrinsics (off-centre principal point, different focal lengths);
    /// when set they define the projection instead of `fov_y_rad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intrinsics_px: Option<Intrinsics>,
}

/// The camera's orthonormal axes in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraAxes {
    /// Toward the right of the image.
    pub right: Vec3,
    /// Toward the top of the image.
    pub up: Vec3,
    /// From the scene toward the viewer (the negated viewing direction).
    pub back: Vec3,
}

impl Camera {
    /// The default near clipping distance, in metres.
    pub const DEFAULT_NEAR_M: f32 = 0.01;
    /// The default far clipping distance, in metres.
    pub const DEFAULT_FAR_M: f32 = 100.0;

    /// A camera at `eye_m` looking at `target_m` with default clipping distances.
    #[must_use]
    pub fn look_at(
        eye_m: Vec3,
        target_m: Vec3,
        up: Vec3,
        fov_y_rad: f32,
        width_px: u32,
        height_px: u32,
    ) -> Camera {
        Camera {
            eye_m,
            target_m,
            up,
            fov_y_rad,
            width_px,
            height_px,
            near_m: Camera::DEFAULT_NEAR_M,
            far_m: Camera::DEFAULT_FAR_M,
            intrinsics_px: None,
        }
    }

    /// A camera from calibration data: pinhole `intrinsics` and the pose
    /// `world_from_camera` of the OpenCV camera frame (x right, y down, z forward along the
    /// optical axis), as demonstration files carry them.
    ///
    /// # Errors
    /// [`CameraError`] when the pose is degenerate or the intrinsics are not
    /// positive and finite.
    pub fn from_intrinsics(
        intrinsics: Intrinsics,
        world_from_camera: Pose,
        width_px: u32,
        height_px: u32,
    ) -> Result<Camera, CameraError> {
        let pose = world_from_camera
            .normalized()
            .ok_or_else(|| CameraError::new("world_from_camera is degenerate"))?;
        let forward = pose.rotate([0.0, 0.0, 1.0]);
        let up = pose.rotate([0.0, -1.0, 0.0]);
        let camera = Camera {
            eye_m: pose.translation_m,
            target_m: add(pose.translation_m, forward),
            up,
            fov_y_rad: 2.0 * (height_px as f32 / (2.0 * intrinsics.fy)).atan(),
            width_px,
            height_px,
            near_m: Camera::DEFAULT_NEAR_M,
            far_m: Camera::DEFAULT_FAR_M,
            intrinsics_px: Some(intrinsics),
        };
        camera.validate()?;
        Ok(camera)
    }

    /// Checks that the camera can be used.
    ///
    /// # Errors
    /// [`CameraError`] naming the first problem found.
    pub fn validate(&self) -> Result<(), CameraError> {
        if self.width_px == 0 || self.height_px == 0 {
            return Err(CameraError::new(format!(
                "the image is {}x{} pixels; both sizes must be at least 1",
                self.width_px, self.height_px
            )));
        }
        if !(is_finite(self.eye_m) && is_finite(self.target_m) && is_finite(self.up)) {
            return Err(CameraError::new("the camera's eye, target or up is not finite"));
        }
        if !(self.near_m.is_finite() && self.far_m.is_finite() && self.near_m > 0.0)
            || self.far_m <= self.near_m
        {
            return Err(CameraError::new(format!(
                "clipping distances near {} m and far {} m must satisfy 0 < near < far",
                self.near_m, self.far_m
            )));
        }
        match self.intrinsics_px {
            Some(k) => {
                let finite = [k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite());
                if !finite || k.fx <= 0.0 || k.fy <= 0.0 {
                    return Err(CameraError::new(
                        "intrinsics must be finite with positive focal lengths",
                    ));
                }
            }
            None => {
                if !(self.fov_y_rad > 0.0 && self.fov_y_rad < std::f32::consts::PI) {
                    return Err(CameraError::new(format!(
                        "fov_y_rad is {}; it must lie strictly between 0 and pi",
                        self.fov_y_rad
                    )));
                }
            }
        }
        self.axes().map(|_| ())
    }

    /// The camera's axes in the world.
    ///
    /// # Errors
    /// [`CameraError`] for a degenerate eye, target or up.
    pub fn axes(&self) -> Result<CameraAxes, CameraError> {
        let back = normalize(sub(self.eye_m, self.target_m))
            .ok_or_else(|| CameraError::new("the camera's eye and target coincide"))?;
        let up = normalize(self.up).ok_or_else(|| CameraError::new("the camera's up is zero"))?;
        let side = cross(up, back);
        // The sine of the angle between up and the view must not be (nearly) zero.
        let right = normalize(side)
            .filter(|_| crate::mat4::length(side) > 1e-4)
            .ok_or_else(|| CameraError::new("the camera's up is parallel to its view"))?;
        Ok(CameraAxes { right, up: cross(back, right), back })
    }

    /// The intrinsics the projection uses: `intrinsics_px`, or the ones a centred pinhole
    /// with `fov_y_rad` and square pixels has.
    #[must_use]
    pub fn effective_intrinsics(&self) -> Intrinsics {
        self.intrinsics_px.unwrap_or_else(|| {
            let f = self.height_px as f32 / (2.0 * (self.fov_y_rad * 0.5).tan());
            Intrinsics {
                fx: f,
                fy: f,
                cx: (self.width_px as f32 - 1.0) * 0.5,
                cy: (self.height_px as f32 - 1.0) * 0.5,
            }
        })
    }

    /// The rigid transform from world to view coordinates (x right, y up, looking along -z).
    ///
    /// # Errors
    /// [`CameraError`] for a degenerate eye, target or up.
    pub fn view_from_world(&self) -> Result<Mat4, CameraError> {
        let a = self.axes()?;
        let e = self.eye_m;
        Ok(Mat4::from_rows([
            [a.right[0], a.right[1], a.right[2], -dot(a.right, e)],
            [a.up[0], a.up[1], a.up[2], -dot(a.up, e)],
            [a.back[0], a.back[1], a.back[2], -dot(a.back, e)],
            [0.0, 0.0, 0.0, 1.0],
        ]))
    }

    /// The perspective projection from view coordinates to wgpu clip coordinates (depth 0
    /// at `near_m`, 1 at `far_m`; y up in normalised device coordinates).
    #[must_use]
    pub fn clip_from_view(&self) -> Mat4 {
        let k = self.effective_intrinsics();
        let (w, h) = (self.width_px as f32, self.height_px as f32);
        let (n, f) = (self.near_m, self.far_m);
        // u_edge = fx * x / -z + cx + 0.5 maps to x_ndc = 2 u_edge / w - 1, and
        // v_edge = fy * y / z + cy + 0.5 maps to y_ndc = 1 - 2 v_edge / h; clip w is -z.
        Mat4::from_rows([
            [2.0 * k.fx / w, 0.0, 1.0 - 2.0 * (k.cx + 0.5) / w, 0.0],
            [0.0, 2.0 * k.fy / h, 2.0 * (k.cy + 0.5) / h - 1.0, 0.0],
            [0.0, 0.0, f / (n - f), n * f / (n - f)],
            [0.0, 0.0, -1.0, 0.0],
        ])
    }

    /// The full transform from world to clip coordinates.
    ///
    /// # Errors
    /// [`CameraError`] for a degenerate eye, target or up.
    pub fn clip_from_world(&self) -> Result<Mat4, CameraError> {
        Ok(self.clip_from_view().mul(&self.view_from_world()?))
    }

    /// Where a world point appears in the image, in OpenCV pixel coordinates (the centre
    /// of the top-left pixel is `(0, 0)`), or `None` when the point is not in front of the
    /// camera or the camera is degenerate. Points outside the image are returned too.
    #[must_use]
    pub fn project_to_pixel(&self, point_in_world: Vec3) -> Option<[f32; 2]> {
        let [x, y, z] = point_in_world;
        let clip = self.clip_from_world().ok()?.transform([x, y, z, 1.0]);
        if clip[3] <= 0.0 {
            return None;
        }
        let (x_ndc, y_ndc) = (clip[0] / clip[3], clip[1] / clip[3]);
        let u = (x_ndc + 1.0) * 0.5 * self.width_px as f32 - 0.5;
        let v = (1.0 - y_ndc) * 0.5 * self.height_px as f32 - 0.5;
        Some([u, v])
    }
}

/// A scene file's camera: where demonstrations are recorded from (z up).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraSpec {
    /// Eye position, metres.
    pub eye_m: [f32; 3],
    /// Point looked at, metres.
    pub target_m: [f32; 3],
    /// Vertical field of view, radians.
    pub fov_y_rad: f32,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
}

impl CameraSpec {
    /// The drawing camera: a look-at camera with the world's z up and default clipping
    /// distances.
    #[must_use]
    pub fn to_camera(&self) -> Camera {
        Camera::look_at(
            self.eye_m,
            self.target_m,
            [0.0, 0.0, 1.0],
            self.fov_y_rad,
            self.width_px,
            self.height_px,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at([2.0, -1.5, 1.2], [0.1, 0.2, 0.4], [0.0, 0.0, 1.0], 0.8, 512, 384)
    }

    fn close(a: [f32; 2], b: [f32; 2], tolerance: f32) -> bool {
        (a[0] - b[0]).abs() < tolerance && (a[1] - b[1]).abs() < tolerance
    }

    #[test]
    fn the_target_projects_to_the_image_centre() {
        let c = camera();
        let centre = [(512.0 - 1.0) / 2.0, (384.0 - 1.0) / 2.0];
        let pixel = c.project_to_pixel(c.target_m).unwrap();
        assert!(close(pixel, centre, 1e-3), "{pixel:?}");
    }

    #[test]
    fn up_is_up_and_right_is_right() {
        let c = camera();
        let a = c.axes().unwrap();
        let above = add(c.target_m, [0.0, 0.0, 0.1]);
        let to_the_right = add(c.target_m, crate::mat4::scale(a.right, 0.1));
        let [_, v_above] = c.project_to_pixel(above).unwrap();
        let [u_right, _] = c.project_to_pixel(to_the_right).unwrap();
        assert!(v_above < 191.5, "a point above the target is higher in the image");
        assert!(u_right > 255.5, "a point to the right is further right in the image");
        assert_eq!(c.project_to_pixel(add(c.eye_m, a.back)), None, "behind the camera");
    }

    #[test]
    fn depth_runs_from_zero_at_near_to_one_at_far() {
        let c = camera();
        let p = c.clip_from_view();
        let near = p.transform([0.0, 0.0, -c.near_m, 1.0]);
        let far = p.transform([0.0, 0.0, -c.far_m, 1.0]);
        assert!((near[2] / near[3]).abs() < 1e-6);
        assert!((far[2] / far[3] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_field_of_view_reaches_the_image_edge() {
        let c = Camera::look_at([0.0; 3], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 640, 480);
        let top = [1.0, 0.0, (0.5_f32).tan()];
        let [_, v] = c.project_to_pixel(top).unwrap();
        assert!((v + 0.5).abs() < 1e-3, "the top edge of the image is v = -0.5, got {v}");
    }

    #[test]
    fn intrinsics_and_extrinsics_reproduce_opencv_projection() {
        // OpenCV camera at (0, 0, 1) looking down -z of the world (camera z = world -z), with
        // camera x = world x, so camera y = world -y.
        let world_from_camera =
            Pose { translation_m: [0.0, 0.0, 1.0], rotation_xyzw: [1.0, 0.0, 0.0, 0.0] };
        let k = Intrinsics { fx: 500.0, fy: 450.0, cx: 300.0, cy: 200.0 };
        let c = Camera::from_intrinsics(k, world_from_camera, 640, 480).unwrap();
        // A point at camera coordinates (0.1, 0.2, 1.0) is the world point (0.1, -0.2, 0).
        let pixel = c.project_to_pixel([0.1, -0.2, 0.0]).unwrap();
        let expected = [500.0 * 0.1 + 300.0, 450.0 * 0.2 + 200.0];
        assert!(close(pixel, expected, 1e-2), "{pixel:?} vs {expected:?}");
    }

    #[test]
    fn degenerate_cameras_are_errors() {
        let mut c = camera();
        c.target_m = c.eye_m;
        assert!(c.validate().is_err());
        let mut c = camera();
        c.up = sub(c.target_m, c.eye_m);
        assert!(c.validate().is_err());
        let mut c = camera();
        c.width_px = 0;
        assert!(c.validate().is_err());
        let mut c = camera();
        c.far_m = c.near_m;
        assert!(c.validate().is_err());
        assert!(camera().validate().is_ok());
    }

    #[test]
    fn a_scene_files_camera_looks_at_its_target_with_z_up() {
        let spec = CameraSpec {
            eye_m: [2.0, -1.5, 1.2],
            target_m: [0.1, 0.2, 0.4],
            fov_y_rad: 0.8,
            width_px: 512,
            height_px: 384,
        };
        assert_eq!(spec.to_camera(), camera());
    }
}
