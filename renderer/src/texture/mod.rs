//! Image textures and their filters: images, footprints, wrap modes and one file per filter.
//!
//! Self-contained: nothing here knows about scenes, rays or integrators, so the module could
//! be published as its own crate. A lookup takes a texture-space footprint (uv and its
//! screen-space derivatives) and returns linear RGBA.

pub mod aniso;
pub mod area;
pub mod bilinear;
pub mod ellipse;
pub mod ewa;
#[cfg(target_arch = "x86_64")]
mod ewa_rows8;
mod ewa_sum;
pub mod filter;
pub mod footprint;
pub mod huge_pages;
pub mod image;
pub mod point;
pub mod pyramid;
pub mod pyramid_file;
pub mod resample;
pub mod ripmap;
pub mod round;
pub mod stats;
pub mod stochastic;
pub mod trilinear;
pub mod volume;
pub mod wrap;

#[cfg(test)]
mod fast_path_tests;
#[cfg(test)]
mod filter_tests;

pub use filter::{FilterKind, TextureFilter};
pub use footprint::UvFootprint;
pub use image::{ColorSpace, Image, ImageError};
pub use pyramid::{MipMap, RipMap};
pub use stats::FilterStats;
pub use wrap::{Wrap, WrapMode};

use glam::Vec4;
use std::sync::Arc;

/// An image with its wrap mode, filter and pyramids: what a scene's `[textures.NAME]` becomes.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    /// Linear-space texels (level 0).
    pub image: Arc<Image>,
    /// Wrap mode per axis.
    pub wrap: Wrap,
    /// Requested filter.
    pub filter: FilterKind,
    /// Cap on footprint eccentricity for anisotropic filters.
    pub max_anisotropy: f32,
    /// Levels added to every mip-based filter's level choice (positive: blurrier).
    pub lod_bias: f32,
    /// EWA's Gaussian falloff α: weight exp(−α r²) − exp(−α) on the footprint ellipse.
    pub ewa_alpha: f32,
    /// The mipmap, once [`ImageTexture::prepare`] has built it.
    pub mip: Option<Arc<MipMap>>,
    /// The ripmap, once [`ImageTexture::prepare`] has built it.
    pub rip: Option<Arc<RipMap>>,
}

impl ImageTexture {
    /// A texture with no pyramids built yet.
    pub fn new(image: Image, wrap: Wrap, filter: FilterKind, max_anisotropy: f32) -> Self {
        image.advise_huge_pages();
        ImageTexture {
            image: Arc::new(image),
            wrap,
            filter,
            max_anisotropy,
            lod_bias: 0.0,
            ewa_alpha: ewa::DEFAULT_ALPHA,
            mip: None,
            rip: None,
        }
    }

    /// Builds the pyramids `filter` needs, if not built already.
    pub fn prepare(&mut self, filter: FilterKind) {
        if filter.needs_mipmap() && self.mip.is_none() {
            let mip = MipMap::build(&self.image, self.wrap);
            mip.levels.iter().for_each(Image::advise_huge_pages);
            self.mip = Some(Arc::new(mip));
        }
        if filter == FilterKind::Ripmap && self.rip.is_none() {
            let rip = RipMap::build(&self.image, self.wrap);
            rip.levels.iter().for_each(Image::advise_huge_pages);
            self.rip = Some(Arc::new(rip));
        }
    }

    /// Uses a file's own levels instead of building them (`levels = "file"`): a mipmap file
    /// gives the mipmap, a ripmap file the ripmap and its diagonal as the mipmap; level 0
    /// becomes the texture's image. Fails for a file without levels, or a mipmap file when
    /// `filter` reads a ripmap.
    pub fn use_file_levels(
        &mut self,
        levels: pyramid_file::FileLevels,
        filter: FilterKind,
    ) -> Result<(), String> {
        use pyramid_file::FileLevels;
        let mip = pyramid_file::mip_of(&levels);
        match levels {
            FileLevels::Single(_) => {
                return Err(
                    "has no levels: not a tiled mipmap or ripmap EXR (write one with `weft \
                     maketx`)"
                        .into(),
                )
            }
            FileLevels::Mip(_) if filter == FilterKind::Ripmap => {
                return Err(
                    "holds a mipmap; the ripmap filter needs a ripmap file (`weft maketx \
                     --ripmap`)"
                        .into(),
                )
            }
            FileLevels::Mip(_) => {}
            FileLevels::Rip(r) => {
                r.levels.iter().for_each(Image::advise_huge_pages);
                self.rip = Some(Arc::new(r));
            }
        }
        let mip = mip.ok_or("has no levels")?;
        mip.levels.iter().for_each(Image::advise_huge_pages);
        self.image = Arc::new(mip.levels[0].clone());
        self.image.advise_huge_pages();
        self.mip = Some(Arc::new(mip));
        Ok(())
    }

    /// The mean linear RGB over level 0's texels (how much a texture reflects on average).
    pub fn mean_rgb(&self) -> glam::Vec3 {
        let n = self.image.texels.len().max(1) as f64;
        let s = self.image.texels.iter().fold([0.0f64; 3], |a, t| {
            [a[0] + t.x as f64, a[1] + t.y as f64, a[2] + t.z as f64]
        });
        glam::Vec3::new((s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32)
    }

    /// A level-marker texture (see [`MipMap::level_markers`]) of `size` × `size` texels.
    pub fn level_markers(size: usize, filter: FilterKind, max_anisotropy: f32) -> Self {
        let mip = MipMap::level_markers(size);
        let image = mip.levels[0].clone();
        ImageTexture {
            image: Arc::new(image),
            wrap: Wrap::default(),
            filter,
            max_anisotropy,
            lod_bias: 0.0,
            ewa_alpha: ewa::DEFAULT_ALPHA,
            mip: Some(Arc::new(mip)),
            rip: Some(Arc::new(RipMap::level_markers(size))),
        }
    }

    /// Bytes a `width` × `height` texture needs with the pyramids `filter` reads: level 0 as
    /// RGBA f32, a mipmap's third more, a ripmap's four times level 0 (estimated before
    /// anything is allocated, for the memory limit).
    pub fn memory_estimate(width: usize, height: usize, filter: FilterKind) -> u64 {
        let level0 = (width as u64)
            .saturating_mul(height as u64)
            .saturating_mul(16);
        let mut total = level0;
        if filter.needs_mipmap() {
            total = total.saturating_add(level0.saturating_mul(4) / 3);
        }
        if filter == FilterKind::Ripmap {
            total = total.saturating_add(level0.saturating_mul(4));
        }
        total
    }

    /// Bytes held by the pyramids (level 0 included in each, as it is stored in each).
    pub fn pyramid_bytes(&self) -> usize {
        self.mip.as_ref().map_or(0, |m| m.memory_bytes())
            + self.rip.as_ref().map_or(0, |r| r.memory_bytes())
    }

    /// Filtered linear RGBA at a footprint with `filter`; `u` is a uniform sample for the
    /// stochastic filter. Falls back to bilinear when a needed pyramid was not prepared.
    pub fn lookup(
        &self,
        fp: &UvFootprint,
        filter: FilterKind,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        filter.filter().lookup(self, fp, u, stats)
    }

    /// [`ImageTexture::lookup`] of every footprint in `fps` into `out`, bit-identical to one
    /// call each; faster where the filter runs lookups in lanes ([`TextureFilter::lookup_batch`]).
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn lookup_batch(
        &self,
        fps: &[UvFootprint],
        filter: FilterKind,
        u: &[Vec4],
        out: &mut [Vec4],
        stats: &mut FilterStats,
    ) {
        filter.filter().lookup_batch(self, fps, u, out, stats)
    }
}
