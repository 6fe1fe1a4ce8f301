//! Nearest-texel lookup on level 0: no filtering at all, the aliasing baseline.

use super::{Image, TextureFilter, UvFootprint, Wrap};
use glam::Vec4;

/// Nearest-texel filter.
pub struct Point;

impl TextureFilter for Point {
    fn lookup(&self, image: &Image, wrap: Wrap, fp: &UvFootprint) -> Vec4 {
        let (x, y) = image.uv_to_texel(fp.uv);
        image.texel(
            wrap.u.apply(x.floor() as i64, image.width),
            wrap.v.apply(y.floor() as i64, image.height),
        )
    }
}
