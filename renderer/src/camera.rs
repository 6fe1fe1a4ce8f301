//! Perspective pinhole camera with analytic ray differentials, in Mitsuba 3's conventions:
//! pixel (i, j) covers [i, i+1) × [j, j+1), row 0 at the top, world +x on the image's right
//! for a camera looking down −z with up = +y, `fov` measured along `fov_axis`.

use crate::geometry::{Ray, RayDifferential};
use glam::{Vec2, Vec3};

/// Which image axis `fov` spans.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FovAxis {
    /// Horizontal (Mitsuba's default).
    #[default]
    X,
    /// Vertical.
    Y,
}

/// A perspective camera for an image of `width` × `height` pixels.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// Half-extent of the image plane at distance 1, along x and y.
    tan_half: Vec2,
    size: Vec2,
}

impl Camera {
    /// Looks from `eye` at `target`; `fov` in degrees along `axis`.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_deg: f32,
        axis: FovAxis,
        width: u32,
        height: u32,
    ) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        let aspect = width as f32 / height as f32;
        let t = (0.5 * fov_deg.to_radians()).tan();
        let tan_half = match axis {
            FovAxis::X => Vec2::new(t, t / aspect),
            FovAxis::Y => Vec2::new(t * aspect, t),
        };
        Camera {
            eye,
            forward,
            right,
            up,
            tan_half,
            size: Vec2::new(width as f32, height as f32),
        }
    }

    /// Unnormalised direction through continuous film position `p` (pixels).
    fn direction(&self, p: Vec2) -> Vec3 {
        let ndc = Vec2::new(2.0 * p.x / self.size.x - 1.0, 1.0 - 2.0 * p.y / self.size.y);
        self.forward + self.right * (ndc.x * self.tan_half.x) + self.up * (ndc.y * self.tan_half.y)
    }

    /// The ray through film position `p` and its differentials for one-pixel steps.
    pub fn generate_ray(&self, p: Vec2) -> (Ray, RayDifferential) {
        let d = self.direction(p).normalize();
        let dx = self.direction(p + Vec2::X).normalize();
        let dy = self.direction(p + Vec2::Y).normalize();
        (
            Ray::new(self.eye, d),
            RayDifferential {
                rx_o: self.eye,
                rx_d: dx,
                ry_o: self.eye,
                ry_d: dy,
            },
        )
    }

    /// The smallest angle (radians) between the rays of neighbouring pixels, over the image's
    /// centre and corners: the spread a ray cone inherits after a diffuse bounce.
    pub fn pixel_spread(&self) -> f32 {
        let mut best = f32::INFINITY;
        for p in [
            Vec2::ZERO,
            self.size * 0.5,
            self.size - Vec2::ONE,
            Vec2::new(self.size.x - 1.0, 0.0),
            Vec2::new(0.0, self.size.y - 1.0),
        ] {
            let d = self.direction(p).normalize();
            for q in [p + Vec2::X, p + Vec2::Y] {
                let a = d.dot(self.direction(q).normalize()).clamp(-1.0, 1.0).acos();
                best = best.min(a);
            }
        }
        best
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        self.forward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plus_x_is_on_the_right_and_row_zero_on_top() {
        let c = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0, FovAxis::X, 200, 100);
        let (r, _) = c.generate_ray(Vec2::new(199.5, 50.0));
        assert!(r.d.x > 0.0);
        let (r, _) = c.generate_ray(Vec2::new(100.0, 0.5));
        assert!(r.d.y > 0.0);
        // 90° horizontal fov: the right edge is at 45°.
        let (r, _) = c.generate_ray(Vec2::new(200.0, 50.0));
        assert!((r.d.x + r.d.z).abs() < 1e-6);
    }
}
