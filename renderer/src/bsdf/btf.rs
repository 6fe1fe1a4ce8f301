//! A BTF as a BSDF (f = B / cosθi, so `eval`, which includes the cosine, is B itself), in the
//! tile frame the integrator builds from the surface's tangents. Sampling mixes the BTF's own
//! per-view light-direction tables ([`crate::btf::sampling`]) with cosine-weighted sampling,
//! half and half, so every direction the BTF reflects into keeps a positive density.

use super::{Bsdf, BsdfSample, Lobes};
use crate::btf::{BtfSample, BtfTexture};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};

/// Probability of sampling from the BTF's table rather than the cosine lobe.
const TABLE_FRACTION: f32 = 0.5;

/// A BTF at one hit: its texture and the filtered maps there.
#[derive(Clone, Copy, Debug)]
pub struct BtfBsdf<'a> {
    /// The BTF.
    pub texture: &'a BtfTexture,
    /// The maps filtered over the hit's footprint.
    pub sample: &'a BtfSample,
}

impl Bsdf for BtfBsdf<'_> {
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION | Lobes::DIFFUSE | Lobes::GLOSSY
    }
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        self.texture.eval(self.sample, wi, wo)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        TABLE_FRACTION * self.texture.light_table.pdf(wi, wo)
            + (1.0 - TABLE_FRACTION) * cosine_hemisphere_pdf(wo)
    }
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = if u1 < TABLE_FRACTION {
            self.texture.light_table.sample(wi, u2)
        } else {
            square_to_cosine_hemisphere(u2)
        };
        let pdf = self.pdf(wi, wo);
        if pdf <= 0.0 || wo.z <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wo,
            weight: self.eval(wi, wo) / pdf,
            pdf,
            delta: false,
            eta: 1.0,
        })
    }
}
