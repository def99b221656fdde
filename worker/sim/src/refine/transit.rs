//! Travelling between places: leaving where the gripper is (backing off along the tool
//! axis, or straight up from a surface), rising to the scene's travel height, crossing and
//! coming down.

use rapier3d::math::{Pose, Vector};
use scene::PlaceKind;

use super::ctx::{CLEARANCE_M, Ctx};
use crate::geometry::backed_off;
use crate::motion::Motion;

/// How far outside a surface's footprint an object still counts as on it, metres.
const SURFACE_MARGIN_M: f32 = 0.03;
/// How high above a surface's top an object still counts as on it (or just picked from it),
/// metres.
const ON_SURFACE_HEIGHT_M: f32 = 0.35;
/// How close the tool must be to an object's grasp pose to count as at that object when
/// leaving, metres.
const AT_GRASP_TOLERANCE_M: f32 = 0.03;

impl Ctx<'_> {
    /// Leaves the current location and travels to `to`: backs off along the tool axis (or
    /// straight up from a surface), rises to the scene's travel height, crosses above `to`
    /// and comes down to it.
    pub(super) fn transit(&self, to: Pose, out: &mut Vec<Motion>) {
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
                (p.x - center_m[0]).abs() <= half_extents_m[0] + SURFACE_MARGIN_M
                    && (p.y - center_m[1]).abs() <= half_extents_m[1] + SURFACE_MARGIN_M
                    && p.z >= *top_z_m
                    && p.z <= top_z_m + ON_SURFACE_HEIGHT_M
            }
            _ => false,
        })
    }

    /// The object whose grasp pose the tool is at, if any (to know how far to back off).
    fn nearest_object_at_tool(&self) -> Option<usize> {
        (0..self.w.scene.objects.len())
            .find(|&i| self.w.tcp_error(&self.grasp_pose(i)).0 < AT_GRASP_TOLERANCE_M)
    }
}
