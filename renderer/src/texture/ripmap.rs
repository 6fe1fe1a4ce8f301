//! Ripmap filtering: independent u and v levels from the footprint's extents along u and v,
//! interpolating bilinearly among the four nearest ripmap levels (16 texels). Exact for
//! axis-aligned anisotropy; diagonal footprints fall back towards isotropic blur.

use super::pyramid::level_of;
use super::round::{dim_f32, exp2};
use super::{FilterStats, ImageTexture, TextureFilter, UvFootprint};
use glam::Vec4;

/// Ripmap filter.
pub struct Ripmap;

impl TextureFilter for Ripmap {
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        let Some(rip) = &tex.rip else {
            return super::bilinear::Bilinear.lookup(tex, fp, u, stats);
        };
        let (w, h) = (dim_f32(tex.image.width), dim_f32(tex.image.height));
        let bias = exp2(tex.lod_bias);
        let su = fp.duv_dx.x.abs().max(fp.duv_dy.x.abs()) * w * bias;
        let sv = fp.duv_dx.y.abs().max(fp.duv_dy.y.abs()) * h * bias;
        let (lu, lv) = (level_of(su, rip.nu), level_of(sv, rip.nv));
        let (iu, iv) = (
            super::round::floor(lu) as usize,
            super::round::floor(lv) as usize,
        );
        let (fu, fv) = (lu - iu as f32, lv - iv as f32);
        let mut acc = Vec4::ZERO;
        let mut texels = 0;
        for (dj, wv) in [(0, 1.0 - fv), (1, fv)] {
            for (di, wu) in [(0, 1.0 - fu), (1, fu)] {
                let wgt = wu * wv;
                if wgt <= 0.0 {
                    continue;
                }
                let img = rip.level(iu + di, iv + dj);
                let (x, y) = img.uv_to_texel(fp.uv);
                acc += super::bilinear::bilinear_at(img, tex.wrap, x, y) * wgt;
                texels += 4;
            }
        }
        stats.record(texels, texels / 4, false);
        acc
    }
}
