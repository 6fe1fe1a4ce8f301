//! Rough conductor: GGX microfacets with a conductor's Fresnel reflectance, as Mitsuba 3's
//! `roughconductor` plugin with `distribution = "ggx"` and `sample_visible = true`.
//!
//! Parameters (scene keys of `type = "roughconductor"`):
//! - `alpha` — GGX roughness, default 0.1 (Mitsuba's default).
//! - `eta`, `k` — the conductor's complex index of refraction per RGB channel; default
//!   η = 0, k = 1 (Mitsuba's `material = "none"`: a perfect reflector, F = 1).
//! - `specular_reflectance` — a factor on the reflectance, default 1.
//!
//! f(wi, wo) = F(wi·h) D(h) G(wi, wo) / (4 cos θi cos θo), h the half vector; sampled by
//! visible normals, so the weight is F G1(wo) × specular_reflectance.

use super::microfacet::{reflect, Ggx};
use super::{Bsdf, BsdfSample, Lobes};
use glam::{Vec2, Vec3};

/// A rough conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughConductor {
    /// The microfacet distribution.
    pub ggx: Ggx,
    /// Real part of the index of refraction, per channel.
    pub eta: Vec3,
    /// Imaginary part (absorption), per channel.
    pub k: Vec3,
    /// Factor on the reflectance.
    pub specular_reflectance: Vec3,
}

/// Unpolarised Fresnel reflectance of a conductor of complex index η + i k at incidence
/// cosine `cos_i` (the exact formula, as pbrt-v4's `FrComplex` and Mitsuba's
/// `fresnel_conductor`). Complex arithmetic by hand: four operations on (re, im) pairs.
pub fn fresnel_conductor(cos_i: f32, eta: f32, k: f32) -> f32 {
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let sqrt = |a: C| {
        let r = (a.0 * a.0 + a.1 * a.1).sqrt();
        let re = ((r + a.0) * 0.5).max(0.0).sqrt();
        let im = ((r - a.0) * 0.5).max(0.0).sqrt().copysign(a.1);
        (re, im)
    };
    let norm2 = |a: C| a.0 * a.0 + a.1 * a.1;
    let c = (cos_i as f64).clamp(0.0, 1.0);
    let n: C = (eta as f64, k as f64);
    let sin2 = 1.0 - c * c;
    let sin2_t = div((sin2, 0.0), mul(n, n));
    let cos_t = sqrt((1.0 - sin2_t.0, -sin2_t.1));
    let nc = mul(n, (c, 0.0));
    let r_parl = div(
        (nc.0 - cos_t.0, nc.1 - cos_t.1),
        (nc.0 + cos_t.0, nc.1 + cos_t.1),
    );
    let nct = mul(n, cos_t);
    let r_perp = div((c - nct.0, -nct.1), (c + nct.0, nct.1));
    (0.5 * (norm2(r_parl) + norm2(r_perp))) as f32
}

impl RoughConductor {
    fn fresnel(&self, cos: f32) -> Vec3 {
        Vec3::new(
            fresnel_conductor(cos, self.eta.x, self.k.x),
            fresnel_conductor(cos, self.eta.y, self.k.y),
            fresnel_conductor(cos, self.eta.z, self.k.z),
        ) * self.specular_reflectance
    }
}

impl Bsdf for RoughConductor {
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION | Lobes::GLOSSY
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        let h = (wi + wo).normalize();
        let d = self.ggx.d(h);
        if d == 0.0 {
            return Vec3::ZERO;
        }
        let g = self.ggx.g(wi, wo, h);
        self.fresnel(wi.dot(h)) * (d * g / (4.0 * wi.z))
    }

    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let h = (wi + wo).normalize();
        self.ggx.pdf_visible(wi, h) / (4.0 * wo.dot(h).abs())
    }

    fn sample(&self, wi: Vec3, _u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let m = self.ggx.sample_visible(wi, u2);
        let wo = reflect(wi, m);
        if wo.z <= 0.0 {
            return None;
        }
        let pdf = self.ggx.pdf_visible(wi, m) / (4.0 * wo.dot(m).abs());
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample {
            wo,
            weight: self.fresnel(wi.dot(m)) * self.ggx.g1(wo, m),
            pdf,
            delta: false,
            eta: 1.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    #[test]
    fn fresnel_of_a_conductor() {
        // η = 0, k = 1 reflects everything; a dielectric-like index (k = 0) gives Schlick's
        // normal-incidence value ((η − 1)/(η + 1))²; gold-like values at grazing go to 1.
        for c in [0.05f32, 0.5, 1.0] {
            assert!((fresnel_conductor(c, 0.0, 1.0) - 1.0).abs() < 1e-6);
        }
        assert!((fresnel_conductor(1.0, 1.5, 0.0) - 0.04).abs() < 1e-6);
        let f0 =
            ((0.2f32 - 1.0).powi(2) + 3.0f32.powi(2)) / ((0.2f32 + 1.0).powi(2) + 3.0f32.powi(2));
        assert!((fresnel_conductor(1.0, 0.2, 3.0) - f0).abs() < 1e-5);
        assert!(fresnel_conductor(0.0, 0.2, 3.0) > 0.999);
    }

    #[test]
    fn sampling_matches_pdf_weight_is_eval_over_pdf_and_energy_is_bounded() {
        let b = RoughConductor {
            ggx: Ggx { alpha: 0.3 },
            eta: Vec3::new(0.2, 0.9, 1.1),
            k: Vec3::new(3.0, 2.4, 2.2),
            specular_reflectance: Vec3::ONE,
        };
        let wis = [
            Vec3::new(0.0, 0.1, 0.995).normalize(),
            Vec3::new(0.7, 0.2, 0.3).normalize(),
        ];
        for (j, wi) in wis.into_iter().enumerate() {
            let o = test_sphere(
                SphereGrid::default(),
                100_000,
                20 + j as u64,
                |u1, u2| b.sample(wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(wi, wo) as f64,
            );
            assert!(o.p_value > sidak(wis.len()), "wi {wi}: p = {}", o.p_value);
            // Samples below the surface are refused: the density covers exactly the rest.
            assert!(
                (o.pdf_integral - o.sampled).abs() < 5e-3,
                "{} vs {}",
                o.pdf_integral,
                o.sampled
            );
            let mut rng = crate::sampling::Rng::new(5, j as u64);
            let mut albedo = Vec3::ZERO;
            let n = 20_000;
            for _ in 0..n {
                if let Some(s) = b.sample(wi, rng.next_f32(), rng.next_2d()) {
                    let w = b.eval(wi, s.wo) / s.pdf;
                    assert!((w - s.weight).abs().max_element() < 1e-3 * w.max_element().max(1.0));
                    albedo += s.weight;
                }
            }
            let albedo = albedo / n as f32;
            // No energy is made, and little lost at α = 0.3 beyond the Fresnel factor (blue F0 ≈ 0.52).
            assert!(
                albedo.max_element() <= 1.0 && albedo.min_element() > 0.4,
                "{albedo}"
            );
        }
    }
}
