//! Sums of squared differences between one masked template and every window of an exemplar,
//! by FFT cross-correlation: for mask M and template T,
//! SSD(y, x) = Σ M·S(y+i, x+j) − 2 Σ_c Σ M·T_c·E_c(y+i, x+j) + Σ M·T², with S = Σ_c E_c².
//! The exemplar's spectra are computed once; each query costs one forward transform per
//! channel plus the mask's, and a single inverse (the terms combine in the frequency domain).
//! Written here because no crate offers masked 2D correlation; the transforms are rustfft's.

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

type C64 = Complex<f64>;

/// Precomputed spectra of one exemplar, for [`Correlator::ssd`].
pub struct Correlator {
    w: usize,
    h: usize,
    channels: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// FFT of each channel, then of S = Σ_c E_c².
    spectra: Vec<Vec<C64>>,
}

fn transform(
    data: &mut [C64],
    w: usize,
    h: usize,
    row: &Arc<dyn Fft<f64>>,
    col: &Arc<dyn Fft<f64>>,
) {
    // Rows in parallel, then columns (through a transpose), each independent: deterministic.
    data.par_chunks_mut(w).for_each(|r| row.process(r));
    let mut t = vec![C64::default(); w * h];
    t.par_chunks_mut(h).enumerate().for_each(|(x, c)| {
        for (y, v) in c.iter_mut().enumerate() {
            *v = data[y * w + x];
        }
        col.process(c);
    });
    data.par_chunks_mut(w).enumerate().for_each(|(y, r)| {
        for (x, v) in r.iter_mut().enumerate() {
            *v = t[x * h + y];
        }
    });
}

impl Correlator {
    /// Spectra of the `w` × `h` exemplar with `channels` interleaved values per pixel.
    pub fn new(exemplar: &[f32], w: usize, h: usize, channels: usize) -> Self {
        let mut planner = FftPlanner::new();
        let (row_fwd, row_inv) = (planner.plan_fft_forward(w), planner.plan_fft_inverse(w));
        let (col_fwd, col_inv) = (planner.plan_fft_forward(h), planner.plan_fft_inverse(h));
        let mut spectra = Vec::with_capacity(channels + 1);
        for c in 0..=channels {
            let mut d: Vec<C64> = (0..w * h)
                .map(|p| {
                    let v = if c < channels {
                        exemplar[p * channels + c] as f64
                    } else {
                        exemplar[p * channels..(p + 1) * channels]
                            .iter()
                            .map(|&v| (v as f64) * (v as f64))
                            .sum()
                    };
                    C64::new(v, 0.0)
                })
                .collect();
            transform(&mut d, w, h, &row_fwd, &col_fwd);
            spectra.push(d);
        }
        Correlator {
            w,
            h,
            channels,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            spectra,
        }
    }

    /// SSD of the `bw` × `bh` template (interleaved like the exemplar) under `mask` (1 where a
    /// pixel counts, 0 elsewhere) against the window at every top-left (x, y); entry
    /// `y * w + x` is valid for x ≤ w − bw and y ≤ h − bh (others wrap around).
    pub fn ssd(&self, template: &[f32], mask: &[f32], bw: usize, bh: usize) -> Vec<f64> {
        let (w, h, ch) = (self.w, self.h, self.channels);
        let mut acc = vec![C64::default(); w * h];
        let mut t_energy = 0.0f64;
        for c in 0..=ch {
            // Kernel: M·T_c for the cross terms, M for the S term.
            let mut k = vec![C64::default(); w * h];
            for y in 0..bh {
                for x in 0..bw {
                    let m = mask[y * bw + x] as f64;
                    if m == 0.0 {
                        continue;
                    }
                    let v = if c < ch {
                        let t = template[(y * bw + x) * ch + c] as f64;
                        t_energy += m * t * t;
                        m * t
                    } else {
                        m
                    };
                    k[y * w + x] = C64::new(v, 0.0);
                }
            }
            transform(&mut k, w, h, &self.row_fwd, &self.col_fwd);
            let gain = if c < ch { -2.0 } else { 1.0 };
            acc.par_iter_mut()
                .zip(&self.spectra[c])
                .zip(&k)
                .for_each(|((a, e), kk)| *a += e * kk.conj() * gain);
        }
        transform(&mut acc, w, h, &self.row_inv, &self.col_inv);
        let norm = 1.0 / (w * h) as f64;
        acc.iter()
            .map(|v| (v.re * norm + t_energy).max(0.0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_direct_sum() {
        let (w, h, ch) = (13, 11, 2);
        let ex: Vec<f32> = (0..w * h * ch)
            .map(|i| ((i * 7919) % 101) as f32 / 101.0)
            .collect();
        let (bw, bh) = (4, 3);
        let tpl: Vec<f32> = (0..bw * bh * ch)
            .map(|i| ((i * 31) % 17) as f32 / 17.0)
            .collect();
        let mask: Vec<f32> = (0..bw * bh).map(|i| (i % 3 != 1) as u8 as f32).collect();
        let got = Correlator::new(&ex, w, h, ch).ssd(&tpl, &mask, bw, bh);
        for y in 0..=h - bh {
            for x in 0..=w - bw {
                let mut s = 0.0f64;
                for j in 0..bh {
                    for i in 0..bw {
                        for c in 0..ch {
                            let d = ex[((y + j) * w + x + i) * ch + c] as f64
                                - tpl[(j * bw + i) * ch + c] as f64;
                            s += mask[j * bw + i] as f64 * d * d;
                        }
                    }
                }
                assert!(
                    (got[y * w + x] - s).abs() < 1e-9,
                    "({x},{y}): {} vs {s}",
                    got[y * w + x]
                );
            }
        }
    }
}
