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

/// Azimuth (from +z towards +x) and elevation of the default view, in degrees: a
/// three-quarter view that sees the faces of a box along all three axes (cosines 0.78, 0.45
/// and 0.42), so a model flat in any axis plane still shows.
pub const VIEW_AZIMUTH: f32 = 30.0;
/// See [`VIEW_AZIMUTH`].
pub const VIEW_ELEVATION: f32 = 25.0;
/// Horizontal field of view of the default camera, in degrees.
pub const VIEW_FOV: f32 = 45.0;

/// The default camera for a `width` × `height` image: from the three-quarter direction
/// ([`VIEW_AZIMUTH`], [`VIEW_ELEVATION`]) towards the box's centre, as close as lets all eight
/// corners in with a 5% margin on each side.
pub fn frame_bounds((lo, hi): (Vec3, Vec3), width: u32, height: u32) -> CameraSpec {
    let center = 0.5 * (lo + hi);
    let (az, el) = (VIEW_AZIMUTH.to_radians(), VIEW_ELEVATION.to_radians());
    let back = Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
    let right = Vec3::Y.cross(back).normalize();
    let up = back.cross(right);
    let tan_x = (0.5 * VIEW_FOV.to_radians()).tan() / 1.05;
    let tan_y = tan_x * height as f32 / width as f32;
    let extent = (hi - lo).max(Vec3::splat(1e-3));
    let mut dist: f32 = 1e-3;
    for k in 0..8 {
        let corner =
            lo + extent * Vec3::new((k & 1) as f32, ((k >> 1) & 1) as f32, (k >> 2) as f32);
        let c = corner - center;
        // The corner is in view when |x| ≤ (dist − z) tan.
        let z = c.dot(back);
        dist = dist
            .max(z + c.dot(right).abs() / tan_x)
            .max(z + c.dot(up).abs() / tan_y);
    }
    // Never inside the box.
    dist = dist.max(0.5 * extent.length() * 1.05);
    CameraSpec {
        eye: center + back * dist,
        target: center,
        up: Vec3::Y,
        fov: VIEW_FOV,
        fov_axis: FovAxis::X,
        ortho: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest |ndc| over the box's corners seen by `c` (1 = the image's edge).
    fn fill(c: &CameraSpec, (lo, hi): (Vec3, Vec3), w: u32, h: u32) -> f32 {
        let back = (c.eye - c.target).normalize();
        let right = c.up.cross(back).normalize();
        let up = back.cross(right);
        let tan_x = (0.5 * c.fov.to_radians()).tan();
        let tan_y = tan_x * h as f32 / w as f32;
        (0..8)
            .map(|k| {
                let p = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                ) - c.eye;
                let depth = -p.dot(back);
                assert!(depth > 0.0, "a corner is behind the camera");
                (p.dot(right) / depth / tan_x)
                    .abs()
                    .max((p.dot(up) / depth / tan_y).abs())
            })
            .fold(0.0, f32::max)
    }

    #[test]
    fn every_box_fills_the_view_with_its_margin() {
        let flat_y = (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0));
        let flat_x = (Vec3::new(3.0, -1.0, -2.0), Vec3::new(3.0, 1.0, 2.0));
        let long = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(10.0, 0.5, 0.5));
        for b in [flat_y, flat_x, long] {
            for (w, h) in [(640, 480), (300, 600)] {
                let c = frame_bounds(b, w, h);
                let f = fill(&c, b, w, h);
                assert!((f - 1.0 / 1.05).abs() < 1e-3, "{b:?} at {w}x{h}: fill {f}");
            }
        }
    }

    #[test]
    fn flat_models_in_every_axis_plane_face_the_camera() {
        let c = frame_bounds((Vec3::splat(-1.0), Vec3::splat(1.0)), 100, 100);
        let view = (c.target - c.eye).normalize();
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            assert!(view.dot(axis).abs() > 0.4, "{axis}: {}", view.dot(axis));
        }
    }
}
