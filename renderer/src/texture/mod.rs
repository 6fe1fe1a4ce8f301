//! Image textures and their filters: images, footprints, wrap modes and one file per filter.
//!
//! Self-contained: nothing here knows about scenes, rays or integrators, so the module could
//! be published as its own crate. A lookup takes a texture-space footprint (uv and its
//! screen-space derivatives) and returns linear RGBA.

pub mod bilinear;
pub mod filter;
pub mod footprint;
pub mod image;
pub mod point;
pub mod wrap;

pub use filter::{FilterKind, TextureFilter};
pub use footprint::UvFootprint;
pub use image::{ColorSpace, Image, ImageError};
pub use wrap::{Wrap, WrapMode};

use glam::Vec4;

/// An image with its wrap mode and filter: what a scene's `[textures.NAME]` becomes.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    /// Linear-space texels.
    pub image: std::sync::Arc<Image>,
    /// Wrap mode per axis.
    pub wrap: Wrap,
    /// Requested filter.
    pub filter: FilterKind,
    /// Cap on footprint eccentricity for anisotropic filters.
    pub max_anisotropy: f32,
}

impl ImageTexture {
    /// Filtered linear RGBA at a footprint, using `filter` (the texture's own unless overridden).
    pub fn lookup(&self, fp: &UvFootprint, filter: FilterKind) -> Vec4 {
        filter.filter().lookup(&self.image, self.wrap, fp)
    }
}
