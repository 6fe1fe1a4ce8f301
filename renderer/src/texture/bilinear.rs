//! Bilinear interpolation of the four texels around a point on level 0 (no prefiltering).

use super::{FilterStats, Image, ImageTexture, TextureFilter, UvFootprint, Wrap};
use glam::Vec4;

/// Bilinear filter; texel centres sit at half-integer coordinates, as in Mitsuba and pbrt.
pub struct Bilinear;

/// Bilinearly interpolated texel value at continuous texel coordinates (x, y).
pub fn bilinear_at(image: &Image, wrap: Wrap, x: f32, y: f32) -> Vec4 {
    let (x, y) = (x - 0.5, y - 0.5);
    let (x0, y0) = (super::round::floor(x), super::round::floor(y));
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let xa = wrap.u.apply(x0, image.width);
    let xb = wrap.u.apply(x0 + 1, image.width);
    let ya = wrap.v.apply(y0, image.height);
    let yb = wrap.v.apply(y0 + 1, image.height);
    let top = image.texel(xa, ya) * (1.0 - fx) + image.texel(xb, ya) * fx;
    let bottom = image.texel(xa, yb) * (1.0 - fx) + image.texel(xb, yb) * fx;
    top * (1.0 - fy) + bottom * fy
}

impl TextureFilter for Bilinear {
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        _u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        stats.record(4, 1, false);
        let (x, y) = tex.image.uv_to_texel(fp.uv);
        bilinear_at(&tex.image, tex.wrap, x, y)
    }
}
