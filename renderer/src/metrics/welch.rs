//! The per-pixel two-sided Welch t-test on two estimates of the same image, Šidák-corrected
//! over all pixel channels: the statistical comparison Mitsuba 3 runs on its own renders.
//! A comparison passes when at least [`PASS_FRACTION`] of the pixels pass in every channel.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Family-wise significance level of the whole image.
pub const ALPHA: f64 = 0.01;
/// Fraction of pixels that must pass (Mitsuba's render-test rule).
pub const PASS_FRACTION: f64 = 0.9975;

/// Relative precision assumed of any mean, added to the variances (as a standard deviation
/// of `NUMERIC_REL` × |mean|): two float32 renderers agree to about 1e-5 relative on the same
/// noiseless value, so smaller differences are numerics, not bias.
pub const NUMERIC_REL: f64 = 1e-4;

/// The outcome of a Welch comparison.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct WelchResult {
    /// Fraction of pixels whose every channel passed.
    pub pass_rate: f64,
    /// Per-test significance after Šidák correction.
    pub alpha_per_test: f64,
    /// Whether the image passes overall.
    pub passed: bool,
    /// Mean relative error of the means, |a − b| / max(|b|, 1e-3), over channels.
    pub mean_rel_error: f64,
    /// The image-mean z score: Σ(a − b) / √Σ(va + vb) over the pixels, per channel, the
    /// largest in magnitude. The per-pixel rule
    /// has little power against a small global bias on noisy pixels; this has much more (but
    /// with few samples per pixel their own variances underestimate heavy-tailed noise; see
    /// [`same_renderer_mean_z`]).
    pub mean_z: f64,
}

/// |z| of [`same_renderer_mean_z`] above which `weft regress` also fails a scene: two-sided
/// p < 1e-4 over the three channels (Šidák: 3.3e-5 each).
pub const MEAN_Z_LIMIT: f64 = 4.15;

/// Of per-channel z scores Σd_c / √Σv_c, the one largest in magnitude (signed). Channels are
/// scored apart because a pixel's R, G and B errors are correlated (perfectly, on a grey
/// surface), while pixels are independent.
fn worst_channel_z(d: [f64; 3], v: [f64; 3]) -> f64 {
    (0..3)
        .map(|c| if v[c] > 0.0 { d[c] / v[c].sqrt() } else { 0.0 })
        .fold(0.0, |a: f64, z| if z.abs() > a.abs() { z } else { a })
}

/// The image-mean z score of a new render `a` (`na` spp) against a reference `b` (`nb` spp,
/// variances of its means `vb`) of the same renderer: both images then share one per-sample
/// variance, best estimated from the reference's many samples (σ² = vb · nb), so
/// var(a) = vb · nb / na. A 64-spp render's own variance underestimates heavy-tailed noise and
/// skews the z score; the reference's does not.
pub fn same_renderer_mean_z(a: &[f32], na: f64, b: &[f32], vb: &[f32], nb: f64) -> f64 {
    let (mut d, mut v) = ([0.0f64; 3], [0.0f64; 3]);
    for (i, ((&x, &y), &w)) in a.iter().zip(b).zip(vb).enumerate() {
        d[i % 3] += x as f64 - y as f64;
        v[i % 3] += w.max(0.0) as f64 * (1.0 + nb / na)
            + (NUMERIC_REL * (x as f64).abs().max((y as f64).abs())).powi(2);
    }
    worst_channel_z(d, v)
}

/// Welch test of means `a`, `b` (RGB per pixel) with variances of those means `va`, `vb`,
/// estimated from `na`, `nb` samples per pixel.
pub fn welch(a: &[f32], va: &[f32], na: f64, b: &[f32], vb: &[f32], nb: f64) -> WelchResult {
    welch_map(a, va, na, b, vb, nb).0
}

/// [`welch`], also returning which pixels failed (row-major, one flag per pixel), for maps.
pub fn welch_map(
    a: &[f32],
    va: &[f32],
    na: f64,
    b: &[f32],
    vb: &[f32],
    nb: f64,
) -> (WelchResult, Vec<bool>) {
    assert!(
        a.len() == b.len() && a.len() == va.len() && b.len() == vb.len(),
        "images differ in size"
    );
    let tests = a.len().max(1) as f64;
    let alpha_per_test = 1.0 - (1.0 - ALPHA).powf(1.0 / tests);
    let pixels = a.len() / 3;
    let mut passed_pixels = 0usize;
    let mut rel = 0.0f64;
    let mut failed = vec![false; pixels];
    let (mut diff_sum, mut var_sum) = ([0.0f64; 3], [0.0f64; 3]);
    for (p, fail) in failed.iter_mut().enumerate() {
        let mut ok = true;
        for c in 0..3 {
            let i = p * 3 + c;
            let (ma, mb) = (a[i] as f64, b[i] as f64);
            let (sa, sb) = (va[i].max(0.0) as f64, vb[i].max(0.0) as f64);
            rel += (ma - mb).abs() / mb.abs().max(1e-3);
            // Each mean also carries float32 rounding, which no sample variance shows: a
            // directly seen constant emitter has zero variance in both renderers, yet
            // Mitsuba's and weft's values differ in the fifth digit.
            let s = sa + sb + (NUMERIC_REL * ma.abs().max(mb.abs())).powi(2);
            diff_sum[c] += ma - mb;
            var_sum[c] += s;
            if s <= 0.0 {
                continue; // both exactly zero
            }
            let t = (ma - mb) / s.sqrt();
            let dof_den = sa * sa / (na - 1.0).max(1.0) + sb * sb / (nb - 1.0).max(1.0);
            let dof = if dof_den > 0.0 {
                (s * s / dof_den).max(1.0)
            } else {
                1e6
            };
            let p_value = match StudentsT::new(0.0, 1.0, dof) {
                Ok(dist) => 2.0 * (1.0 - dist.cdf(t.abs())),
                Err(_) => 0.0,
            };
            ok &= p_value > alpha_per_test;
        }
        passed_pixels += ok as usize;
        *fail = !ok;
    }
    let pass_rate = passed_pixels as f64 / pixels.max(1) as f64;
    let result = WelchResult {
        pass_rate,
        alpha_per_test,
        passed: pass_rate >= PASS_FRACTION,
        mean_rel_error: rel / a.len().max(1) as f64,
        mean_z: worst_channel_z(diff_sum, var_sum),
    };
    (result, failed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// Two independent 256-sample estimates of the same values pass; a 30% bias fails (at
    /// this noise, t ≈ 6 against a Šidák threshold near 4.8).
    #[test]
    fn null_passes_and_bias_fails() {
        let n = 256usize;
        let pixels = 2000;
        let mut rng = Rng::new(11, 12);
        let mut estimate = |bias: f32| -> (Vec<f32>, Vec<f32>) {
            let (mut m, mut v) = (vec![], vec![]);
            for _ in 0..pixels * 3 {
                let xs: Vec<f32> = (0..n)
                    .map(|_| (0.5 + (rng.next_f32() - 0.5)) * (1.0 + bias))
                    .collect();
                let mean = xs.iter().sum::<f32>() / n as f32;
                let var =
                    xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f32>() / (n as f32 - 1.0);
                m.push(mean);
                v.push(var / n as f32);
            }
            (m, v)
        };
        let (a, va) = estimate(0.0);
        let (b, vb) = estimate(0.0);
        let (c, vc) = estimate(0.3);
        assert!(welch(&a, &va, n as f64, &b, &vb, n as f64).passed);
        let r = welch(&a, &va, n as f64, &c, &vc, n as f64);
        assert!(!r.passed, "{r:?}");
        // A 1% bias slips through the per-pixel rule but not the image-mean z score
        // (expected z ≈ 6000 · 0.005 / √(6000 · 2/12/256) ≈ 15).
        let (d, vd) = estimate(0.01);
        let r = welch(&a, &va, n as f64, &d, &vd, n as f64);
        assert!(r.passed && r.mean_z.abs() > MEAN_Z_LIMIT, "{r:?}");
        assert!(welch(&a, &va, n as f64, &b, &vb, n as f64).mean_z.abs() < MEAN_Z_LIMIT);
        let nf = n as f64;
        assert!(same_renderer_mean_z(&d, nf, &a, &va, nf).abs() > MEAN_Z_LIMIT);
        assert!(same_renderer_mean_z(&b, nf, &a, &va, nf).abs() < MEAN_Z_LIMIT);
    }
}
