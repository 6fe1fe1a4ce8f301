//! Pixel samplers: where in the pixel each camera sample lands and the numbers each path
//! consumes after it, dimension by dimension.
//!
//! Four kinds, each deterministic per (seed, pixel, sample index) and so independent of the
//! thread count and of the order samples are taken in:
//! - `independent`: one PCG32 stream per pixel sample (weft's original sampler; references and
//!   the Welch test use it, because only independent samples give an unbiased per-pixel
//!   variance);
//! - `stratified`: every dimension (1D, or 2D pairs) cut into `spp` strata, each stratum used
//!   once per pixel, jittered, the strata shuffled per dimension (pbrt-v4's `StratifiedSampler`
//!   for any spp);
//! - `sobol`: Owen-scrambled Sobol (0,2)-sequence points, padded: each 2D pair of dimensions
//!   gets its own scramble and sample-index shuffle (pbrt-v4's `PaddedSobolSampler`), so every
//!   pair of dimensions a path uses has good 2D projections;
//! - `center`: every sample at the pixel centre with footprints one pixel wide, later
//!   dimensions independent (pbrt-v4's `--disable-pixel-jitter`, OpenImageIO's `testtex`): at
//!   1 spp, one texture lookup per pixel at the exact centre, for evaluating filters.

pub mod permute;
pub mod sobol;
pub mod stratified;

use crate::sampling::Rng;
use glam::{Vec2, Vec4};

/// A source of sample values for one camera sample, dimension after dimension.
pub trait Sampler {
    /// The next dimension, uniform in [0, 1).
    fn next_f32(&mut self) -> f32;
    /// The next two dimensions, as one well-distributed 2D point in [0, 1)².
    fn next_2d(&mut self) -> Vec2;
    /// The next four dimensions, as two 2D points (x, y, then z, w).
    fn next_4d(&mut self) -> Vec4 {
        let a = self.next_2d();
        let b = self.next_2d();
        Vec4::new(a.x, a.y, b.x, b.y)
    }
    /// Passes over the next four dimensions as [`Sampler::next_4d`] would, without the values:
    /// a path skips the texture-lookup dimensions of an untextured hit this way, and every
    /// later dimension is the one it would have been.
    fn skip_4d(&mut self) {
        self.next_4d();
    }
}

impl Sampler for Rng {
    fn next_f32(&mut self) -> f32 {
        Rng::next_f32(self)
    }
    fn next_2d(&mut self) -> Vec2 {
        Rng::next_2d(self)
    }
    fn next_4d(&mut self) -> Vec4 {
        Rng::next_4d(self)
    }
}

/// The sampler names `[film] sampler` and `--sampler` accept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent uniform samples (one PCG32 stream per pixel sample).
    Independent,
    /// Jittered strata in every dimension, shuffled per dimension.
    Stratified,
    /// Padded Owen-scrambled Sobol: the default, lowest error at equal spp (BENCHMARKS.md).
    #[default]
    Sobol,
    /// Pixel centres, one-pixel footprints; later dimensions independent.
    Center,
}

impl SamplerKind {
    /// Every sampler, in the order the docs list them.
    pub const ALL: [SamplerKind; 4] = [
        SamplerKind::Independent,
        SamplerKind::Stratified,
        SamplerKind::Sobol,
        SamplerKind::Center,
    ];

    /// The name the scene format uses.
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Independent => "independent",
            SamplerKind::Stratified => "stratified",
            SamplerKind::Sobol => "sobol",
            SamplerKind::Center => "center",
        }
    }
}

impl std::str::FromStr for SamplerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown sampler `{s}`, expected one of {}",
                    Self::ALL.map(|k| k.name()).join(", ")
                )
            })
    }
}

/// The sample stream of one camera sample: what the render loop hands the integrator.
#[derive(Clone, Debug)]
pub enum PixelSampler {
    /// Independent samples.
    Independent(Rng),
    /// Stratified samples.
    Stratified(stratified::Stratified),
    /// Padded Owen-scrambled Sobol samples.
    Sobol(sobol::PaddedSobol),
    /// Pixel centre, then independent samples.
    Center(Rng),
}

impl PixelSampler {
    /// The stream of sample `index` (of `spp`) of pixel number `pixel`, with `seed`.
    pub fn new(kind: SamplerKind, seed: u64, pixel: u64, index: u32, spp: u32) -> Self {
        match kind {
            SamplerKind::Independent => {
                PixelSampler::Independent(Rng::for_sample(seed, pixel, index as u64))
            }
            SamplerKind::Center => PixelSampler::Center(Rng::for_sample(seed, pixel, index as u64)),
            SamplerKind::Stratified => {
                PixelSampler::Stratified(stratified::Stratified::new(seed, pixel, index, spp))
            }
            SamplerKind::Sobol => {
                PixelSampler::Sobol(sobol::PaddedSobol::new(seed, pixel, index, spp))
            }
        }
    }

    /// The position within the pixel, in [0, 1)² (the first two dimensions; (½, ½) exactly
    /// for `center`, which consumes nothing for it).
    pub fn pixel_2d(&mut self) -> Vec2 {
        match self {
            PixelSampler::Center(_) => Vec2::splat(0.5),
            s => s.next_2d(),
        }
    }
}

impl Sampler for PixelSampler {
    fn next_f32(&mut self) -> f32 {
        match self {
            PixelSampler::Independent(r) | PixelSampler::Center(r) => r.next_f32(),
            PixelSampler::Stratified(s) => s.next_f32(),
            PixelSampler::Sobol(s) => s.next_f32(),
        }
    }
    fn next_2d(&mut self) -> Vec2 {
        match self {
            PixelSampler::Independent(r) | PixelSampler::Center(r) => r.next_2d(),
            PixelSampler::Stratified(s) => s.next_2d(),
            PixelSampler::Sobol(s) => s.next_2d(),
        }
    }
    fn skip_4d(&mut self) {
        match self {
            PixelSampler::Independent(r) | PixelSampler::Center(r) => r.skip_4d(),
            PixelSampler::Stratified(s) => s.skip_4d(),
            PixelSampler::Sobol(s) => s.skip_4d(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in SamplerKind::ALL {
            assert_eq!(k.name().parse::<SamplerKind>(), Ok(k));
        }
        assert!("halton".parse::<SamplerKind>().is_err());
    }

    #[test]
    fn center_puts_the_sample_at_the_pixel_centre_exactly() {
        for i in 0..4 {
            let mut s = PixelSampler::new(SamplerKind::Center, 9, 17, i, 4);
            assert_eq!(s.pixel_2d(), Vec2::new(0.5, 0.5));
            let u = s.next_f32();
            assert!((0.0..1.0).contains(&u));
        }
    }

    /// χ²: pooled over many pixels, the pixel position, a 1D dimension and a later 2D pair of
    /// every sampler are uniform.
    #[test]
    fn every_sampler_is_uniform_in_every_dimension() {
        let (pixels, spp, bins) = (2000u64, 16u32, 16usize);
        for kind in [
            SamplerKind::Independent,
            SamplerKind::Stratified,
            SamplerKind::Sobol,
        ] {
            let mut h2 = [vec![0.0; bins * bins], vec![0.0; bins * bins]];
            let mut h1 = vec![0.0; bins];
            for p in 0..pixels {
                for i in 0..spp {
                    let mut s = PixelSampler::new(kind, 4, p, i, spp);
                    let a = s.pixel_2d();
                    let u = s.next_f32();
                    s.next_4d();
                    let b = s.next_2d();
                    for (h, q) in h2.iter_mut().zip([a, b]) {
                        let c = (q * bins as f32).as_uvec2();
                        h[c.y as usize * bins + c.x as usize] += 1.0;
                    }
                    h1[(u * bins as f32) as usize] += 1.0;
                }
            }
            let n = (pixels * spp as u64) as f64;
            let level = crate::chi2::sidak(9);
            for h in &h2 {
                let e = vec![n / (bins * bins) as f64; bins * bins];
                let p = crate::chi2::p_value(h, &e);
                assert!(p > level, "{kind:?}: 2D p = {p}");
            }
            let p = crate::chi2::p_value(&h1, &vec![n / bins as f64; bins]);
            assert!(p > level, "{kind:?}: 1D p = {p}");
        }
    }

    /// Skipping four dimensions leaves every sampler where drawing them would have.
    #[test]
    fn skip_4d_lands_where_next_4d_does() {
        for kind in SamplerKind::ALL {
            for (pixel, index) in [(0u64, 0u32), (91, 5), (4000, 15)] {
                let mut a = PixelSampler::new(kind, 7, pixel, index, 16);
                let mut b = a.clone();
                a.pixel_2d();
                b.pixel_2d();
                let drawn = a.next_4d();
                b.skip_4d();
                assert!(drawn.cmpge(Vec4::ZERO).all());
                assert_eq!((a.next_2d(), a.next_f32()), (b.next_2d(), b.next_f32()));
                assert_eq!(a.next_4d(), b.next_4d(), "{kind:?}");
            }
        }
    }

    #[test]
    fn independent_is_the_original_stream() {
        let mut a = PixelSampler::new(SamplerKind::Independent, 3, 5, 7, 16);
        let mut b = Rng::for_sample(3, 5, 7);
        assert_eq!(a.pixel_2d(), b.next_2d());
        assert_eq!(a.next_4d(), b.next_4d());
    }
}
