//! The GGX (Trowbridge–Reitz) microfacet distribution as Mitsuba 3's `MicrofacetDistribution`
//! evaluates it (isotropic roughness α): normal density D, the separable Smith shadowing
//! G = G1(wi) G1(wo), and sampling of the normals visible from `wi` (Heitz 2018, "Sampling the
//! GGX distribution of visible normals"), whose density is G1(wi) max(0, wi·m) D(m) / cos θi.
//! Directions in the local frame (normal +z), both above the surface.

use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Isotropic GGX with roughness `alpha` (the microfacet slopes' RMS width; Mitsuba's `alpha`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness α > 0.
    pub alpha: f32,
}

impl Ggx {
    /// Density of microfacet normals `m`, per unit projected area (∫ D(m) cos θm dω = 1).
    pub fn d(&self, m: Vec3) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let a2 = self.alpha * self.alpha;
        let c2 = m.z * m.z;
        let t = c2 * (a2 - 1.0) + 1.0;
        a2 / (PI * t * t)
    }

    /// Smith's masking of microfacet `m` seen from `v`.
    pub fn g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let c2 = v.z * v.z;
        let tan2 = ((1.0 - c2) / c2).max(0.0);
        2.0 / (1.0 + (1.0 + self.alpha * self.alpha * tan2).sqrt())
    }

    /// Separable shadowing-masking of the pair.
    pub fn g(&self, wi: Vec3, wo: Vec3, m: Vec3) -> f32 {
        self.g1(wi, m) * self.g1(wo, m)
    }

    /// Density of [`Ggx::sample_visible`] returning `m` for viewer `wi`.
    pub fn pdf_visible(&self, wi: Vec3, m: Vec3) -> f32 {
        if wi.z <= 0.0 {
            return 0.0;
        }
        self.g1(wi, m) * wi.dot(m).max(0.0) * self.d(m) / wi.z
    }

    /// A microfacet normal visible from `wi` (above the surface), from a 2D uniform sample.
    pub fn sample_visible(&self, wi: Vec3, u: Vec2) -> Vec3 {
        let a = self.alpha;
        // The view direction in the hemisphere configuration (roughness stretched away).
        let vh = Vec3::new(a * wi.x, a * wi.y, wi.z).normalize();
        let len2 = vh.x * vh.x + vh.y * vh.y;
        let t1 = if len2 > 0.0 {
            Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = vh.cross(t1);
        // A point on the disk, warped onto the half of it the view direction sees.
        let r = u.x.sqrt();
        let phi = 2.0 * PI * u.y;
        let (p1, p2) = (r * phi.cos(), r * phi.sin());
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
        Vec3::new(a * nh.x, a * nh.y, nh.z.max(1e-7)).normalize()
    }
}

/// `wi` mirrored about `m`.
pub fn reflect(wi: Vec3, m: Vec3) -> Vec3 {
    2.0 * wi.dot(m) * m - wi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    #[test]
    fn normals_are_normalised_and_visible_sampling_matches_its_density() {
        for (k, alpha) in [0.1f32, 0.3, 0.8].into_iter().enumerate() {
            let g = Ggx { alpha };
            // ∫ D(m) cos θm dω = 1.
            let o = test_sphere(
                SphereGrid::default(),
                1,
                0,
                |_, _| None,
                |m| (g.d(m) * m.z.max(0.0)) as f64,
            );
            assert!(
                (o.pdf_integral - 1.0).abs() < 2e-3,
                "α {alpha}: {}",
                o.pdf_integral
            );
            for (j, wi) in [
                Vec3::Z,
                Vec3::new(0.8, 0.0, 0.6),
                Vec3::new(-0.2, 0.97, 0.14).normalize(),
            ]
            .into_iter()
            .enumerate()
            {
                let o = test_sphere(
                    SphereGrid::default(),
                    100_000,
                    (k * 3 + j) as u64,
                    |_, u| Some(g.sample_visible(wi, u)),
                    |m| g.pdf_visible(wi, m) as f64,
                );
                assert!(
                    o.p_value > sidak(9),
                    "α {alpha}, wi {wi}: p = {}",
                    o.p_value
                );
                assert!(
                    (o.pdf_integral - 1.0).abs() < 5e-3,
                    "α {alpha}: {}",
                    o.pdf_integral
                );
            }
        }
    }
}
