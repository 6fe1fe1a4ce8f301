//! Sums of squared differences between one masked template and every window of an exemplar,
//! by FFT cross-correlation: for mask M and template T,
//! SSD(y, x) = Σ M·S(y+i, x+j) − 2 Σ_c Σ M·T_c·E_c(y+i, x+j) + Σ M·T², with S = Σ_c E_c².
//! The exemplar's spectra are computed once; each query costs one forward transform per two
//! kernels (the channels' and the mask's, paired as real and imaginary parts) and a single
//! inverse (the terms combine in the frequency domain).
//! Written here because no crate offers masked 2D correlation; the transforms are rustfft's.

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// The transforms run in f32: twice the speed of f64, and SSD errors around 1e-6 of the
/// exemplar's energy, far below the differences the tolerance compares.
type F = f32;
type C64 = Complex<F>;

/// The smallest n' ≥ n whose prime factors are 2, 3 and 5: rustfft is several times faster
/// on such sizes than on primes (a 239-pixel exemplar transforms as 240).
pub fn smooth_size(n: usize) -> usize {
    (n.max(1)..)
        .find(|&m| {
            let mut k = m;
            for p in [2, 3, 5] {
                while k % p == 0 {
                    k /= p;
                }
            }
            k == 1
        })
        .unwrap_or(n)
}

/// Precomputed spectra of one exemplar, for [`Correlator::ssd`].
pub struct Correlator {
    /// Exemplar size.
    ew: usize,
    eh: usize,
    /// Transform size (zero-padded to smooth sizes; windows never reach the padding's wrap).
    w: usize,
    h: usize,
    channels: usize,
    row_fwd: Arc<dyn Fft<F>>,
    row_inv: Arc<dyn Fft<F>>,
    col_fwd: Arc<dyn Fft<F>>,
    col_inv: Arc<dyn Fft<F>>,
    /// FFT of each channel, then of S = Σ_c E_c², as split real and imaginary parts (so that
    /// the per-window products vectorize).
    spectra: Vec<Split>,
    /// Only rows 0 to h/2 of the spectra are kept ([`Correlator::halved`]).
    half: bool,
}

/// A spectrum as separate real and imaginary planes.
struct Split {
    re: Vec<F>,
    im: Vec<F>,
}

impl Split {
    fn of(v: &[C64]) -> Split {
        Split {
            re: v.iter().map(|c| c.re).collect(),
            im: v.iter().map(|c| c.im).collect(),
        }
    }

    #[cfg(test)]
    fn at(&self, k: usize) -> C64 {
        C64::new(self.re[k], self.im[k])
    }
}

pub(crate) fn transform(
    data: &mut [C64],
    w: usize,
    h: usize,
    row: &Arc<dyn Fft<F>>,
    col: &Arc<dyn Fft<F>>,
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

/// A masked template's kernel spectra ([`Correlator::template`]): transformed once, matched
/// against every correlator of the same transform size (the rotated copies of one exemplar)
/// by [`Correlator::ssd_of`].
pub struct TemplateSpectra {
    w: usize,
    h: usize,
    /// Per kernel (each channel's M·T_c, then the mask M), its conjugate spectrum times its
    /// gain (−2 against E_c, 1 against S = Σ_c E_c²).
    kernels: Vec<Split>,
    /// Σ M·T², the template's own energy.
    t_energy: f64,
}

impl Correlator {
    /// Spectra of the `w` × `h` exemplar with `channels` interleaved values per pixel.
    pub fn new(exemplar: &[f32], ew: usize, eh: usize, channels: usize) -> Self {
        Self::with_size(exemplar, ew, eh, channels, smooth_size(ew), smooth_size(eh))
    }

    /// [`Correlator::new`] on a `w` × `h` transform (at least the exemplar's size), so that
    /// exemplars of different sizes share one [`TemplateSpectra`].
    pub fn with_size(
        exemplar: &[f32],
        ew: usize,
        eh: usize,
        channels: usize,
        w: usize,
        h: usize,
    ) -> Self {
        assert!(w >= ew && h >= eh, "the transform must hold the exemplar");
        let mut planner = FftPlanner::new();
        let (row_fwd, row_inv) = (planner.plan_fft_forward(w), planner.plan_fft_inverse(w));
        let (col_fwd, col_inv) = (planner.plan_fft_forward(h), planner.plan_fft_inverse(h));
        let mut spectra = Vec::with_capacity(channels + 1);
        for c in 0..=channels {
            let mut d: Vec<C64> = (0..w * h)
                .map(|q| {
                    let (x, y) = (q % w, q / w);
                    if x >= ew || y >= eh {
                        return C64::default();
                    }
                    let p = y * ew + x;
                    let v = if c < channels {
                        exemplar[p * channels + c] as f64
                    } else {
                        exemplar[p * channels..(p + 1) * channels]
                            .iter()
                            .map(|&v| (v as f64) * (v as f64))
                            .sum()
                    };
                    C64::new(v as F, 0.0)
                })
                .collect();
            transform(&mut d, w, h, &row_fwd, &col_fwd);
            spectra.push(Split::of(&d));
        }
        Correlator {
            ew,
            eh,
            w,
            h,
            channels,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            spectra,
            half: false,
        }
    }

    /// The transform size (width, height).
    pub fn size(&self) -> (usize, usize) {
        (self.w, self.h)
    }

    /// SSD of the `bw` × `bh` template (interleaved like the exemplar) under `mask` (1 where a
    /// pixel counts, 0 elsewhere) against the window at every top-left (x, y); entry
    /// `y * w + x` (w the exemplar's width) is valid for x ≤ w − bw and y ≤ h − bh.
    pub fn ssd(&self, template: &[f32], mask: &[f32], bw: usize, bh: usize) -> Vec<f64> {
        self.ssd_of(&self.template(template, mask, bw, bh))
    }

    /// The kernel spectra of a template under `mask` (as [`Correlator::ssd`] takes them).
    pub fn template(
        &self,
        template: &[f32],
        mask: &[f32],
        bw: usize,
        bh: usize,
    ) -> TemplateSpectra {
        let (w, h, ch) = (self.w, self.h, self.channels);
        // Kernels: M·T_c (gain −2, against E_c) for each channel, and M (gain 1, against S).
        // Two real kernels share one complex transform (real and imaginary parts), separated
        // afterwards by conjugate symmetry: K_a[k] = (Z[k] + Z*[−k]) / 2,
        // K_b[k] = (Z[k] − Z*[−k]) / 2i.
        let mut t_energy = 0.0f64;
        let kernel = |c: usize, y: usize, x: usize| -> f64 {
            let m = mask[y * bw + x] as f64;
            if c < ch {
                m * template[(y * bw + x) * ch + c] as f64
            } else {
                m
            }
        };
        for y in 0..bh {
            for x in 0..bw {
                let m = mask[y * bw + x] as f64;
                for c in 0..ch {
                    let t = template[(y * bw + x) * ch + c] as f64;
                    t_energy += m * t * t;
                }
            }
        }
        let gain = |c: usize| if c < ch { -2.0 } else { 1.0 };
        let mut kernels = Vec::with_capacity(ch + 1);
        for pair in (0..=ch).collect::<Vec<_>>().chunks(2) {
            let mut z = vec![C64::default(); w * h];
            for y in 0..bh {
                for x in 0..bw {
                    let im = pair.get(1).map_or(0.0, |&c| kernel(c, y, x));
                    z[y * w + x] = C64::new(kernel(pair[0], y, x) as F, im as F);
                }
            }
            transform(&mut z, w, h, &self.row_fwd, &self.col_fwd);
            // Separate the pair and keep each kernel's conjugate spectrum times its gain (a
            // power of two, so that folding it in first rounds exactly as applying it last).
            let (mut ka, mut kb) = (vec![C64::default(); w * h], vec![C64::default(); w * h]);
            for ky in 0..h {
                let ny = (h - ky) % h;
                for kx in 0..w {
                    let k = ky * w + kx;
                    let zc = z[ny * w + (w - kx) % w].conj();
                    ka[k] = ((z[k] + zc) * 0.5).conj() * gain(pair[0]) as F;
                    if let Some(&c) = pair.get(1) {
                        kb[k] = ((z[k] - zc) * C64::new(0.0, -0.5)).conj() * gain(c) as F;
                    }
                }
            }
            kernels.push(Split::of(&ka));
            if pair.len() == 2 {
                kernels.push(Split::of(&kb));
            }
        }
        TemplateSpectra {
            w,
            h,
            kernels,
            t_energy,
        }
    }

    /// [`Correlator::ssd`] of a template already transformed, by this correlator or by another
    /// of the same transform size and channel count.
    pub fn ssd_of(&self, t: &TemplateSpectra) -> Vec<f64> {
        let (w, h, ch) = (self.w, self.h, self.channels);
        assert_eq!((t.w, t.h), (w, h), "template transformed at another size");
        assert_eq!(
            t.kernels.len(),
            ch + 1,
            "template with another channel count"
        );
        let rows = if self.half { h / 2 + 1 } else { h };
        let mut acc = vec![C64::default(); w * h];
        acc[..rows * w]
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(ky, row)| {
                let at = ky * w;
                let (mut re, mut im) = (vec![0.0 as F; w], vec![0.0 as F; w]);
                for (s, k) in self.spectra.iter().zip(&t.kernels) {
                    let (sr, si) = (&s.re[at..at + w], &s.im[at..at + w]);
                    let (kr, ki) = (&k.re[at..at + w], &k.im[at..at + w]);
                    // The complex product as num-complex forms it, term by term: the same bits.
                    for i in 0..w {
                        re[i] += sr[i] * kr[i] - si[i] * ki[i];
                        im[i] += sr[i] * ki[i] + si[i] * kr[i];
                    }
                }
                for (a, (&r, &i)) in row.iter_mut().zip(re.iter().zip(&im)) {
                    *a = C64::new(r, i);
                }
            });
        // The product of real signals' spectra is conjugate-symmetric: the other rows mirror.
        for ky in rows..h {
            let from = (h - ky) * w;
            for kx in 0..w {
                acc[ky * w + kx] = acc[from + (w - kx) % w].conj();
            }
        }
        transform(&mut acc, w, h, &self.row_inv, &self.col_inv);
        let norm = 1.0 / (w * h) as f64;
        let (ew, eh) = (self.ew, self.eh);
        (0..ew * eh)
            .map(|p| (acc[(p / ew) * w + p % ew].re as f64 * norm + t.t_energy).max(0.0))
            .collect()
    }

    /// This correlator keeping only the spectrum rows 0 to h/2, the rest being their
    /// conjugate mirror: half the memory, and half the spectra a match streams (what bounds
    /// matching many rotated copies). Its SSDs differ from the full product's only by the
    /// transforms' rounding (their outputs are conjugate-symmetric to about 1e-7, not exactly).
    pub fn halved(mut self) -> Self {
        let keep = (self.h / 2 + 1) * self.w;
        for s in &mut self.spectra {
            s.re.truncate(keep);
            s.re.shrink_to_fit();
            s.im.truncate(keep);
            s.im.shrink_to_fit();
        }
        self.half = true;
        self
    }
}

/// Sums of squared differences between a whole exemplar and a partly filled canvas at every
/// translation, for graphcut textures' entire-patch matching: for canvas O under mask M,
/// SSD(t) = Σ_q M(t+q)·|O(t+q) − E(q)|² over the exemplar's pixels q, and the overlap
/// N(t) = Σ_q M(t+q). The domain is circular (a torus canvas, or one padded by the caller).
pub struct Overlay {
    w: usize,
    h: usize,
    channels: usize,
    row_fwd: Arc<dyn Fft<F>>,
    row_inv: Arc<dyn Fft<F>>,
    col_fwd: Arc<dyn Fft<F>>,
    col_inv: Arc<dyn Fft<F>>,
    /// Conjugated spectra of the exemplar's indicator, each channel, and Σ_c E_c².
    spectra: Vec<Vec<C64>>,
}

impl Overlay {
    /// Spectra of the `ew` × `eh` exemplar laid at the origin of a `w` × `h` circular domain.
    pub fn new(
        exemplar: &[f32],
        ew: usize,
        eh: usize,
        channels: usize,
        w: usize,
        h: usize,
    ) -> Self {
        let mut planner = FftPlanner::new();
        let (row_fwd, row_inv) = (planner.plan_fft_forward(w), planner.plan_fft_inverse(w));
        let (col_fwd, col_inv) = (planner.plan_fft_forward(h), planner.plan_fft_inverse(h));
        let plane = |c: usize| -> Vec<C64> {
            let mut d = vec![C64::default(); w * h];
            for y in 0..eh.min(h) {
                for x in 0..ew.min(w) {
                    let px = &exemplar[(y * ew + x) * channels..(y * ew + x + 1) * channels];
                    let v = match c {
                        0 => 1.0,
                        c if c <= channels => px[c - 1] as f64,
                        _ => px.iter().map(|&v| (v as f64).powi(2)).sum(),
                    };
                    d[y * w + x] = C64::new(v as F, 0.0);
                }
            }
            transform(&mut d, w, h, &row_fwd, &col_fwd);
            d.iter_mut().for_each(|v| *v = v.conj());
            d
        };
        let spectra = (0..channels + 2).map(plane).collect();
        Overlay {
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

    /// For the `w` × `h` canvas (interleaved channels) under `mask`, SSD(t) and N(t) at every
    /// translation t = (x, y) of the exemplar's origin, entry `y * w + x`.
    pub fn costs(&self, canvas: &[f32], mask: &[f32]) -> (Vec<f64>, Vec<f64>) {
        let (w, h, ch) = (self.w, self.h, self.channels);
        // Canvas planes, in the order they meet the exemplar's spectra: M (against the
        // indicator for N, and against Σ E² for the SSD), M·O_c (gain −2 against E_c), M·|O|²
        // (against the indicator).
        let value = |plane: usize, p: usize| -> F {
            let m = mask[p];
            let px = &canvas[p * ch..(p + 1) * ch];
            match plane {
                0 => m,
                c if c <= ch => m * px[c - 1],
                _ => m * px.iter().map(|v| v * v).sum::<F>(),
            }
        };
        let mut acc = vec![C64::default(); w * h];
        let planes: Vec<usize> = (0..ch + 2).collect();
        let mut z = vec![C64::default(); w * h];
        for pair in planes.chunks(2) {
            z.par_iter_mut().enumerate().for_each(|(p, v)| {
                let im = pair.get(1).map_or(0.0, |&c| value(c, p));
                *v = C64::new(value(pair[0], p), im);
            });
            transform(&mut z, w, h, &self.row_fwd, &self.col_fwd);
            let zr = &z;
            acc.par_chunks_mut(w).enumerate().for_each(|(ky, row)| {
                let ny = (h - ky) % h;
                for (kx, a) in row.iter_mut().enumerate() {
                    let k = ky * w + kx;
                    let zc = zr[ny * w + (w - kx) % w].conj();
                    let parts = [(zr[k] + zc) * 0.5, (zr[k] - zc) * C64::new(0.0, -0.5)];
                    for (&plane, f) in pair.iter().zip(parts) {
                        // Real part of the result: the SSD; imaginary part: the overlap N.
                        *a += match plane {
                            0 => {
                                f * self.spectra[ch + 1][k]
                                    + f * self.spectra[0][k] * C64::new(0.0, 1.0)
                            }
                            c if c <= ch => f * self.spectra[c][k] * -2.0,
                            _ => f * self.spectra[0][k],
                        };
                    }
                }
            });
        }
        transform(&mut acc, w, h, &self.row_inv, &self.col_inv);
        let norm = 1.0 / (w * h) as f64;
        acc.iter()
            .map(|v| {
                (
                    (v.re as f64 * norm).max(0.0),
                    (v.im as f64 * norm).round().max(0.0),
                )
            })
            .unzip()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_sizes() {
        assert_eq!(
            (smooth_size(239), smooth_size(160), smooth_size(7)),
            (240, 160, 8)
        );
    }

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
                    (got[y * w + x] - s).abs() < 1e-5,
                    "({x},{y}): {} vs {s}",
                    got[y * w + x]
                );
            }
        }
    }

    /// The shared-template path rounds exactly as separating each pair per window did (the
    /// formula before templates were shared), so synthesis results did not move; and a copy
    /// transformed at a larger size still matches the direct sum.
    #[test]
    fn shared_templates_keep_the_bits_and_any_transform_size() {
        let (w, h, ch) = (13, 11, 3);
        let ex: Vec<f32> = (0..w * h * ch)
            .map(|i| ((i * 7919) % 101) as f32 / 101.0)
            .collect();
        let (bw, bh) = (4, 3);
        let tpl: Vec<f32> = (0..bw * bh * ch)
            .map(|i| ((i * 31) % 17) as f32 / 17.0)
            .collect();
        let mask: Vec<f32> = (0..bw * bh).map(|i| (i % 3 != 1) as u8 as f32).collect();
        let c = Correlator::new(&ex, w, h, ch);
        let got = c.ssd(&tpl, &mask, bw, bh);
        // The per-pair formula: transform each pair, separate it at every frequency, multiply.
        let (tw, th) = c.size();
        let kernel = |k: usize, y: usize, x: usize| -> f64 {
            let m = mask[y * bw + x] as f64;
            if k < ch {
                m * tpl[(y * bw + x) * ch + k] as f64
            } else {
                m
            }
        };
        let mut t_energy = 0.0f64;
        for i in 0..bw * bh {
            for k in 0..ch {
                t_energy += mask[i] as f64 * (tpl[i * ch + k] as f64).powi(2);
            }
        }
        let gain = |k: usize| if k < ch { -2.0f32 } else { 1.0 };
        let mut acc = vec![C64::default(); tw * th];
        for pair in [[0, 1], [2, 3]] {
            let mut z = vec![C64::default(); tw * th];
            for y in 0..bh {
                for x in 0..bw {
                    z[y * tw + x] =
                        C64::new(kernel(pair[0], y, x) as F, kernel(pair[1], y, x) as F);
                }
            }
            transform(&mut z, tw, th, &c.row_fwd, &c.col_fwd);
            for ky in 0..th {
                for kx in 0..tw {
                    let k = ky * tw + kx;
                    let zc = z[((th - ky) % th) * tw + (tw - kx) % tw].conj();
                    let ka = (z[k] + zc) * 0.5;
                    let kb = (z[k] - zc) * C64::new(0.0, -0.5);
                    acc[k] += c.spectra[pair[0]].at(k) * ka.conj() * gain(pair[0]);
                    acc[k] += c.spectra[pair[1]].at(k) * kb.conj() * gain(pair[1]);
                }
            }
        }
        transform(&mut acc, tw, th, &c.row_inv, &c.col_inv);
        let norm = 1.0 / (tw * th) as f64;
        for p in 0..w * h {
            let want = (acc[(p / w) * tw + p % w].re as f64 * norm + t_energy).max(0.0);
            assert_eq!(got[p].to_bits(), want.to_bits(), "window {p}");
        }
        // A transform twice the size, and one halved: the same sums, to rounding.
        for big in [
            Correlator::with_size(&ex, w, h, ch, 2 * tw, 2 * th),
            Correlator::with_size(&ex, w, h, ch, 2 * tw, 2 * th + 1).halved(),
            Correlator::new(&ex, w, h, ch).halved(),
        ] {
            let other = big.ssd_of(&big.template(&tpl, &mask, bw, bh));
            for y in 0..=h - bh {
                for x in 0..=w - bw {
                    assert!((other[y * w + x] - got[y * w + x]).abs() < 1e-4);
                }
            }
        }
    }

    #[test]
    fn overlay_matches_a_direct_sum() {
        let (ew, eh, ch, w, h) = (5, 4, 2, 12, 10);
        let ex: Vec<f32> = (0..ew * eh * ch)
            .map(|i| ((i * 7919) % 101) as f32 / 101.0)
            .collect();
        let canvas: Vec<f32> = (0..w * h * ch)
            .map(|i| ((i * 31) % 17) as f32 / 17.0)
            .collect();
        let mask: Vec<f32> = (0..w * h).map(|i| (i % 3 != 1) as u8 as f32).collect();
        let (ssd, n) = Overlay::new(&ex, ew, eh, ch, w, h).costs(&canvas, &mask);
        for ty in 0..h {
            for tx in 0..w {
                let (mut s, mut c) = (0.0f64, 0.0f64);
                for y in 0..eh {
                    for x in 0..ew {
                        let p = ((ty + y) % h) * w + (tx + x) % w;
                        c += mask[p] as f64;
                        for k in 0..ch {
                            let d = canvas[p * ch + k] as f64 - ex[(y * ew + x) * ch + k] as f64;
                            s += mask[p] as f64 * d * d;
                        }
                    }
                }
                let i = ty * w + tx;
                assert!((ssd[i] - s).abs() < 1e-4, "({tx},{ty}): {} vs {s}", ssd[i]);
                assert_eq!(n[i], c);
            }
        }
    }
}
