//! The film: pixel reconstruction filters, sampled rather than splatted, and the per-pixel
//! accumulation of samples and AOVs.
//!
//! Each camera sample's position is drawn from the pixel filter itself (pbrt-v4's
//! `FilterSampler`): the offset from the pixel centre has the filter's density, so the sample
//! belongs to exactly one pixel with weight f/pdf — a constant for weft's filters, which are
//! non-negative — and a pixel is the plain mean of its own samples. Pixels share no samples
//! whatever the filter, so per-pixel variances (Welford's algorithm) are valid with the
//! Gaussian too. Mitsuba splats instead; its expectation is the same, which is why the
//! cross-check scenes still use `box`, where both methods are the same estimator.

use glam::Vec2;
use std::sync::OnceLock;

/// How samples are weighted into pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PixelFilter {
    /// One pixel wide: samples uniform over the pixel.
    #[default]
    Box,
    /// Mitsuba's Gaussian: standard deviation 0.5 pixel, radius 2 pixels.
    Gaussian,
}

/// Segments of the tabulated 1D Gaussian the sampler inverts (piecewise linear: the sampled
/// density matches the filter to about 10⁻⁵ relative, so the weight f/pdf is taken as 1).
const GAUSSIAN_SEGMENTS: usize = 2048;
/// Equal-probability buckets of the guide table that starts each inversion's segment search
/// (a power of two, so `u` · buckets is exact).
const GUIDE_BUCKETS: usize = 4096;

impl PixelFilter {
    /// Support radius in pixels.
    pub fn radius(self) -> f32 {
        match self {
            PixelFilter::Box => 0.5,
            PixelFilter::Gaussian => 2.0,
        }
    }

    /// 1D weight at offset `x` from a pixel centre (the 2D filter is the product per axis).
    #[inline]
    pub fn eval_1d(self, x: f32) -> f32 {
        match self {
            PixelFilter::Box => {
                if x.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            PixelFilter::Gaussian => {
                // Mitsuba 3's windowed Gaussian: stddev 0.5, cut at 4 stddev, minus its value there.
                const ALPHA: f32 = -1.0 / (2.0 * 0.5 * 0.5);
                let bias = (ALPHA * 4.0).exp();
                ((ALPHA * x * x).exp() - bias).max(0.0)
            }
        }
    }

    /// The offset from the pixel centre of a sample drawn from the filter, for `u` in
    /// [0, 1)²: `u − ½` for the box; for the Gaussian each axis inverts the filter's CDF, so
    /// stratification of `u` carries over.
    #[inline]
    pub fn sample(self, u: Vec2) -> Vec2 {
        match self {
            PixelFilter::Box => u - Vec2::splat(0.5),
            PixelFilter::Gaussian => gaussian_table().sample2(u),
        }
    }

    /// The filter's normalised 2D density at offset `d` (what [`PixelFilter::sample`] draws).
    pub fn pdf(self, d: Vec2) -> f64 {
        match self {
            PixelFilter::Box => {
                if d.x.abs() <= 0.5 && d.y.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            PixelFilter::Gaussian => {
                let t = gaussian_table();
                (self.eval_1d(d.x) as f64 / t.total) * (self.eval_1d(d.y) as f64 / t.total)
            }
        }
    }
}

/// A piecewise-linear tabulation of a 1D filter on [−r, r], for inversion.
struct Table1d {
    r: f64,
    values: Vec<f64>,
    cdf: Vec<f64>,
    total: f64,
    /// For bucket j of u, the first CDF entry above j/buckets of the total: where the
    /// search for any u in the bucket may start (a guide table, Chen & Asau 1974).
    guide: Vec<u32>,
}

fn gaussian_table() -> &'static Table1d {
    static T: OnceLock<Table1d> = OnceLock::new();
    T.get_or_init(|| {
        let f = PixelFilter::Gaussian;
        let r = f.radius() as f64;
        let n = GAUSSIAN_SEGMENTS;
        let h = 2.0 * r / n as f64;
        let values: Vec<f64> = (0..=n)
            .map(|i| f.eval_1d((-r + h * i as f64) as f32) as f64)
            .collect();
        let mut cdf = vec![0.0; n + 1];
        for i in 0..n {
            cdf[i + 1] = cdf[i] + 0.5 * (values[i] + values[i + 1]) * h;
        }
        let total = cdf[n];
        let guide = (0..GUIDE_BUCKETS)
            .map(|j| {
                let lo = (j as f32 / GUIDE_BUCKETS as f32) as f64 * total;
                cdf.partition_point(|&c| c <= lo) as u32
            })
            .collect();
        Table1d {
            r,
            values,
            cdf,
            total,
            guide,
        }
    })
}

impl Table1d {
    /// The x with CDF(x) = u under the piecewise-linear density (exact inversion per segment).
    fn sample(&self, u: f32) -> f32 {
        let n = self.values.len() - 1;
        let h = 2.0 * self.r / n as f64;
        let target = u as f64 * self.total;
        let i = self.first_above(u, target).clamp(1, n) - 1;
        let (f0, f1) = (self.values[i], self.values[i + 1]);
        // Area from the segment's start: f0·s·h + (f1 − f0)·s²·h/2 = rest, for s in [0, 1].
        let rest = (target - self.cdf[i]) / h;
        let (a, b) = ((f1 - f0) * 0.5, f0);
        let s = if a.abs() < 1e-12 {
            if b > 0.0 {
                rest / b
            } else {
                0.5
            }
        } else {
            // Both terms are 0 only at a rising segment's start from a zero value (u = 0 on
            // the windowed Gaussian's first segment), where the root is s = 0, not 0 / 0.
            let den = b + (b * b + 4.0 * a * rest).max(0.0).sqrt();
            if den > 0.0 {
                2.0 * rest / den
            } else {
                0.0
            }
        };
        (-self.r + h * (i as f64 + s.clamp(0.0, 1.0))) as f32
    }

    /// [`Table1d::sample`] of both axes of `u`, bit for bit: the same arithmetic in two
    /// f64 lanes, so that the two axes' square roots and divisions overlap instead of the
    /// second waiting on the first (the two calls had been 7% of `scenes/default.toml`).
    fn sample2(&self, u: Vec2) -> Vec2 {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let n = self.values.len() - 1;
            let h = 2.0 * self.r / n as f64;
            let (tx, ty) = (u.x as f64 * self.total, u.y as f64 * self.total);
            let ix = self.first_above(u.x, tx).clamp(1, n) - 1;
            let iy = self.first_above(u.y, ty).clamp(1, n) - 1;
            // SAFETY: SSE2 is part of the x86-64 baseline; every operation is the lane-wise
            // IEEE one `sample` does in scalar, and the selects pick, lane by lane, the
            // branch `sample` takes (the others' divisions by zero are discarded).
            unsafe {
                let pair = |x: f64, y: f64| _mm_set_pd(y, x);
                let (f0, f1) = (
                    pair(self.values[ix], self.values[iy]),
                    pair(self.values[ix + 1], self.values[iy + 1]),
                );
                let rest = _mm_div_pd(
                    _mm_sub_pd(pair(tx, ty), pair(self.cdf[ix], self.cdf[iy])),
                    _mm_set1_pd(h),
                );
                let (a, b) = (_mm_mul_pd(_mm_sub_pd(f1, f0), _mm_set1_pd(0.5)), f0);
                let zero = _mm_setzero_pd();
                // `max` with 0 second: a NaN discriminant gives 0, as `f64::max` does.
                let disc = _mm_add_pd(
                    _mm_mul_pd(b, b),
                    _mm_mul_pd(_mm_mul_pd(_mm_set1_pd(4.0), a), rest),
                );
                let den = _mm_add_pd(b, _mm_sqrt_pd(_mm_max_pd(disc, zero)));
                let curved = _mm_and_pd(
                    _mm_cmpgt_pd(den, zero),
                    _mm_div_pd(_mm_mul_pd(_mm_set1_pd(2.0), rest), den),
                );
                let flat = select_pd(_mm_cmpgt_pd(b, zero), _mm_div_pd(rest, b), _mm_set1_pd(0.5));
                let abs_a = _mm_andnot_pd(_mm_set1_pd(-0.0), a);
                let s = select_pd(_mm_cmplt_pd(abs_a, _mm_set1_pd(1e-12)), flat, curved);
                // `clamp(0, 1)`, NaN kept.
                let s = select_pd(_mm_cmplt_pd(s, zero), zero, s);
                let s = select_pd(_mm_cmpgt_pd(s, _mm_set1_pd(1.0)), _mm_set1_pd(1.0), s);
                let x = _mm_add_pd(
                    _mm_set1_pd(-self.r),
                    _mm_mul_pd(_mm_set1_pd(h), _mm_add_pd(pair(ix as f64, iy as f64), s)),
                );
                let v: [f32; 4] = std::mem::transmute(_mm_cvtpd_ps(x));
                return Vec2::new(v[0], v[1]);
            }
        }
        #[allow(unreachable_code)]
        Vec2::new(self.sample(u.x), self.sample(u.y))
    }

    /// The first CDF entry above `target` (= `u` · total), found by a short scan from `u`'s
    /// guide bucket: the same index as a binary search over the whole table, because the
    /// bucket's lower bound, rounded the same way, is never above `target`.
    #[inline]
    fn first_above(&self, u: f32, target: f64) -> usize {
        let j = ((u * GUIDE_BUCKETS as f32) as usize).min(GUIDE_BUCKETS - 1);
        let mut p = self.guide[j] as usize;
        while p < self.cdf.len() && self.cdf[p] <= target {
            p += 1;
        }
        p
    }
}

/// Lane by lane, `a` where `mask` is set, else `b`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn select_pd(
    mask: std::arch::x86_64::__m128d,
    a: std::arch::x86_64::__m128d,
    b: std::arch::x86_64::__m128d,
) -> std::arch::x86_64::__m128d {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of the x86-64 baseline.
    unsafe { _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b)) }
}

/// Which extra layers (AOVs) the film records besides RGB.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Aovs {
    /// First-hit albedo (3 channels).
    pub albedo: bool,
    /// First-hit shading normal (3 channels).
    pub normal: bool,
    /// First-hit distance (1 channel).
    pub depth: bool,
    /// Per-pixel variance of the RGB mean, s²/n from the pixel's samples (3 channels): unbiased
    /// with the `independent` sampler, an over-estimate with `stratified` and `sobol`.
    pub variance: bool,
    /// Per-pixel variance of the CIE XYZ mean (3 channels, after `variance`): Mitsuba 3's
    /// `moment` integrator records moments in XYZ, and an RGB variance cannot be converted
    /// without the channels' covariances.
    pub variance_xyz: bool,
}

impl Aovs {
    /// Parses a comma-separated list such as `albedo,normal,depth`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut a = Aovs::default();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            match name {
                "albedo" => a.albedo = true,
                "normal" => a.normal = true,
                "depth" => a.depth = true,
                "variance" => a.variance = true,
                "variance_xyz" => a.variance_xyz = true,
                other => {
                    return Err(format!(
                        "unknown AOV `{other}`, expected albedo, normal, depth, variance or variance_xyz"
                    ))
                }
            }
        }
        Ok(a)
    }

    /// Channels per pixel: RGB plus the AOVs.
    pub fn channels(self) -> usize {
        self.mean_channels() + 3 * self.variance as usize + 3 * self.variance_xyz as usize
    }

    /// Channels that are per-pixel means (RGB, albedo, normal, depth), before the variances.
    pub fn mean_channels(self) -> usize {
        3 + 3 * self.albedo as usize + 3 * self.normal as usize + self.depth as usize
    }
}

/// Most channels a pixel can have (RGB and every AOV).
pub const MAX_CHANNELS: usize = 16;

/// One pixel's running statistics (Welford 1962): the mean of every mean channel and the
/// summed squared deviations of RGB and XYZ radiance, in f64 so that a million samples keep
/// their digits.
#[derive(Clone, Copy, Debug)]
pub struct PixelStats {
    n: u64,
    mean: [f64; MAX_CHANNELS],
    mean_xyz: [f64; 3],
    m2: [f64; 6],
}

impl Default for PixelStats {
    fn default() -> Self {
        PixelStats {
            n: 0,
            mean: [0.0; MAX_CHANNELS],
            mean_xyz: [0.0; 3],
            m2: [0.0; 6],
        }
    }
}

impl PixelStats {
    /// Adds one sample: `values` holds the mean channels, RGB first.
    #[inline]
    pub fn add(&mut self, values: &[f32], aovs: Aovs) {
        self.n += 1;
        let inv = 1.0 / self.n as f64;
        for (c, (m, &v)) in self.mean.iter_mut().zip(values).enumerate() {
            let d = v as f64 - *m;
            *m += d * inv;
            if c < 3 {
                self.m2[c] += d * (v as f64 - *m);
            }
        }
        if aovs.variance_xyz {
            let rgb = [values[0] as f64, values[1] as f64, values[2] as f64];
            let xyz = crate::color::SRGB_TO_XYZ
                .map(|row| row[0] * rgb[0] + row[1] * rgb[1] + row[2] * rgb[2]);
            for (c, v) in xyz.into_iter().enumerate() {
                let d = v - self.mean_xyz[c];
                self.mean_xyz[c] += d * inv;
                self.m2[3 + c] += d * (v - self.mean_xyz[c]);
            }
        }
    }

    /// The pixel's channels in output order: the means, then the variances of the mean
    /// (s²/n; zero with fewer than two samples).
    pub fn resolve(&self, aovs: Aovs, out: &mut [f64]) {
        let k = aovs.mean_channels();
        out[..k].copy_from_slice(&self.mean[..k]);
        let n = self.n as f64;
        let var = |m2: f64| {
            if self.n > 1 {
                (m2 / (n - 1.0) / n).max(0.0)
            } else {
                0.0
            }
        };
        let mut i = k;
        if aovs.variance {
            for c in 0..3 {
                out[i + c] = var(self.m2[c]);
            }
            i += 3;
        }
        if aovs.variance_xyz {
            for c in 0..3 {
                out[i + c] = var(self.m2[3 + c]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_matches_mitsuba_window() {
        let f = PixelFilter::Gaussian;
        assert!((f.eval_1d(0.0) - (1.0 - (-8.0f32).exp())).abs() < 1e-6);
        assert_eq!(f.eval_1d(2.0), 0.0);
        assert!(f.eval_1d(1.0) > 0.0);
    }

    #[test]
    fn gaussian_sampling_is_finite_at_the_ends_of_the_unit_interval() {
        // u = 0 once gave 0 / 0: a NaN camera ray, dropped as a black sample.
        let t = gaussian_table();
        assert_eq!(t.sample(0.0), -2.0);
        let last = t.sample(1.0 - f32::EPSILON / 2.0);
        assert!(last > 1.99 && last <= 2.0, "{last}");
        assert!((t.sample(0.5)).abs() < 1e-3);
    }

    #[test]
    fn both_axes_at_once_are_each_axis_alone() {
        let t = gaussian_table();
        let mut r = crate::sampling::Rng::new(3, 4);
        let mut us: Vec<f32> = (0..200_000).map(|_| r.next_f32()).collect();
        us.extend([0.0, 0.5, 1.0 - f32::EPSILON / 2.0, 1e-9, 0.25]);
        for w in us.windows(2) {
            let got = t.sample2(Vec2::new(w[0], w[1]));
            let want = Vec2::new(t.sample(w[0]), t.sample(w[1]));
            assert_eq!(
                got.to_array().map(f32::to_bits),
                want.to_array().map(f32::to_bits)
            );
        }
    }

    #[test]
    fn box_samples_the_pixel_uniformly() {
        assert_eq!(
            PixelFilter::Box.sample(Vec2::new(0.25, 0.75)),
            Vec2::new(-0.25, 0.25)
        );
    }

    #[test]
    fn gaussian_sampling_has_the_filters_density() {
        let f = PixelFilter::Gaussian;
        let o = crate::chi2::test_plane(
            [-2.0, 2.0, -2.0, 2.0],
            24,
            400_000,
            7,
            |u| f.sample(u),
            |d| f.pdf(d),
        );
        assert!((o.pdf_integral - 1.0).abs() < 1e-3, "{}", o.pdf_integral);
        assert!(o.p_value > crate::chi2::sidak(1), "p = {}", o.p_value);
        // The inversion is monotone and symmetric.
        assert!(f.sample(Vec2::splat(0.5)).length() < 1e-3);
        assert!((f.sample(Vec2::splat(0.1)).x + f.sample(Vec2::splat(0.9)).x).abs() < 1e-3);
    }

    /// The guide table's scan finds the segment a binary search over the whole table finds,
    /// for every u on a fine grid, the ends and the bucket edges.
    #[test]
    fn guided_search_is_the_full_binary_search() {
        let t = gaussian_table();
        let edges = (0..GUIDE_BUCKETS as u32).flat_map(|j| {
            let u = j as f32 / GUIDE_BUCKETS as f32;
            [
                u,
                f32::from_bits(u.to_bits().saturating_sub(1)),
                f32::from_bits(u.to_bits() + 1),
            ]
        });
        let grid = (0..1 << 20).map(|k| k as f32 / (1 << 20) as f32);
        for u in grid.chain(edges).chain([0.0, 1.0 - f32::EPSILON / 2.0]) {
            let target = u as f64 * t.total;
            let want = t.cdf.partition_point(|&c| c <= target);
            assert_eq!(t.first_above(u, target), want, "u = {u}");
        }
    }

    #[test]
    fn welford_gives_the_mean_and_the_variance_of_the_mean() {
        let a = Aovs {
            variance: true,
            variance_xyz: true,
            ..Default::default()
        };
        let mut p = PixelStats::default();
        let xs = [1.0f32, 2.0, 4.0, 7.0];
        for x in xs {
            p.add(&[x, 2.0 * x, 0.5], a);
        }
        let mut out = [0.0; 9];
        p.resolve(a, &mut out);
        // mean 3.5; s² = (6.25 + 2.25 + 0.25 + 12.25) / 3 = 7; s²/n = 1.75.
        assert!((out[0] - 3.5).abs() < 1e-12 && (out[1] - 7.0).abs() < 1e-12);
        assert!((out[3] - 1.75).abs() < 1e-12, "{}", out[3]);
        assert!((out[4] - 7.0).abs() < 1e-12 && out[5].abs() < 1e-12);
        assert!(out[6] > 0.0);
    }
}
