//! Structural similarity (Wang et al. 2004) on the luminance of tonemapped images, with the
//! paper's 11 × 11 Gaussian window (σ = 1.5), K1 = 0.01, K2 = 0.03, dynamic range 1.
//! Hand-written: a few dozen lines, and no well-kept crate computes it on float buffers.

use super::{luminance, tonemap};

fn luma(img: &[f32]) -> Vec<f32> {
    img.chunks_exact(3)
        .map(|p| luminance(tonemap(p[0]), tonemap(p[1]), tonemap(p[2])))
        .collect()
}

/// Separable Gaussian blur with edge clamping.
fn blur(src: &[f32], w: usize, h: usize, k: &[f32]) -> Vec<f32> {
    let r = (k.len() / 2) as i64;
    let mut tmp = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for (i, kw) in k.iter().enumerate() {
                let xx = (x as i64 + i as i64 - r).clamp(0, w as i64 - 1) as usize;
                acc += kw * src[y * w + xx];
            }
            tmp[y * w + x] = acc;
        }
    }
    let mut out = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for (i, kw) in k.iter().enumerate() {
                let yy = (y as i64 + i as i64 - r).clamp(0, h as i64 - 1) as usize;
                acc += kw * tmp[yy * w + x];
            }
            out[y * w + x] = acc;
        }
    }
    out
}

/// Mean SSIM of two RGB images of `w` × `h` pixels (1 for identical images).
pub fn ssim(a: &[f32], b: &[f32], w: usize, h: usize) -> f64 {
    assert_eq!(a.len(), b.len(), "images differ in size");
    let k: Vec<f32> = {
        let raw: Vec<f32> = (-5..=5)
            .map(|i: i32| (-(i * i) as f32 / (2.0 * 1.5 * 1.5)).exp())
            .collect();
        let s: f32 = raw.iter().sum();
        raw.iter().map(|v| v / s).collect()
    };
    let (x, y) = (luma(a), luma(b));
    let xx: Vec<f32> = x.iter().map(|v| v * v).collect();
    let yy: Vec<f32> = y.iter().map(|v| v * v).collect();
    let xy: Vec<f32> = x.iter().zip(&y).map(|(p, q)| p * q).collect();
    let (mx, my) = (blur(&x, w, h, &k), blur(&y, w, h, &k));
    let (sxx, syy, sxy) = (
        blur(&xx, w, h, &k),
        blur(&yy, w, h, &k),
        blur(&xy, w, h, &k),
    );
    let (c1, c2) = (0.01f32 * 0.01, 0.03f32 * 0.03);
    let mut total = 0.0f64;
    for i in 0..w * h {
        let (vx, vy, cxy) = (
            sxx[i] - mx[i] * mx[i],
            syy[i] - my[i] * my[i],
            sxy[i] - mx[i] * my[i],
        );
        let s = ((2.0 * mx[i] * my[i] + c1) * (2.0 * cxy + c2))
            / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
        total += s as f64;
    }
    total / (w * h).max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_score_one_and_noise_scores_less() {
        let (w, h) = (16, 16);
        let a: Vec<f32> = (0..w * h * 3).map(|i| ((i / 3) % 7) as f32 / 7.0).collect();
        assert!((ssim(&a, &a, w, h) - 1.0).abs() < 1e-6);
        let b: Vec<f32> = a
            .iter()
            .enumerate()
            .map(|(i, v)| v + if (i / 3) % 2 == 0 { 0.2 } else { -0.2 })
            .collect();
        assert!(ssim(&a, &b, w, h) < 0.8);
    }

    #[test]
    fn constant_images_give_the_luminance_term_exactly() {
        // No variance anywhere: SSIM is (2 μx μy + C1) / (μx² + μy² + C1) of the tonemapped
        // luminances, which the formula must reproduce to rounding.
        let (w, h) = (12, 12);
        let (a, b) = (vec![0.2f32; w * h * 3], vec![0.6f32; w * h * 3]);
        let (mx, my) = (
            luminance(tonemap(0.2), tonemap(0.2), tonemap(0.2)) as f64,
            luminance(tonemap(0.6), tonemap(0.6), tonemap(0.6)) as f64,
        );
        let c1 = 1e-4;
        let want = (2.0 * mx * my + c1) / (mx * mx + my * my + c1);
        // f32 window sums leave variances of ~1e-7, not 0: within 5e-4.
        assert!(
            (ssim(&a, &b, w, h) - want).abs() < 5e-4,
            "{} vs {want}",
            ssim(&a, &b, w, h)
        );
    }

    #[test]
    fn structure_loss_costs_more_than_a_shift_of_equal_error() {
        // Two distortions with the same RMSE: a uniform brightening, and noise that destroys
        // the structure. SSIM must rank them far apart; RMSE cannot tell them apart.
        let (w, h) = (32, 32);
        let a: Vec<f32> = (0..w * h)
            .flat_map(|i| {
                let v = 0.3 + 0.2 * (((i % w) / 4 + (i / w) / 4) % 2) as f32;
                [v; 3]
            })
            .collect();
        let d = 0.08f32;
        let shifted: Vec<f32> = a.iter().map(|v| v + d).collect();
        let noisy: Vec<f32> = a
            .chunks_exact(3)
            .enumerate()
            .flat_map(|(i, p)| {
                let s = if (i * 7919 + i / w * 31) % 2 == 0 {
                    d
                } else {
                    -d
                };
                [p[0] + s; 3]
            })
            .collect();
        let r = |x: &[f32]| super::super::rmse(&a, x);
        assert!((r(&shifted) - r(&noisy)).abs() < 1e-6);
        let (s_shift, s_noise) = (ssim(&a, &shifted, w, h), ssim(&a, &noisy, w, h));
        assert!(
            s_shift > 0.95 && s_noise < 0.75,
            "shift {s_shift}, noise {s_noise}"
        );
    }
}
