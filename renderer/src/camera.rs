//! Perspective pinhole (or orthographic) camera with analytic ray differentials, in Mitsuba 3's
//! conventions:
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

/// A perspective or orthographic camera for an image of `width` × `height` pixels.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// Half-extent of the image plane at distance 1, along x and y.
    tan_half: Vec2,
    /// Orthographic: half-extent of the view in world units along x and y.
    ortho: Option<Vec2>,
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
            ortho: None,
            size: Vec2::new(width as f32, height as f32),
        }
    }

    /// Makes this camera orthographic: parallel rays along its view direction through a view
    /// `half_height` world units tall above and below its centre (width from the aspect).
    pub fn orthographic(mut self, half_height: f32) -> Self {
        let aspect = self.size.x / self.size.y;
        self.ortho = Some(Vec2::new(half_height * aspect, half_height));
        self
    }

    /// Film position `p` in [−1, 1]² (y up).
    fn ndc(&self, p: Vec2) -> Vec2 {
        Vec2::new(2.0 * p.x / self.size.x - 1.0, 1.0 - 2.0 * p.y / self.size.y)
    }

    /// Orthographic: the ray origin of film position `p`.
    fn ortho_origin(&self, p: Vec2, half: Vec2) -> Vec3 {
        let ndc = self.ndc(p);
        self.eye + self.right * (ndc.x * half.x) + self.up * (ndc.y * half.y)
    }

    /// Unnormalised direction through continuous film position `p` (pixels).
    fn direction(&self, p: Vec2) -> Vec3 {
        let ndc = self.ndc(p);
        self.forward + self.right * (ndc.x * self.tan_half.x) + self.up * (ndc.y * self.tan_half.y)
    }

    /// The ray through film position `p` and its differentials for one-pixel steps.
    pub fn generate_ray(&self, p: Vec2) -> (Ray, RayDifferential) {
        if let Some(half) = self.ortho {
            return (
                Ray::new(self.ortho_origin(p, half), self.forward),
                RayDifferential {
                    rx_o: self.ortho_origin(p + Vec2::X, half),
                    rx_d: self.forward,
                    ry_o: self.ortho_origin(p + Vec2::Y, half),
                    ry_d: self.forward,
                },
            );
        }
        let d = self.generate_ray_only(p).d;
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

    /// The ray through film position `p` alone (exactly [`Camera::generate_ray`]'s), for
    /// integrators that read no differentials: one normalisation instead of three.
    pub fn generate_ray_only(&self, p: Vec2) -> Ray {
        match self.ortho {
            Some(half) => Ray::new(self.ortho_origin(p, half), self.forward),
            None => Ray::new(self.eye, self.direction(p).normalize()),
        }
    }

    /// The smallest angle (radians) between the rays of neighbouring pixels, over the image's
    /// centre and corners: the spread a ray cone inherits after a diffuse bounce (0 for an
    /// orthographic camera, whose rays are parallel).
    pub fn pixel_spread(&self) -> f32 {
        if self.ortho.is_some() {
            return 0.0;
        }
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

    #[test]
    fn orthographic_rays_are_parallel_and_span_the_view() {
        let c = Camera::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 45.0, FovAxis::Y, 200, 100)
            .orthographic(2.0);
        let (a, da) = c.generate_ray(Vec2::new(0.0, 0.0));
        let (b, _) = c.generate_ray(Vec2::new(200.0, 100.0));
        assert_eq!(a.d, -Vec3::Z);
        assert_eq!(b.d, -Vec3::Z);
        assert!((a.o - Vec3::new(-4.0, 2.0, 1.0)).length() < 1e-6, "{}", a.o);
        assert!((b.o - Vec3::new(4.0, -2.0, 1.0)).length() < 1e-6, "{}", b.o);
        // One pixel is 4 / 100 world units.
        assert!((da.rx_o.x - a.o.x - 0.04).abs() < 1e-6);
        assert_eq!(c.pixel_spread(), 0.0);
    }
}
