//! Smooth dielectric interface: Fresnel-weighted choice between mirror reflection and
//! refraction. The frame's +z is the outside; radiance is scaled by 1/η² on refraction, as
//! Mitsuba does in radiance transport mode.

use super::{Bsdf, BsdfSample, Lobes};
use glam::{Vec2, Vec3};

/// Smooth dielectric with inside index `ior` and vacuum outside.
#[derive(Clone, Copy, Debug)]
pub struct Dielectric {
    /// Index of refraction of the inside (the −z side).
    pub ior: f32,
}

/// Unpolarised Fresnel reflectance for cosine `cos_i` (signed: negative means from inside)
/// and relative index `eta` = η_inside / η_outside. Returns (F, cos θt, η_t / η_i).
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> (f32, f32, f32) {
    let (cos_i, eta) = if cos_i >= 0.0 {
        (cos_i, eta)
    } else {
        (-cos_i, 1.0 / eta)
    };
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return (1.0, 0.0, eta);
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    (0.5 * (rs * rs + rp * rp), cos_t, eta)
}

impl Bsdf for Dielectric {
    fn eval(&self, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }
    fn pdf(&self, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }
    fn sample(&self, wi: Vec3, u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        let (f, cos_t, eta) = fresnel_dielectric(wi.z, self.ior);
        if u1 < f {
            return Some(BsdfSample {
                wo: Vec3::new(-wi.x, -wi.y, wi.z),
                weight: Vec3::ONE,
                pdf: f,
                delta: true,
                eta: 1.0,
            });
        }
        // Refraction: the tangential part scales by 1/η, the normal part flips side.
        let side = if wi.z >= 0.0 { 1.0 } else { -1.0 };
        let wo = Vec3::new(-wi.x / eta, -wi.y / eta, -side * cos_t).normalize();
        Some(BsdfSample {
            wo,
            weight: Vec3::splat(1.0 / (eta * eta)),
            pdf: 1.0 - f,
            delta: true,
            eta,
        })
    }
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION
            .union(Lobes::TRANSMISSION)
            .union(Lobes::DELTA)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflection_is_chosen_with_fresnel_probability() {
        // The delta lobes' discrete probabilities, by χ² over (reflect, refract) counts.
        let b = Dielectric { ior: 1.5 };
        let mut rng = crate::sampling::Rng::new(3, 4);
        for cos in [0.95f32, 0.5, 0.1, -0.9, -0.8] {
            let wi = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
            let (f, _, _) = fresnel_dielectric(cos, 1.5);
            let n = 50_000;
            let mut reflected = 0.0;
            for _ in 0..n {
                let s = b.sample(wi, rng.next_f32(), rng.next_2d()).unwrap();
                if s.wo.z * wi.z > 0.0 {
                    reflected += 1.0;
                    assert_eq!(s.pdf, f);
                } else {
                    assert_eq!(s.pdf, 1.0 - f);
                }
            }
            let expected = [f as f64 * n as f64, (1.0 - f as f64) * n as f64];
            let p = crate::chi2::p_value(&[reflected, n as f64 - reflected], &expected);
            assert!(
                p > crate::chi2::sidak(5),
                "cos {cos}: F {f}, reflected {reflected}: p = {p}"
            );
        }
    }

    #[test]
    fn fresnel_matches_normal_incidence_and_total_internal_reflection() {
        let (f, _, _) = fresnel_dielectric(1.0, 1.5);
        assert!((f - 0.04).abs() < 1e-6);
        // Critical angle from inside glass is asin(1/1.5) ≈ 41.8°; at 60° it reflects totally.
        let (f, _, _) = fresnel_dielectric(-(60f32.to_radians().cos()), 1.5);
        assert_eq!(f, 1.0);
    }

    #[test]
    fn refraction_obeys_snell() {
        let b = Dielectric { ior: 1.5 };
        let theta_i = 40f32.to_radians();
        let wi = Vec3::new(theta_i.sin(), 0.0, theta_i.cos());
        let s = b.sample(wi, 0.99, Vec2::ZERO).unwrap();
        let sin_t = (s.wo.x * s.wo.x + s.wo.y * s.wo.y).sqrt();
        assert!((theta_i.sin() - 1.5 * sin_t).abs() < 1e-5);
        assert!(s.wo.z < 0.0);
        assert!((s.weight.x - 1.0 / 2.25).abs() < 1e-6);
    }
}
