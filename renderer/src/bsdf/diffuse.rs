//! Lambertian reflection, two-sided: the integrator orients the frame towards `wi`.

use super::{Bsdf, BsdfSample, Lobes};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Lambertian BSDF with reflectance `albedo`.
#[derive(Clone, Copy, Debug)]
pub struct Diffuse {
    /// Linear RGB reflectance.
    pub albedo: Vec3,
}

impl Bsdf for Diffuse {
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        self.albedo * (FRAC_1_PI * wo.z)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 {
            return 0.0;
        }
        cosine_hemisphere_pdf(wo)
    }
    fn sample(&self, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = square_to_cosine_hemisphere(u2);
        let pdf = cosine_hemisphere_pdf(wo);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wo,
            weight: self.albedo,
            pdf,
            delta: false,
            eta: 1.0,
        })
    }
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION.union(Lobes::DIFFUSE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    #[test]
    fn sampling_matches_pdf_and_weight_is_eval_over_pdf() {
        let b = Diffuse {
            albedo: Vec3::new(0.2, 0.5, 0.8),
        };
        let wis = [
            Vec3::Z,
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(-0.3, 0.9, 0.1).normalize(),
        ];
        for (k, wi) in wis.into_iter().enumerate() {
            let o = test_sphere(
                SphereGrid::default(),
                100_000,
                k as u64,
                |u1, u2| b.sample(wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(wi, wo) as f64,
            );
            assert!(o.p_value > sidak(wis.len()), "wi {wi}: p = {}", o.p_value);
            assert!((o.pdf_integral - 1.0).abs() < 2e-3);
            let s = b.sample(wi, 0.3, Vec2::new(0.7, 0.2)).unwrap();
            let w = b.eval(wi, s.wo) / b.pdf(wi, s.wo);
            assert!(
                (w - s.weight).abs().max_element() < 1e-5,
                "{w} vs {}",
                s.weight
            );
        }
        // Nothing below the surface.
        assert!(b.sample(-Vec3::Z, 0.5, Vec2::splat(0.5)).is_none());
    }
}
