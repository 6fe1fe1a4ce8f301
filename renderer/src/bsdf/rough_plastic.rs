//! Rough plastic: a diffuse base under a rough dielectric coating, as Mitsuba 3's
//! `roughplastic` plugin with `distribution = "ggx"` and `sample_visible = true`.
//!
//! Parameters (scene keys of `type = "roughplastic"`):
//! - `diffuse_reflectance` — the base's albedo: a number, `[r, g, b]` or a texture; default 0.5.
//! - `alpha` — GGX roughness of the coating, default 0.1.
//! - `int_ior`, `ext_ior` — indices inside and outside the coating, default 1.49
//!   (polypropylene) and 1.000277 (air), Mitsuba's defaults.
//! - `specular_reflectance` — a factor on the coating's reflection, default 1.
//! - `nonlinear` — account for the colour shift of light bouncing inside the coating (the
//!   base albedo enters the internal reflection term), default false.
//!
//! f = F D G / (4 cos θi cos θo) × specular_reflectance
//!   + ρ / (1 − r) · t(cos θi) t(cos θo) / (π η²),
//!
//! with t(μ) the rough coating's directional transmittance (1 − its reflectance seen from
//! outside, shadowing included) and r its hemispherically averaged reflectance seen from inside
//! (r ρ instead of r when `nonlinear`). t is tabulated at [`LUT_SIZE`] values of μ in [0, 1] and
//! interpolated linearly, r is the mean of 2 μ R(μ) over the same points — the quantities
//! Mitsuba's plugin uses — each integrated over the coating's visible normals by a midpoint rule
//! fine enough that its error is far below a render's noise. Sampling picks the coating's lobe
//! with probability ∝ (1 − t(cos θi)) · s̄ / (s̄ + ρ̄), ρ̄ and s̄ the mean diffuse and specular
//! reflectances, else the cosine-weighted base.

use super::dielectric::fresnel_dielectric;
use super::microfacet::{reflect, Ggx};
use super::{Bsdf, BsdfSample, Lobes};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Values of μ = cos θ at which the coating's transmittance is tabulated.
pub const LUT_SIZE: usize = 64;

/// The coating's precomputed transmittance and internal reflectance (per material, at load).
#[derive(Clone, Debug, PartialEq)]
pub struct CoatingLut {
    /// t(μ) at μ = k / (LUT_SIZE − 1).
    pub transmittance: Vec<f32>,
    /// The coating's mean reflectance seen from inside, r.
    pub internal_reflectance: f32,
}

/// Midpoint points per side of the visible-normal sample square.
const QUAD: usize = 96;

/// E over visible normals m of `f(m)` for viewer `wi` (the sample square, midpoint rule).
fn visible_mean(g: &Ggx, wi: Vec3, f: impl Fn(Vec3) -> f64) -> f64 {
    let mut acc = 0.0;
    for a in 0..QUAD {
        for b in 0..QUAD {
            let u = Vec2::new(
                (a as f32 + 0.5) / QUAD as f32,
                (b as f32 + 0.5) / QUAD as f32,
            );
            acc += f(g.sample_visible(wi, u));
        }
    }
    acc / (QUAD * QUAD) as f64
}

impl CoatingLut {
    /// [`CoatingLut::new`], memoized for the process: scenes repeat the same coatings (and the
    /// tables take milliseconds to integrate). At most 256 are kept; then the memo restarts.
    pub fn shared(alpha: f32, eta: f32) -> std::sync::Arc<CoatingLut> {
        use std::collections::HashMap;
        use std::sync::{Arc, Mutex};
        type Memo = HashMap<(u32, u32), Arc<CoatingLut>>;
        static MEMO: Mutex<Option<Memo>> = Mutex::new(None);
        let key = (alpha.to_bits(), eta.to_bits());
        if let Some(l) = MEMO
            .lock()
            .ok()
            .and_then(|m| m.as_ref()?.get(&key).cloned())
        {
            return l;
        }
        let lut = Arc::new(CoatingLut::new(alpha, eta));
        if let Ok(mut m) = MEMO.lock() {
            let map = m.get_or_insert_with(HashMap::new);
            if map.len() >= 256 {
                map.clear();
            }
            map.insert(key, lut.clone());
        }
        lut
    }

    /// The tables for a GGX coating of roughness `alpha` and relative index `eta` (inside over
    /// outside).
    pub fn new(alpha: f32, eta: f32) -> Self {
        let g = Ggx { alpha };
        let mus: Vec<f32> = (0..LUT_SIZE)
            .map(|k| (k as f32 / (LUT_SIZE - 1) as f32).max(1e-6))
            .collect();
        let dir = |mu: f32| Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
        let transmittance = mus
            .iter()
            .map(|&mu| {
                let wi = dir(mu);
                visible_mean(&g, wi, |m| {
                    let c = wi.dot(m);
                    let (f, cos_t, eta_t) = fresnel_dielectric(c, eta);
                    if f >= 1.0 {
                        return 0.0;
                    }
                    // Refracted through m into the coating.
                    let inv = 1.0 / eta_t;
                    let wt = (m * (c * inv - cos_t) - wi * inv).normalize();
                    if wt.z * wi.z >= 0.0 {
                        return 0.0;
                    }
                    (g.g1(wt, m) * (1.0 - f)) as f64
                }) as f32
            })
            .collect();
        let inside: f64 = mus
            .iter()
            .map(|&mu| {
                let wi = dir(mu);
                let r = visible_mean(&g, wi, |m| {
                    let wo = reflect(wi, m);
                    if wo.z <= 0.0 {
                        return 0.0;
                    }
                    let (f, _, _) = fresnel_dielectric(wi.dot(m), 1.0 / eta);
                    (g.g1(wo, m) * f) as f64
                });
                r * mu as f64
            })
            .sum();
        CoatingLut {
            transmittance,
            internal_reflectance: (2.0 * inside / LUT_SIZE as f64) as f32,
        }
    }

    /// t(μ), interpolated.
    pub fn t(&self, mu: f32) -> f32 {
        let x = mu.clamp(0.0, 1.0) * (LUT_SIZE - 1) as f32;
        let i = (x as usize).min(LUT_SIZE - 2);
        let f = x - i as f32;
        self.transmittance[i] * (1.0 - f) + self.transmittance[i + 1] * f
    }
}

/// The probability weight of the coating's lobe, s̄ / (s̄ + ρ̄), from the mean specular and
/// diffuse reflectances (½ when both are zero).
pub fn specular_weight(specular_mean: f32, diffuse_mean: f32) -> f32 {
    let sum = specular_mean + diffuse_mean;
    if sum > 0.0 {
        specular_mean / sum
    } else {
        0.5
    }
}

/// A rough plastic at a surface point.
#[derive(Clone, Copy, Debug)]
pub struct RoughPlastic<'a> {
    /// The coating's microfacets.
    pub ggx: Ggx,
    /// Relative index of the coating (inside over outside).
    pub eta: f32,
    /// The base's albedo here.
    pub diffuse: Vec3,
    /// Factor on the coating's reflection.
    pub specular_reflectance: Vec3,
    /// Whether internal reflection tints by the base albedo.
    pub nonlinear: bool,
    /// Probability weight of the coating's lobe before transmittance, s̄ / (s̄ + ρ̄).
    pub specular_weight: f32,
    /// The coating's tables.
    pub lut: &'a CoatingLut,
    /// Tables at a rougher α to interpolate towards (the same as `lut` for a fixed α).
    pub lut_hi: &'a CoatingLut,
    /// Weight of `lut_hi` (0 for a fixed α).
    pub lut_w: f32,
}

impl RoughPlastic<'_> {
    /// The coating's transmittance at μ, interpolated between the two tables.
    fn t(&self, mu: f32) -> f32 {
        let a = self.lut.t(mu);
        if self.lut_w == 0.0 {
            return a;
        }
        a + (self.lut_hi.t(mu) - a) * self.lut_w
    }

    /// The coating's internal reflectance, interpolated between the two tables.
    fn internal_reflectance(&self) -> f32 {
        let a = self.lut.internal_reflectance;
        a + (self.lut_hi.internal_reflectance - a) * self.lut_w
    }

    /// Probability of sampling the coating's lobe for `wi`.
    fn prob_specular(&self, wi: Vec3) -> f32 {
        let t = self.t(wi.z);
        let s = (1.0 - t) * self.specular_weight;
        let d = t * (1.0 - self.specular_weight);
        if s + d > 0.0 {
            s / (s + d)
        } else {
            0.0
        }
    }
}

impl Bsdf for RoughPlastic<'_> {
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION | Lobes::GLOSSY | Lobes::DIFFUSE
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        let h = (wi + wo).normalize();
        let (f, _, _) = fresnel_dielectric(wi.dot(h), self.eta);
        let spec =
            self.specular_reflectance * (f * self.ggx.d(h) * self.ggx.g(wi, wo, h) / (4.0 * wi.z));
        let r = self.internal_reflectance();
        let denom = if self.nonlinear {
            Vec3::ONE - self.diffuse * r
        } else {
            Vec3::splat(1.0 - r)
        };
        let t = self.t(wi.z) * self.t(wo.z);
        let diff = self.diffuse / denom * (FRAC_1_PI / (self.eta * self.eta) * wo.z * t);
        spec + diff
    }

    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let ps = self.prob_specular(wi);
        let h = (wi + wo).normalize();
        let spec = self.ggx.d(h) * self.ggx.g1(wi, h) / (4.0 * wi.z);
        ps * spec + (1.0 - ps) * cosine_hemisphere_pdf(wo)
    }

    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = if u1 < self.prob_specular(wi) {
            reflect(wi, self.ggx.sample_visible(wi, u2))
        } else {
            square_to_cosine_hemisphere(u2)
        };
        let pdf = self.pdf(wi, wo);
        if !(pdf > 0.0 && pdf.is_finite()) {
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
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    #[test]
    fn coating_tables_are_physical() {
        let lut = CoatingLut::new(0.2, 1.5);
        // Near normal incidence a smooth-ish coating transmits about 1 − 0.04.
        assert!((lut.t(1.0) - 0.96).abs() < 0.01, "{}", lut.t(1.0));
        // Transmittance falls towards grazing; nothing is created.
        assert!(lut.t(0.05) < lut.t(0.5) && lut.t(0.5) <= lut.t(1.0) + 1e-4);
        assert!(lut.transmittance.iter().all(|&t| (0.0..=1.0).contains(&t)));
        // From inside, total internal reflection beyond ~42° makes r large (≈ 0.6 for a smooth
        // coating); the rough coating's shadowing lowers it. Mitsuba 3.9.1's plugin gives the same
        // diffuse values as these tables to 5e-5 (α 0.2, η 1.5, checked through its eval).
        assert!(
            (0.45..0.6).contains(&lut.internal_reflectance),
            "{}",
            lut.internal_reflectance
        );
    }

    #[test]
    fn sampling_matches_pdf_and_energy_is_conserved() {
        let lut = CoatingLut::new(0.3, 1.49);
        let b = RoughPlastic {
            ggx: Ggx { alpha: 0.3 },
            eta: 1.49,
            diffuse: Vec3::new(0.8, 0.4, 0.1),
            specular_reflectance: Vec3::ONE,
            nonlinear: false,
            specular_weight: 1.0 / (1.0 + (0.8 + 0.4 + 0.1) / 3.0),
            lut: &lut,
            lut_hi: &lut,
            lut_w: 0.0,
        };
        let wis = [
            Vec3::new(0.1, 0.0, 0.995).normalize(),
            Vec3::new(0.8, 0.1, 0.3).normalize(),
        ];
        for (j, wi) in wis.into_iter().enumerate() {
            let o = test_sphere(
                SphereGrid::default(),
                100_000,
                40 + j as u64,
                |u1, u2| b.sample(wi, u1, u2).map(|s| s.wo),
                |wo| b.pdf(wi, wo) as f64,
            );
            assert!(o.p_value > sidak(wis.len()), "wi {wi}: p = {}", o.p_value);
            assert!((o.pdf_integral - o.sampled).abs() < 5e-3);
            let mut rng = crate::sampling::Rng::new(6, j as u64);
            let n = 20_000;
            let mut albedo = Vec3::ZERO;
            for _ in 0..n {
                if let Some(s) = b.sample(wi, rng.next_f32(), rng.next_2d()) {
                    albedo += s.weight;
                }
            }
            let albedo = albedo / n as f32;
            assert!(albedo.max_element() < 1.0, "{albedo}");
        }
    }
}
