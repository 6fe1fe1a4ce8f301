//! Trilinear mipmapping (Williams 1983): one isotropic level from the footprint's longer
//! screen-space derivative, bilinear on the two nearest levels, blended.
//!
//! The level is log2 of the derivative's length in texels (one pixel step), not of twice it:
//! the factor of two pbrt-v3 once had (fixed in its PR #275) blurs a minified checker by 2×.

use super::ellipse::Ellipse;
use super::pyramid::level_of;
use super::round::exp2;
use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::Vec4;

/// Trilinear filter.
pub struct Trilinear;

impl TextureFilter for Trilinear {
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
        let major = Ellipse::major_len_of(fp, tex.image.width, tex.image.height);
        let level = level_of(major * exp2(tex.lod_bias), mip.levels.len());
        let (v, n) = mip.trilinear(level, fp.uv, tex.wrap);
        stats.record(n, 1, false);
        v
    }
}
