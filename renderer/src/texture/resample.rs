//! Separable Lanczos-3 resampling along one axis, aware of the texture's wrap mode.
//!
//! Hand-written rather than `image::imageops::resize`: that clamps at the borders, which is
//! wrong for repeating and mirrored textures, and it does not expose the exact footprint
//! alignment a pyramid needs (output texel j covers input [j·n/m, (j+1)·n/m)). Non-power-of-two
//! sizes are reduced by their exact ratio, never by first resampling level 0.

use super::{Image, WrapMode};
use glam::Vec4;
use rayon::prelude::*;
use std::f32::consts::PI;

/// Lanczos kernel with 3 lobes: sinc(x) · sinc(x / 3) on |x| < 3.
#[inline]
pub fn lanczos3(x: f32) -> f32 {
    let x = x.abs();
    if x < 1e-6 {
        return 1.0;
    }
    if x >= 3.0 {
        return 0.0;
    }
    let px = PI * x;
    3.0 * px.sin() * (px / 3.0).sin() / (px * px)
}

/// For each output index, the (first input index, weights) of the kernel, normalised.
fn taps(n: usize, m: usize) -> Vec<(i64, Vec<f32>)> {
    let scale = n as f32 / m as f32; // ≥ 1 when reducing
    let support = 3.0 * scale.max(1.0);
    (0..m)
        .map(|j| {
            let c = (j as f32 + 0.5) * scale;
            let lo = (c - support).floor() as i64;
            let hi = (c + support).ceil() as i64;
            let mut w: Vec<f32> = (lo..hi)
                .map(|i| lanczos3((i as f32 + 0.5 - c) / scale.max(1.0)))
                .collect();
            let sum: f32 = w.iter().sum();
            for x in &mut w {
                *x /= sum;
            }
            (lo, w)
        })
        .collect()
}

/// Resamples `img` to `new_w` columns (rows unchanged), wrapping with `wrap`.
pub fn resample_x(img: &Image, new_w: usize, wrap: WrapMode) -> Image {
    let t = taps(img.width, new_w);
    let mut texels = vec![Vec4::ZERO; new_w * img.height];
    texels
        .par_chunks_mut(new_w)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, out) in row.iter_mut().enumerate() {
                let (lo, w) = &t[x];
                let mut acc = Vec4::ZERO;
                for (k, wk) in w.iter().enumerate() {
                    acc += img.texel(wrap.apply(lo + k as i64, img.width), y) * *wk;
                }
                *out = acc;
            }
        });
    Image {
        width: new_w,
        height: img.height,
        channels: img.channels,
        texels,
    }
}

/// Resamples `img` to `new_h` rows (columns unchanged), wrapping with `wrap`.
pub fn resample_y(img: &Image, new_h: usize, wrap: WrapMode) -> Image {
    let t = taps(img.height, new_h);
    let w = img.width;
    let mut texels = vec![Vec4::ZERO; w * new_h];
    texels.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let (lo, wt) = &t[y];
        for (k, wk) in wt.iter().enumerate() {
            let src = wrap.apply(lo + k as i64, img.height);
            for (x, out) in row.iter_mut().enumerate() {
                *out += img.texel(x, src) * *wk;
            }
        }
    });
    Image {
        width: w,
        height: new_h,
        channels: img.channels,
        texels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_preserves_the_mean_and_constants() {
        let mut img = Image::filled(7, 3, Vec4::ONE);
        for (i, t) in img.texels.iter_mut().enumerate() {
            *t = Vec4::splat((i % 7) as f32);
        }
        let half = resample_x(&img, 4, WrapMode::Repeat);
        let mean_in: f32 = img.texels.iter().map(|t| t.x).sum::<f32>() / 21.0;
        let mean_out: f32 = half.texels.iter().map(|t| t.x).sum::<f32>() / 12.0;
        assert!((mean_in - mean_out).abs() < 0.05, "{mean_in} {mean_out}");
        let c = resample_y(&Image::filled(5, 9, Vec4::splat(0.3)), 5, WrapMode::Clamp);
        assert!(c.texels.iter().all(|t| (t.x - 0.3).abs() < 1e-5));
    }
}
