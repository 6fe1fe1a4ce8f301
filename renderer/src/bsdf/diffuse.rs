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
