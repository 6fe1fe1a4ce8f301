//! Equirectangular environment map, importance-sampled by luminance × sin θ.
//!
//! Mapping (Mitsuba 3's): a world direction d has u = atan2(d.x, −d.z) / 2π (wrapped into
//! [0, 1)) and v = acos(d.y) / π, with v = 0 the image's top row. So the image's centre column
//! looks down −z, a quarter to the right looks down +x, and the top row is straight up.
//! Radiance is bilinearly interpolated as Mitsuba's `envmap` does: column centres at
//! u = (x + ½)/W (wrapping), but rows at v = y/(H − 1), so the first row is the north pole
//! and the last the south pole. Sampling picks a cell of a W × H grid over (u, v) from a
//! piecewise-constant 2D distribution (marginal over rows, conditional within a row) whose
//! weights are the cell's mean radiance luminance × sin θ.

use super::{Emitter, EmitterHit, EmitterSample};
use crate::sampling::Distribution1D;
use crate::texture::bilinear::bilinear_at;
use crate::texture::{Image, Wrap, WrapMode};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// An environment map light.
#[derive(Debug)]
pub struct EnvMapLight {
    image: Image,
    scale: f32,
    rows: Distribution1D,
    cols: Vec<Distribution1D>,
}

const WRAP: Wrap = Wrap {
    u: WrapMode::Repeat,
    v: WrapMode::Clamp,
};

/// Direction → (u, v) in [0, 1)², Mitsuba's convention (see the module docs).
pub fn direction_to_uv(d: Vec3) -> Vec2 {
    let u = d.x.atan2(-d.z) * (0.5 / PI);
    let u = if u < 0.0 { u + 1.0 } else { u };
    Vec2::new(u.min(1.0 - f32::EPSILON), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// (u, v) → unit direction, the inverse of [`direction_to_uv`].
pub fn uv_to_direction(uv: Vec2) -> Vec3 {
    let (phi, theta) = (2.0 * PI * uv.x, PI * uv.y);
    let st = theta.sin();
    Vec3::new(st * phi.sin(), theta.cos(), -st * phi.cos())
}

/// The map's bilinear interpolation at `uv` with Mitsuba's placement (module docs).
fn interpolate(image: &Image, uv: Vec2) -> Vec3 {
    // `bilinear_at` puts texel centres at half-integers; Mitsuba's rows are at v (H − 1).
    let x = uv.x * image.width as f32;
    let y = uv.y * (image.height as f32 - 1.0).max(0.0) + 0.5;
    bilinear_at(image, WRAP, x, y).truncate()
}

impl EnvMapLight {
    /// Builds the map and its sampling distributions; `scale` multiplies the radiance.
    pub fn new(image: Image, scale: f32) -> Self {
        let (w, h) = (image.width, image.height);
        let mut cols = Vec::with_capacity(h);
        let mut row_weights = Vec::with_capacity(h);
        for y in 0..h {
            let sin_theta = (PI * (y as f32 + 0.5) / h as f32).sin();
            let weights: Vec<f32> = (0..w)
                .map(|x| {
                    // The cell's mean luminance from 3 × 3 points of the interpolated map.
                    let mut lum = 0.0;
                    for j in 0..3 {
                        for i in 0..3 {
                            let uv = Vec2::new(
                                (x as f32 + (i as f32 + 0.5) / 3.0) / w as f32,
                                (y as f32 + (j as f32 + 0.5) / 3.0) / h as f32,
                            );
                            let c = interpolate(&image, uv);
                            lum += (0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z).max(0.0);
                        }
                    }
                    lum / 9.0 * sin_theta
                })
                .collect();
            let d = Distribution1D::new(&weights);
            row_weights.push(weights.iter().sum::<f32>() / w as f32);
            cols.push(d);
        }
        EnvMapLight {
            rows: Distribution1D::new(&row_weights),
            cols,
            image,
            scale,
        }
    }

    /// The map's texels (linear, row 0 = straight up).
    pub fn image(&self) -> &Image {
        &self.image
    }

    /// The factor the map's radiance is multiplied by.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// Radiance arriving from direction `d` (pointing away from the scene).
    pub fn eval(&self, d: Vec3) -> Vec3 {
        interpolate(&self.image, direction_to_uv(d)) * self.scale
    }

    /// Solid-angle density of [`Emitter::sample`] returning `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let uv = direction_to_uv(d);
        let (w, h) = (self.image.width, self.image.height);
        let x = ((uv.x * w as f32) as usize).min(w - 1);
        let y = ((uv.y * h as f32) as usize).min(h - 1);
        let sin_theta = (PI * uv.y).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        self.rows.pdf_bin(y) * self.cols[y].pdf_bin(x) / (2.0 * PI * PI * sin_theta)
    }
}

impl Emitter for EnvMapLight {
    fn sample(&self, _p: Vec3, u: Vec2) -> Option<EmitterSample> {
        let (y, v, pdf_v) = self.rows.sample(u.y);
        let (_, uu, pdf_u) = self.cols[y].sample(u.x);
        if (PI * v).sin() <= 0.0 || pdf_u * pdf_v <= 0.0 {
            return None;
        }
        let wi = uv_to_direction(Vec2::new(uu, v));
        // The density is recomputed from the direction, exactly as MIS will when a BSDF sample
        // escapes: near the poles the round trip through acos would otherwise disagree.
        let pdf = self.pdf(wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(EmitterSample {
            wi,
            dist: f32::INFINITY,
            weight: self.eval(wi) / pdf,
            pdf,
            delta: false,
        })
    }
    fn eval(&self, hit: &EmitterHit) -> Vec3 {
        EnvMapLight::eval(self, hit.d)
    }
    fn pdf(&self, hit: &EmitterHit) -> f32 {
        EnvMapLight::pdf(self, hit.d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn uv_mapping_round_trips_and_matches_convention() {
        let d = Vec3::new(0.3, 0.5, -0.8).normalize();
        assert!((uv_to_direction(direction_to_uv(d)) - d).length() < 1e-5);
        assert!((direction_to_uv(Vec3::X).x - 0.25).abs() < 1e-6);
        assert!(direction_to_uv(Vec3::Y).y < 1e-6);
    }

    /// Mitsuba's row placement: row y at v = y / (H − 1), the first row straight up.
    #[test]
    fn rows_sit_where_mitsubas_do() {
        let mut img = Image::filled(4, 4, Vec4::ZERO);
        for y in 0..4 {
            for x in 0..4 {
                img.texels[y * 4 + x] = Vec4::splat(y as f32);
            }
        }
        let env = EnvMapLight::new(img, 1.0);
        assert!(env.eval(Vec3::Y).x.abs() < 1e-5);
        assert!((env.eval(-Vec3::Y).x - 3.0).abs() < 1e-5);
        // 45° from the zenith: v = 1/4, so y = 3/4 between rows 0 and 1.
        let d = Vec3::new(0.0, 1.0, -1.0).normalize();
        assert!((env.eval(d).x - 0.75).abs() < 1e-4, "{}", env.eval(d).x);
    }

    #[test]
    fn samples_at_the_edges_of_the_unit_square_are_finite() {
        // Black rows and columns next to bright ones: zero-density bins at the ends of the
        // marginal and of a conditional.
        let (w, h) = (8, 4);
        let mut img = Image::filled(w, h, Vec4::ZERO);
        for (i, t) in img.texels.iter_mut().enumerate() {
            if i % w == 3 && i / w != 0 {
                *t = Vec4::splat(2.0);
            }
        }
        let env = EnvMapLight::new(img, 1.0);
        crate::light::assert_finite_at_unit_edges(&env, Vec3::ZERO);
    }

    #[test]
    fn sampling_passes_chi2_against_its_pdf() {
        use crate::chi2::{test_sphere, SphereGrid, SIGNIFICANCE};
        // A smooth-ish map (texels 1–3) so the cells' midpoint integration is accurate.
        let (w, h) = (16, 8);
        let mut img = Image::filled(w, h, Vec4::splat(1.0));
        for y in 0..h {
            for x in 0..w {
                img.texels[y * w + x] = Vec4::splat(1.0 + ((x * 7 + y * 3) % 5) as f32 * 0.5);
            }
        }
        let env = EnvMapLight::new(img, 1.0);
        let grid = SphereGrid {
            z_bins: 24,
            phi_bins: 32,
        };
        let o = test_sphere(
            grid,
            200_000,
            5,
            |_, u| env.sample(Vec3::ZERO, u).map(|s| s.wi),
            |d| {
                Emitter::pdf(
                    &env,
                    &EmitterHit {
                        d,
                        dist: f32::INFINITY,
                        n: Vec3::ZERO,
                        uv: glam::Vec2::ZERO,
                    },
                ) as f64
            },
        );
        assert!(o.p_value > SIGNIFICANCE, "p = {}", o.p_value);
        assert!((o.pdf_integral - 1.0).abs() < 5e-3, "{}", o.pdf_integral);
    }

    #[test]
    fn sampling_density_integrates_to_one_and_matches_pdf() {
        // A map with one bright texel: E[1/pdf] is the measure of the sphere, 4π.
        let mut img = Image::filled(16, 8, Vec4::splat(1.0));
        img.texels[3 * 16 + 5] = Vec4::splat(5.0);
        let env = EnvMapLight::new(img, 1.0);
        let mut rng = crate::sampling::Rng::new(7, 1);
        let n = 200_000;
        let mut acc = 0.0f64;
        for _ in 0..n {
            // A sample exactly at a pole is refused; it contributes zero to the estimate.
            let Some(s) = env.sample(Vec3::ZERO, rng.next_2d()) else {
                continue;
            };
            assert!(
                (s.pdf - env.pdf(s.wi)).abs() <= 1e-3 * s.pdf,
                "{} {} {:?} {:?}",
                s.pdf,
                env.pdf(s.wi),
                s.wi,
                direction_to_uv(s.wi)
            );
            acc += 1.0 / s.pdf as f64;
        }
        let est = acc / n as f64;
        assert!((est - 4.0 * std::f64::consts::PI).abs() < 0.01, "{est}");
    }
}
