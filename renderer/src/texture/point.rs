//! Nearest-texel lookup on level 0: no filtering at all, the aliasing baseline.

use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::Vec4;

/// Nearest-texel filter.
pub struct Point;

impl TextureFilter for Point {
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        _u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        let (image, wrap) = (&*tex.image, tex.wrap);
        stats.record(1, 1, false);
        let (x, y) = image.uv_to_texel(fp.uv);
        image.texel(
            wrap.u.apply(super::round::floor(x) as i64, image.width),
            wrap.v.apply(super::round::floor(y) as i64, image.height),
        )
    }
}
