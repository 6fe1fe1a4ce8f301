//! Feline-style anisotropic filtering (McCormack et al. 1999), as OpenImageIO's
//! TextureSystem does it: N ≈ 2·aspect − 1 trilinear probes spread along the footprint
//! ellipse's major axis, Gaussian-weighted, at the level of the (clamped) minor axis.

use super::ellipse::Ellipse;
use super::pyramid::level_of;
use super::round::{dim_f32, exp2};
use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::{Vec2, Vec4};

/// Feline anisotropic filter.
pub struct Aniso;

impl TextureFilter for Aniso {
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
        let (w, h) = (dim_f32(tex.image.width), dim_f32(tex.image.height));
        let e = Ellipse::from_footprint(fp, tex.image.width, tex.image.height, tex.max_anisotropy);
        let (la, lb) = (e.major_len(), e.minor_len().max(1e-8));
        let level = level_of(lb * exp2(tex.lod_bias), mip.levels.len());
        let aspect = (la / lb).max(1.0);
        let n = ((2.0 * aspect - 1.0).round() as usize).max(1);
        if n == 1 {
            let (v, t) = mip.trilinear(level, fp.uv, tex.wrap);
            stats.record(t, 1, e.clamped);
            return v;
        }
        // Probes cover the major axis minus the minor radius at each end; in uv units.
        let reach = if la > 0.0 {
            e.major * ((la - lb) / la)
        } else {
            Vec2::ZERO
        };
        let reach_uv = Vec2::new(reach.x / w, -reach.y / h);
        let mut acc = Vec4::ZERO;
        let mut wsum = 0.0;
        let mut texels = 0;
        for i in 0..n {
            let s = 2.0 * i as f32 / (n - 1) as f32 - 1.0;
            let wt = (-2.0 * s * s).exp();
            let (v, t) = mip.trilinear(level, fp.uv + reach_uv * s, tex.wrap);
            acc += v * wt;
            wsum += wt;
            texels += t;
        }
        stats.record(texels, n as u64, e.clamped);
        acc / wsum
    }
}
