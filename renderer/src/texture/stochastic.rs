//! Stochastic texture filtering (Pharr et al., "Filtering After Shading with Stochastic
//! Texture Filtering", 2024): each lookup reads one texel, drawn from the EWA filter's
//! Gaussian over the footprint ellipse, so that filtering converges with the pixel's samples
//! at a fraction of the texel reads.
//!
//! With u = (u₀, u₁, u₂, u₃): u₀ first picks one of the two levels EWA would blend (with the
//! blend's probability) and is then reused, rescaled, for the radius; the radius follows EWA's
//! 2D kernel exp(−α r²) − exp(−α) on r < 1 by inverting its CDF (bisection: it has no closed
//! form); u₁ gives the angle. At the
//! sampled point, u₂ and u₃ pick one of the four surrounding texels with its bilinear weight
//! (stochastic bilinear), so the expected value is the Gaussian over the bilinearly
//! reconstructed level rather than over its blocky nearest-texel version.

use super::ellipse::Ellipse;
use super::ewa::{ellipse_at_level, ewa_level_of};
use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::{Vec2, Vec4};

/// Stochastic EWA filter.
pub struct Stochastic;

/// The radius r < 1 at which the fraction `u` of EWA's 2D kernel exp(−α r²) − exp(−α) lies
/// within r: the inverse of G(x) = (1 − e^(−αx))/α − e^(−α)·x at x = r², by bisection (G is
/// increasing on [0, 1]).
pub fn kernel_radius(u: f32, alpha: f32) -> f32 {
    let a = alpha as f64;
    let tail = (-a).exp();
    let g = |x: f64| (1.0 - (-a * x).exp()) / a - tail * x;
    let target = u as f64 * g(1.0);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..26 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).sqrt() as f32
}

impl TextureFilter for Stochastic {
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        let Some(mip) = &tex.mip else {
            return super::bilinear::Bilinear.lookup(tex, fp, u, stats);
        };
        let e = Ellipse::from_footprint(fp, tex.image.width, tex.image.height, tex.max_anisotropy);
        let level = ewa_level_of(&e, mip, tex.lod_bias);
        let (l0, f) = super::pyramid::split_level(level);
        let f = if l0 + 1 < mip.levels.len() { f } else { 0.0 };
        let (l, ur) = if u.x < f {
            (l0 + 1, u.x / f)
        } else {
            (l0, (u.x - f) / (1.0 - f))
        };
        let img = &mip.levels[l];
        // No minimum size: a point sample needs no texel centre inside the ellipse, and the
        // stochastic bilinear step below already reconstructs between texels.
        let (c, major, minor) = ellipse_at_level(&e, &tex.image, img, 0.0);
        let r = kernel_radius(ur.min(1.0), tex.ewa_alpha);
        let phi = 2.0 * std::f32::consts::PI * u.y;
        let p = c + major * (r * phi.cos()) + minor * (r * phi.sin());
        // Stochastic bilinear: texel x0 or x0 + 1 with probabilities (1 − fx, fx), same in y.
        let q = p - Vec2::splat(0.5);
        let (x0, y0) = (super::round::floor(q.x), super::round::floor(q.y));
        let x = x0 as i64 + (u.z < q.x - x0) as i64;
        let y = y0 as i64 + (u.w < q.y - y0) as i64;
        stats.record(1, 1, e.clamped);
        img.texel(
            tex.wrap.u.apply(x, img.width),
            tex.wrap.v.apply(y, img.height),
        )
    }
}
