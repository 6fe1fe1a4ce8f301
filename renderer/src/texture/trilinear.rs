//! Trilinear mipmapping (Williams 1983): one isotropic level from the footprint's longer
//! screen-space derivative, bilinear on the two nearest levels, blended.
//!
//! The level is log2 of the derivative's length in texels (one pixel step), not of twice it:
//! the factor of two pbrt-v3 once had (fixed in its PR #275) blurs a minified checker by 2×.
//!
//! Batched lookups take eight footprints at a time: their major axes four to a set of SIMD
//! lanes, then every lookup's texel addresses, prefetched together, then the loads and blends.
//! The eight latency chains (square roots, `log2f`, cache misses) overlap instead of running
//! one after another.

use super::ellipse::Ellipse;
use super::pyramid::{level_of, TrilinearTaps};
use super::round::exp2;
use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::Vec4;

/// Lookups per step of a batch: their texels are all prefetched before any is loaded.
const CHUNK: usize = 8;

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

    fn lookup_batch(
        &self,
        tex: &ImageTexture,
        fps: &[UvFootprint],
        u: &[Vec4],
        out: &mut [Vec4],
        stats: &mut FilterStats,
    ) {
        assert!(fps.len() == u.len() && fps.len() == out.len());
        let Some(mip) = &tex.mip else {
            return super::bilinear::Bilinear.lookup_batch(tex, fps, u, out, stats);
        };
        let (w, h) = (tex.image.width, tex.image.height);
        let bias = Vec4::splat(exp2(tex.lod_bias));
        let n_levels = mip.levels.len();
        let mut fps8 = fps.chunks_exact(CHUNK);
        let mut out8 = out.chunks_exact_mut(CHUNK);
        for (f, o) in (&mut fps8).zip(&mut out8) {
            let lens: [Vec4; CHUNK / 4] = std::array::from_fn(|c| {
                let f = &f[4 * c..];
                Ellipse::major_len_of4([&f[0], &f[1], &f[2], &f[3]], w, h) * bias
            });
            let taps: [TrilinearTaps; CHUNK] = std::array::from_fn(|k| {
                mip.trilinear_taps(level_of(lens[k / 4][k % 4], n_levels), f[k].uv, tex.wrap)
            });
            for t in &taps {
                mip.prefetch_taps(t);
            }
            for (t, o) in taps.iter().zip(o) {
                let (v, n) = mip.trilinear_gather(t);
                stats.record(n, 1, false);
                *o = v;
            }
        }
        for (fp, o) in fps8.remainder().iter().zip(out8.into_remainder()) {
            *o = self.lookup(tex, fp, Vec4::ZERO, stats);
        }
    }
}
