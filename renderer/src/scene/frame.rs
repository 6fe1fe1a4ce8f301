//! The default camera for files that have none: framing the scene's bounding box.

use super::description::CameraSpec;
use super::{Mesh, Sphere};
use crate::camera::FovAxis;
use glam::Vec3;

/// Axis-aligned bounds (min, max) of all geometry, or `None` for an empty scene.
pub fn world_bounds(meshes: &[Mesh], spheres: &[Sphere]) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in meshes.iter().flat_map(|m| m.positions.iter()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    for s in spheres {
        lo = lo.min(s.center - Vec3::splat(s.radius));
        hi = hi.max(s.center + Vec3::splat(s.radius));
    }
    (lo.x <= hi.x).then_some((lo, hi))
}

/// A camera on +z of the box's centre, looking down −z, far enough that the box's bounding
/// sphere fits a 45° horizontal field of view with a 10% margin.
pub fn frame_bounds((lo, hi): (Vec3, Vec3)) -> CameraSpec {
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    let fov: f32 = 45.0;
    let dist = 1.1 * radius / (0.5 * fov.to_radians()).sin();
    CameraSpec {
        eye: center + Vec3::Z * dist,
        target: center,
        up: Vec3::Y,
        fov,
        fov_axis: FovAxis::X,
    }
}
