//! FLIP (Andersson et al. 2020) through the `nv-flip` crate, which compares 8-bit sRGB
//! images: both are tonemapped first (clamped to [0, 1], sRGB-encoded, quantised).

use super::tonemap;

/// FLIP's mean and 95th percentile, and the per-pixel error map (0–1).
#[derive(Clone, Debug)]
pub struct FlipScore {
    /// Mean error.
    pub mean: f64,
    /// 95th percentile of the per-pixel error.
    pub p95: f64,
    /// Per-pixel error, row-major.
    pub map: Vec<f32>,
}

fn to_rgb8(img: &[f32]) -> Vec<u8> {
    img.iter()
        .map(|&v| (tonemap(v) * 255.0 + 0.5) as u8)
        .collect()
}

/// FLIP of `test` against `reference` (RGB, `w` × `h`), at the default 67 pixels per degree.
pub fn flip(reference: &[f32], test: &[f32], w: usize, h: usize) -> FlipScore {
    let r = nv_flip::FlipImageRgb8::with_data(w as u32, h as u32, &to_rgb8(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w as u32, h as u32, &to_rgb8(test));
    let err = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&err);
    FlipScore {
        mean: pool.mean() as f64,
        p95: pool.get_percentile(0.95, false) as f64,
        map: err.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flip_is_zero_for_identical_and_positive_for_different_images() {
        let (w, h) = (8, 8);
        let a = vec![0.3f32; w * h * 3];
        assert!(flip(&a, &a, w, h).mean < 1e-6);
        let b = vec![0.8f32; w * h * 3];
        let s = flip(&a, &b, w, h);
        assert!(s.mean > 0.1 && s.p95 >= s.mean * 0.99, "{s:?}");
    }

    #[test]
    fn flip_sees_what_a_viewer_sees_not_the_squared_error() {
        // Equal RMSE: a uniform shift, and a one-pixel checker of ± the same amount, which the
        // eye (FLIP's contrast sensitivity filter at 67 pixels per degree) mostly blurs away.
        let (w, h) = (32, 32);
        let a = vec![0.4f32; w * h * 3];
        let d = 0.1f32;
        let shift: Vec<f32> = a.iter().map(|v| v + d).collect();
        let checker: Vec<f32> = (0..w * h)
            .flat_map(|i| [0.4 + if (i % w + i / w) % 2 == 0 { d } else { -d }; 3])
            .collect();
        let (fs, fc) = (flip(&a, &shift, w, h).mean, flip(&a, &checker, w, h).mean);
        assert!(fc < 0.5 * fs, "checker {fc} vs shift {fs}");
    }
}
