//! The 3D view's camera control: an orbit around a look-at point (z up), turned by
//! dragging, zoomed by the wheel, panned by moving the look-at point in the image plane.
//! Plain maths on `scene::Camera`; tested natively.

use scene::Camera;
use scene::mat4::{Vec3, add, length, scale, sub};

/// The lowest and highest elevation, radians (never straight down or up: the camera's up
/// would be parallel to its view).
const MAX_PITCH_RAD: f32 = 1.5;
/// The closest and farthest the eye may be from the look-at point, metres.
const DISTANCE_M: (f32, f32) = (0.05, 50.0);
/// Radians turned per pixel dragged.
const RAD_PER_PX: f32 = 0.008;

/// An orbit: where the camera looks, from which direction and how far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The look-at point, metres.
    pub target_m: Vec3,
    /// The azimuth of the eye around z, radians (0: along +x from the target).
    pub yaw_rad: f32,
    /// The elevation of the eye above the target's horizontal plane, radians.
    pub pitch_rad: f32,
    /// The eye's distance from the target, metres.
    pub distance_m: f32,
    /// The vertical field of view, radians.
    pub fov_y_rad: f32,
}

impl Default for Orbit {
    /// The view of a camera whose numbers are not finite: the origin from the front right,
    /// above, 2.4 m away.
    fn default() -> Orbit {
        Orbit { target_m: [0.0; 3], yaw_rad: -0.8, pitch_rad: 0.5, distance_m: 2.4, fov_y_rad: 0.8 }
    }
}

impl Orbit {
    /// The orbit that sees what `camera` sees (its eye, target and field of view); the
    /// default view when its eye or target is not finite.
    pub fn of_camera(camera: &Camera) -> Orbit {
        let finite = |v: Vec3| v.iter().all(|x| x.is_finite());
        if !(finite(camera.eye_m) && finite(camera.target_m)) {
            return Orbit::default();
        }
        let back = sub(camera.eye_m, camera.target_m);
        let distance_m = length(back).clamp(DISTANCE_M.0, DISTANCE_M.1);
        let horizontal = (back[0] * back[0] + back[1] * back[1]).sqrt();
        let pitch_rad = back[2].atan2(horizontal).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
        let yaw_rad = if horizontal > 0.0 { back[1].atan2(back[0]) } else { 0.0 };
        let fov_y_rad =
            if camera.fov_y_rad.is_finite() && camera.fov_y_rad > 0.05 && camera.fov_y_rad < 3.0 {
                camera.fov_y_rad
            } else {
                0.8
            };
        Orbit { target_m: camera.target_m, yaw_rad, pitch_rad, distance_m, fov_y_rad }
    }

    /// The eye's position, metres.
    pub fn eye_m(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        add(self.target_m, scale([cp * cy, cp * sy, sp], self.distance_m))
    }

    /// The camera of this orbit for an image of `width_px` x `height_px` (at least 1 each).
    pub fn camera(&self, width_px: u32, height_px: u32) -> Camera {
        Camera::look_at(
            self.eye_m(),
            self.target_m,
            [0.0, 0.0, 1.0],
            self.fov_y_rad,
            width_px.max(1),
            height_px.max(1),
        )
    }

    /// Turned by a drag of `dx_px`, `dy_px` (right and down in the image).
    pub fn rotated(self, dx_px: f32, dy_px: f32) -> Orbit {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return self;
        }
        Orbit {
            yaw_rad: (self.yaw_rad - dx_px * RAD_PER_PX) % std::f32::consts::TAU,
            pitch_rad: (self.pitch_rad + dy_px * RAD_PER_PX).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD),
            ..self
        }
    }

    /// Zoomed by a wheel's `delta_px` (positive: away, as a wheel turned toward the user).
    pub fn zoomed(self, delta_px: f32) -> Orbit {
        if !delta_px.is_finite() {
            return self;
        }
        let factor = (delta_px.clamp(-500.0, 500.0) * 0.001).exp();
        Orbit { distance_m: (self.distance_m * factor).clamp(DISTANCE_M.0, DISTANCE_M.1), ..self }
    }

    /// Panned by a drag of `dx_px`, `dy_px` in an image `height_px` high: the scene follows
    /// the pointer (the look-at point moves the other way in the image plane).
    pub fn panned(self, dx_px: f32, dy_px: f32, height_px: u32) -> Orbit {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return self;
        }
        let Ok(axes) = self.camera(1, 1).axes() else { return self };
        let m_per_px =
            2.0 * self.distance_m * (self.fov_y_rad / 2.0).tan() / height_px.max(1) as f32;
        let shift = add(scale(axes.right, -dx_px * m_per_px), scale(axes.up, dy_px * m_per_px));
        Orbit { target_m: add(self.target_m, shift), ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at([1.6, -1.2, 1.1], [0.2, 0.1, 0.4], [0.0, 0.0, 1.0], 0.8, 640, 480)
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        length(sub(a, b)) < 1e-4
    }

    #[test]
    fn an_orbit_of_a_camera_sees_what_it_sees() {
        let c = camera();
        let orbit = Orbit::of_camera(&c);
        assert!(close(orbit.eye_m(), c.eye_m), "{:?}", orbit.eye_m());
        let again = orbit.camera(640, 480);
        assert!(close(again.target_m, c.target_m));
        assert_eq!(again.fov_y_rad, c.fov_y_rad);
        assert!(again.validate().is_ok());
    }

    #[test]
    fn dragging_turns_around_the_target_and_never_flips_over() {
        let orbit = Orbit::of_camera(&camera());
        let turned = orbit.rotated(100.0, 0.0);
        assert!((length(sub(turned.eye_m(), orbit.target_m)) - orbit.distance_m).abs() < 1e-4);
        assert!(!close(turned.eye_m(), orbit.eye_m()));
        let top = orbit.rotated(0.0, 1e6);
        assert_eq!(top.pitch_rad, MAX_PITCH_RAD);
        assert!(top.camera(10, 10).validate().is_ok(), "the camera at the top still works");
        assert_eq!(orbit.rotated(f32::NAN, 0.0), orbit);
    }

    #[test]
    fn a_camera_of_odd_numbers_gives_a_usable_orbit() {
        let mut c = camera();
        c.eye_m[0] = f32::NAN;
        assert_eq!(Orbit::of_camera(&c), Orbit::default());
        assert!(Orbit::default().camera(0, 0).validate().is_ok());
        let mut c = camera();
        c.eye_m = c.target_m;
        c.fov_y_rad = f32::NAN;
        let orbit = Orbit::of_camera(&c);
        assert!(orbit.eye_m().iter().all(|x| x.is_finite()) && orbit.fov_y_rad == 0.8);
        assert!(orbit.camera(640, 480).validate().is_ok());
    }

    #[test]
    fn the_wheel_zooms_within_bounds() {
        let orbit = Orbit::of_camera(&camera());
        assert!(orbit.zoomed(-100.0).distance_m < orbit.distance_m);
        assert!(orbit.zoomed(100.0).distance_m > orbit.distance_m);
        let mut far = orbit;
        for _ in 0..100 {
            far = far.zoomed(500.0);
        }
        assert_eq!(far.distance_m, DISTANCE_M.1);
        assert_eq!(orbit.zoomed(f32::INFINITY), orbit);
    }

    #[test]
    fn panning_moves_the_target_in_the_image_plane() {
        let orbit = Orbit::of_camera(&camera());
        let c = orbit.camera(640, 480);
        let panned = orbit.panned(-50.0, 0.0, 480);
        // Dragging left moves the scene left: the old target appears left of the centre.
        let [u, v] = panned.camera(640, 480).project_to_pixel(orbit.target_m).unwrap();
        assert!((u - (319.5 - 50.0)).abs() < 0.5, "{u}");
        assert!((v - 239.5).abs() < 0.5, "{v}");
        assert_eq!(panned.distance_m, orbit.distance_m);
        assert!(close(c.target_m, orbit.target_m));
    }
}
