//! Root-mean-square error and peak signal-to-noise ratio on linear values.

/// RMSE over all channels of two equally sized images.
pub fn rmse(a: &[f32], b: &[f32]) -> f64 {
    assert_eq!(a.len(), b.len(), "images differ in size");
    let se: f64 = a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum();
    (se / a.len().max(1) as f64).sqrt()
}

/// PSNR in dB for peak value 1 (linear radiance, so bright regions weigh as they are);
/// infinite for identical images.
pub fn psnr(a: &[f32], b: &[f32]) -> f64 {
    let e = rmse(a, b);
    if e == 0.0 {
        f64::INFINITY
    } else {
        -20.0 * e.log10()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmse_and_psnr_of_a_known_offset() {
        let a = vec![0.5; 12];
        let b = vec![0.6; 12];
        assert!((rmse(&a, &b) - 0.1).abs() < 1e-6);
        assert!((psnr(&a, &b) - 20.0).abs() < 1e-4);
    }
}
