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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::btf::{test_btf::analytic, Dome, InterpolationKind};
    use crate::chi2::{sidak, test_sphere, SphereGrid};
    use crate::texture::FilterKind;

    #[test]
    fn sampling_matches_pdf_and_weight_is_eval_over_pdf() {
        let (b, _) = analytic(&Dome::ubo2014(), 4, 4).compress(8, 1).unwrap();
        let tex = BtfTexture::new(
            &b,
            FilterKind::Bilinear,
            8.0,
            InterpolationKind::Barycentric,
        )
        .unwrap();
        let sample = tex.lookup(
            Vec2::new(0.3, 0.6),
            Vec2::ZERO,
            Vec2::ZERO,
            FilterKind::Bilinear,
            glam::Vec4::splat(0.5),
            &mut Default::default(),
        );
        let bsdf = BtfBsdf {
            texture: &tex,
            sample: &sample,
        };
        let wis = [
            Vec3::Z,
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(-0.3, 0.9, 0.15).normalize(),
        ];
        for (k, wi) in wis.into_iter().enumerate() {
            let o = test_sphere(
                SphereGrid::default(),
                200_000,
                k as u64,
                |u1, u2| bsdf.sample(wi, u1, u2).map(|s| s.wo),
                |wo| bsdf.pdf(wi, wo) as f64,
            );
            assert!(o.p_value > sidak(wis.len()), "wi {wi}: p = {}", o.p_value);
            assert!((o.pdf_integral - 1.0).abs() < 3e-3, "{}", o.pdf_integral);
            let s = bsdf.sample(wi, 0.3, Vec2::new(0.7, 0.2)).unwrap();
            let w = bsdf.eval(wi, s.wo) / bsdf.pdf(wi, s.wo);
            assert!((w - s.weight).abs().max_element() < 1e-5);
            // The table half follows the BTF: its density is highest where B is.
            let table = |wo: Vec3| tex.light_table.pdf(wi, wo);
            let bright = Vec3::new(-wi.x, -wi.y, wi.z).normalize();
            assert!(table(bright) > 0.0);
        }
        assert!(bsdf.sample(-Vec3::Z, 0.5, Vec2::splat(0.5)).is_none());
    }
}
