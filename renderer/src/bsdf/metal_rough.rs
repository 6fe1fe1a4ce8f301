//! glTF's metallic-roughness model per texel: the mixture m·(rough conductor) +
//! (1 − m)·(rough plastic), m the texel's metallic value, both lobes at the texel's α =
//! roughness² (glTF's BRDF convention). The plastic's coating tables are interpolated between
//! those precomputed at a grid of roughness values (see `CoatingLut`). Sampling picks a
//! component with probability m, and weighs by the mixture's density, so MIS sees one BSDF.

use super::{Bsdf, BsdfSample, Lobes, RoughConductor, RoughPlastic};
use glam::{Vec2, Vec3};

/// The per-texel mixture of a metal and a dielectric.
#[derive(Clone, Copy, Debug)]
pub struct MetalRough<'a> {
    /// Metallic weight m in [0, 1].
    pub metallic: f32,
    /// The metal component.
    pub metal: RoughConductor,
    /// The dielectric component.
    pub dielectric: RoughPlastic<'a>,
}

impl Bsdf for MetalRough<'_> {
    fn lobes(&self) -> Lobes {
        self.metal.lobes() | self.dielectric.lobes()
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        let m = self.metallic;
        self.metal.eval(wi, wo) * m + self.dielectric.eval(wi, wo) * (1.0 - m)
    }

    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        let m = self.metallic;
        self.metal.pdf(wi, wo) * m + self.dielectric.pdf(wi, wo) * (1.0 - m)
    }

    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        let m = self.metallic;
        let s = if u1 < m {
            self.metal
                .sample(wi, (u1 / m).min(1.0 - f32::EPSILON), u2)?
        } else {
            let v = ((u1 - m) / (1.0 - m)).clamp(0.0, 1.0 - f32::EPSILON);
            self.dielectric.sample(wi, v, u2)?
        };
        let pdf = self.pdf(wi, s.wo);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample {
            weight: self.eval(wi, s.wo) / pdf,
            pdf,
            ..s
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::microfacet::Ggx;
    use crate::bsdf::CoatingLut;
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    #[test]
    fn mixture_sampling_matches_its_pdf() {
        let (lo, hi) = (CoatingLut::new(0.09, 1.5), CoatingLut::new(0.16, 1.5));
        let b = MetalRough {
            metallic: 0.4,
            metal: RoughConductor {
                ggx: Ggx { alpha: 0.12 },
                eta: Vec3::ZERO,
                k: Vec3::ONE,
                specular_reflectance: Vec3::new(0.9, 0.6, 0.3),
            },
            dielectric: RoughPlastic {
                ggx: Ggx { alpha: 0.12 },
                eta: 1.5,
                diffuse: Vec3::new(0.2, 0.5, 0.7),
                specular_reflectance: Vec3::ONE,
                nonlinear: false,
                specular_weight: 0.7,
                lut: &lo,
                lut_hi: &hi,
                lut_w: 0.4,
            },
        };
        let wis = [
            Vec3::new(0.2, 0.1, 0.97).normalize(),
            Vec3::new(-0.7, 0.3, 0.4).normalize(),
        ];
        for (j, wi) in wis.into_iter().enumerate() {
            let o = test_sphere(
                SphereGrid::default(),
                100_000,
                60 + j as u64,
                |u1, u2| b.sample(wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(wi, wo) as f64,
            );
            assert!(o.p_value > sidak(wis.len()), "wi {wi}: p = {}", o.p_value);
            assert!((o.pdf_integral - o.sampled).abs() < 5e-3);
        }
    }
}
