//! Texture-space footprints: where a lookup is and how far it spreads across one pixel.

use glam::Vec2;

/// Texture-space position and its screen-space derivatives at a hit point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UvFootprint {
    /// Texture coordinates (v = 0 at the image's bottom row, as in OBJ).
    pub uv: Vec2,
    /// d(uv)/dx for a one-pixel step right (zero when unknown).
    pub duv_dx: Vec2,
    /// d(uv)/dy for a one-pixel step down (zero when unknown).
    pub duv_dy: Vec2,
}

impl UvFootprint {
    /// A point lookup with no extent.
    pub fn at(uv: Vec2) -> Self {
        UvFootprint {
            uv,
            ..Default::default()
        }
    }
}
