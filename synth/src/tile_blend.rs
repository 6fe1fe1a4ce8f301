//! Tiling and blending with the histogram-preserving operator (Heitz & Neyret 2018): the
//! exemplar's values are mapped per channel to a standard Gaussian (through their ranks);
//! every point of the plane lies in a triangle of a lattice whose vertices each carry a random
//! offset into the exemplar; the three offset lookups are blended with weights w normalised
//! by √Σw² (which keeps a Gaussian's variance, so the blend has the exemplar's contrast rather
//! than a linear blend's washed-out one), then mapped back through the exemplar's inverse
//! histogram. Each output point is independent of every other: [`Prepared::eval`] is an
//! infinite texture, O(1) per point.
//!
//! Parameters: `tile` — the lattice's cell side in exemplar pixels (default a quarter of the
//! exemplar's smaller side); `sharpness` — the exponent γ on the barycentric weights before
//! normalisation (default 3, see [`SHARPNESS`]; 1 is the paper's linear blend). The lattice is of right triangles (squares split on a diagonal)
//! rather than the paper's equilateral ones, so that with `tileable` its cells divide the
//! output exactly and the vertex hash wraps: the output then tiles. Suited to stochastic
//! textures (gravel, grass, noise); it does not keep regular structure (bricks), by design.
//! Channels are Gaussianized independently (the paper's optional colour decorrelation is
//! not done).

use crate::{Error, Image, Options, Result, Synthesizer};

/// Tile-and-blend parameters.
#[derive(Clone, Copy, Debug)]
pub struct TileBlend {
    /// Lattice cell side in exemplar pixels (`None`: a quarter of the smaller side).
    pub tile: Option<usize>,
    /// Exponent γ on the barycentric weights before they are normalised (1: the paper's
    /// linear weights; larger narrows the blends between vertices, trading ghosting of
    /// structured exemplars for sharper transitions).
    pub sharpness: f32,
}

impl Default for TileBlend {
    fn default() -> Self {
        TileBlend {
            tile: None,
            sharpness: SHARPNESS,
        }
    }
}

impl TileBlend {
    /// Tiling and blending from parameters `tile` and `sharpness` (defaults: [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(TileBlend {
            tile: p.opt_usize("tile")?.or(d.tile),
            sharpness: p.f32("sharpness", d.sharpness)?,
        })
    }
}

/// The default weight exponent γ: 3 rather than the paper's 1. Measured against random patch
/// tiling (tests/synth_margins.rs), it lowers the 99th-percentile coherence on four of the
/// five exemplars (gravel 0.90 → 0.85 of random, grass 0.97 → 0.93, brick 1.00 → 0.94,
/// bricks 1.06 → 1.01; pebbles equal) and leaves the seam energy unchanged within 0.02.
pub const SHARPNESS: f32 = 3.0;

/// The standard normal quantile Φ⁻¹(p) by Acklam's rational approximation (relative error
/// below 1.2e-9); hand-written, as no small crate offers it.
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let p = p.clamp(1e-12, 1.0 - 1e-12);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The standard normal CDF Φ(x), via erfc (Numerical Recipes' Chebyshev fit, relative error
/// below 1.2e-7); hand-written for the same reason.
fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398
                                + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// An exemplar prepared for evaluation anywhere in the plane.
pub struct Prepared {
    /// Gaussianized exemplar, interleaved like the input.
    gauss: Image,
    /// Each channel's sorted values: the inverse histogram.
    sorted: Vec<Vec<f32>>,
    /// Cell side along x and y in output pixels.
    cell: (f64, f64),
    /// Lattice period in cells (tileable), or 0.
    period: (i64, i64),
    seed: u64,
    /// Weight exponent γ.
    sharpness: f64,
}

fn hash(seed: u64, i: i64, j: i64) -> u64 {
    let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in [i as u64, j as u64] {
        h = (h ^ v).wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
    }
    h.wrapping_mul(0xc4ce_b9fe_1a85_ec53) ^ (h >> 29)
}

impl Prepared {
    /// Gaussianizes `ex` for cells of `cell` pixels, wrapping every `period` cells (0: never).
    pub fn new(ex: &Image, cell: (f64, f64), period: (i64, i64), seed: u64) -> Self {
        let n = ex.width * ex.height;
        let mut gauss = ex.clone();
        let mut sorted = Vec::with_capacity(ex.channels);
        for c in 0..ex.channels {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| {
                ex.data[a * ex.channels + c]
                    .total_cmp(&ex.data[b * ex.channels + c])
                    .then(a.cmp(&b))
            });
            for (rank, &p) in order.iter().enumerate() {
                gauss.data[p * ex.channels + c] =
                    normal_quantile((rank as f64 + 0.5) / n as f64) as f32;
            }
            sorted.push(
                order
                    .iter()
                    .map(|&p| ex.data[p * ex.channels + c])
                    .collect(),
            );
        }
        Prepared {
            gauss,
            sorted,
            cell,
            period,
            seed,
            sharpness: 1.0,
        }
    }

    /// The same texture with barycentric weights raised to `gamma` (then normalised).
    pub fn with_sharpness(mut self, gamma: f64) -> Self {
        self.sharpness = gamma;
        self
    }

    /// The texture at output point (x, y) (pixels), written into `out` (one value per channel).
    pub fn eval(&self, x: f64, y: f64, out: &mut [f32]) {
        let (u, v) = (x / self.cell.0, y / self.cell.1);
        let (i, j) = (u.floor() as i64, v.floor() as i64);
        let (fu, fv) = (u - i as f64, v - j as f64);
        // The square (i, j) split along its diagonal: three vertices and barycentric weights.
        let (verts, w) = if fu + fv < 1.0 {
            ([(i, j), (i + 1, j), (i, j + 1)], [1.0 - fu - fv, fu, fv])
        } else {
            (
                [(i + 1, j + 1), (i, j + 1), (i + 1, j)],
                [fu + fv - 1.0, 1.0 - fu, 1.0 - fv],
            )
        };
        let w = if self.sharpness == 1.0 {
            w
        } else {
            let p = w.map(|a| a.max(0.0).powf(self.sharpness));
            let sum = p.iter().sum::<f64>().max(1e-300);
            p.map(|a| a / sum)
        };
        let norm = (w.iter().map(|a| a * a).sum::<f64>()).sqrt().max(1e-12);
        let (ew, eh, ch) = (self.gauss.width, self.gauss.height, self.gauss.channels);
        let mut g = [0.0f64; 16];
        for (&(vi, vj), &wk) in verts.iter().zip(&w) {
            let (hi, hj) = (
                if self.period.0 > 0 {
                    vi.rem_euclid(self.period.0)
                } else {
                    vi
                },
                if self.period.1 > 0 {
                    vj.rem_euclid(self.period.1)
                } else {
                    vj
                },
            );
            // The vertex's weight covers the cells around it, within a cell of it: its
            // lookups start at a random corner that keeps that window inside the exemplar
            // (wrapping a non-periodic exemplar would draw its edges as lines).
            let h = hash(self.seed, hi, hj);
            let (spanx, spany) = (
                (ew as f64 - 2.0 * self.cell.0).max(0.0) as u64 + 1,
                (eh as f64 - 2.0 * self.cell.1).max(0.0) as u64 + 1,
            );
            let (ox, oy) = ((h % spanx) as f64, ((h >> 32) % spany) as f64);
            let lx = x - (vi as f64 - 1.0) * self.cell.0 + ox;
            let ly = y - (vj as f64 - 1.0) * self.cell.1 + oy;
            let sx = (lx as i64).clamp(0, ew as i64 - 1) as usize;
            let sy = (ly as i64).clamp(0, eh as i64 - 1) as usize;
            for (c, gc) in g.iter_mut().enumerate().take(ch) {
                *gc += wk * self.gauss.data[(sy * ew + sx) * ch + c] as f64;
            }
        }
        for (c, o) in out.iter_mut().enumerate().take(ch) {
            let s = &self.sorted[c];
            let q = normal_cdf(g[c] / norm) * s.len() as f64 - 0.5;
            let k = q.floor().clamp(0.0, (s.len() - 1) as f64) as usize;
            let t = (q - k as f64).clamp(0.0, 1.0) as f32;
            let k1 = (k + 1).min(s.len() - 1);
            *o = s[k] + t * (s[k1] - s[k]);
        }
    }
}

impl Synthesizer for TileBlend {
    fn name(&self) -> &'static str {
        "tile-blend"
    }

    fn synthesize(&self, ex: &Image, width: usize, height: usize, o: &Options) -> Result<Image> {
        if width == 0 || height == 0 {
            return Err(Error::Param(format!(
                "output size {width}x{height}: each side must be at least 1"
            )));
        }
        if ex.channels > 16 {
            return Err(Error::Param(format!(
                "{} channels: tile-blend takes at most 16",
                ex.channels
            )));
        }
        let tile = self.tile.unwrap_or((ex.width.min(ex.height) / 4).max(2));
        if tile < 2 || 2 * tile > ex.width.min(ex.height) {
            return Err(Error::Param(format!(
                "tile {tile} must be at least 2 and at most half the {}x{} exemplar's smaller side",
                ex.width, ex.height
            )));
        }
        let (cell, period) = if o.tileable {
            let (nx, ny) = (
                (width as f64 / tile as f64).round().max(1.0),
                (height as f64 / tile as f64).round().max(1.0),
            );
            let cell = (width as f64 / nx, height as f64 / ny);
            if 2.0 * cell.0 > ex.width as f64 || 2.0 * cell.1 > ex.height as f64 {
                return Err(Error::Param(format!(
                    "a tileable {width}x{height} output needs cells of {:.1}x{:.1}, more than half the exemplar",
                    cell.0, cell.1
                )));
            }
            (cell, (nx as i64, ny as i64))
        } else {
            ((tile as f64, tile as f64), (0, 0))
        };
        if !(self.sharpness >= 1.0 && self.sharpness.is_finite()) {
            return Err(Error::Param(format!(
                "sharpness {} must be ≥ 1",
                self.sharpness
            )));
        }
        let prep = Prepared::new(ex, cell, period, o.seed).with_sharpness(self.sharpness as f64);
        let mut out = Image::new(width, height, ex.channels);
        let ch = ex.channels;
        use rayon::prelude::*;
        out.data
            .par_chunks_mut(width * ch)
            .enumerate()
            .for_each(|(y, row)| {
                for x in 0..width {
                    prep.eval(
                        x as f64 + 0.5,
                        y as f64 + 0.5,
                        &mut row[x * ch..(x + 1) * ch],
                    );
                }
            });
        o.report(1.0);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_helpers_invert_each_other() {
        for p in [1e-6, 0.01, 0.2, 0.5, 0.8, 0.99, 1.0 - 1e-6] {
            assert!(
                (normal_cdf(normal_quantile(p)) - p).abs() < 1e-6 * p.max(1e-3),
                "{p}"
            );
        }
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
    }

    #[test]
    fn keeps_the_histogram() {
        let mut ex = Image::new(32, 32, 1);
        for (i, v) in ex.data.iter_mut().enumerate() {
            *v = (((i * 7919) % 1021) as f32 / 1021.0).powi(2); // skewed histogram
        }
        let out = TileBlend {
            tile: Some(8),
            ..Default::default()
        }
        .synthesize(&ex, 128, 128, &Options::default())
        .unwrap();
        let mean = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
        let sd = |v: &[f32]| {
            let m = mean(v);
            (v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
        };
        assert!(
            (mean(&out.data) - mean(&ex.data)).abs() < 0.03,
            "{} {}",
            mean(&out.data),
            mean(&ex.data)
        );
        assert!(
            (sd(&out.data) / sd(&ex.data) - 1.0).abs() < 0.15,
            "{} {}",
            sd(&out.data),
            sd(&ex.data)
        );
    }
}
