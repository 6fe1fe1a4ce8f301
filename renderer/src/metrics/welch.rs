//! The per-pixel two-sided Welch t-test on two estimates of the same image, Šidák-corrected
//! over all pixel channels: the statistical comparison Mitsuba 3 runs on its own renders.
//! A comparison passes when at least [`PASS_FRACTION`] of the pixels pass in every channel.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Family-wise significance level of the whole image.
pub const ALPHA: f64 = 0.01;
/// Fraction of pixels that must pass (Mitsuba's render-test rule).
pub const PASS_FRACTION: f64 = 0.9975;

/// The outcome of a Welch comparison.
#[derive(Clone, Debug, serde::Serialize)]
pub struct WelchResult {
    /// Fraction of pixels whose every channel passed.
    pub pass_rate: f64,
    /// Per-test significance after Šidák correction.
    pub alpha_per_test: f64,
    /// Whether the image passes overall.
    pub passed: bool,
    /// Mean relative error of the means, |a − b| / max(|b|, 1e-3), over channels.
    pub mean_rel_error: f64,
}

/// Welch test of means `a`, `b` (RGB per pixel) with variances of those means `va`, `vb`,
/// estimated from `na`, `nb` samples per pixel.
pub fn welch(a: &[f32], va: &[f32], na: f64, b: &[f32], vb: &[f32], nb: f64) -> WelchResult {
    assert!(
        a.len() == b.len() && a.len() == va.len() && b.len() == vb.len(),
        "images differ in size"
    );
    let tests = a.len().max(1) as f64;
    let alpha_per_test = 1.0 - (1.0 - ALPHA).powf(1.0 / tests);
    let pixels = a.len() / 3;
    let mut passed_pixels = 0usize;
    let mut rel = 0.0f64;
    for p in 0..pixels {
        let mut ok = true;
        for c in 0..3 {
            let i = p * 3 + c;
            let (ma, mb) = (a[i] as f64, b[i] as f64);
            let (sa, sb) = (va[i].max(0.0) as f64, vb[i].max(0.0) as f64);
            rel += (ma - mb).abs() / mb.abs().max(1e-3);
            let s = sa + sb;
            if s <= 0.0 {
                // Both exact: they must agree to float precision.
                ok &= (ma - mb).abs() <= 1e-5 * ma.abs().max(mb.abs()).max(1e-3);
                continue;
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
    }
    let pass_rate = passed_pixels as f64 / pixels.max(1) as f64;
    WelchResult {
        pass_rate,
        alpha_per_test,
        passed: pass_rate >= PASS_FRACTION,
        mean_rel_error: rel / a.len().max(1) as f64,
    }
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
    }
}
