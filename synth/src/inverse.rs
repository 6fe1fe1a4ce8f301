//! Inverse texture synthesis (Wei et al. 2008): from a large input X, a small compaction Z
//! that best summarises it, minimising
//! Φ(Z) = (1/|X|) Σ_p min_q ‖x_p − z_q‖² + α (1/|Z|) Σ_q min_p ‖z_q − x_p‖²
//! — the inverse term (every input neighbourhood is found in Z: completeness) plus the forward
//! term (every neighbourhood of Z comes from X: coherence) — with texture optimization's EM
//! solver ([`crate::optimize`]): the E-step matches Z's neighbourhoods into X (an index over X)
//! and X's into Z (an index over Z, rebuilt each iteration), the M-step sets each pixel of Z
//! to the robust weighted mean of what both directions propose for it, coarse to fine.
//!
//! A globally varying input comes with its control channels stacked on (a stack of maps):
//! they are compacted jointly, and [`crate::optimize::Optimize::control`] then re-synthesizes
//! from the compaction under a new control map. Parameters: `iterations` (4), `levels` (3),
//! `alpha` — the forward term's weight (1). The output size is the compaction's.
//!
//! Decision: Z starts from the best crop of its size (of a 4 × 4 grid of positions, by Φ), not
//! from random input pixels, and the result is that crop whenever the optimisation ends above
//! its Φ: a random start of a stationary texture converges to a flat average, worse than any
//! crop. The seed therefore does not change the result.

use crate::em::{neighbourhood, origins, Level, ROBUST, SAMPLES};
use crate::nearest::{distance2, Index};
use crate::{Error, Image, Options, Result, Synthesizer};
use rayon::prelude::*;

/// Inverse synthesis parameters.
#[derive(Clone, Copy, Debug)]
pub struct Inverse {
    /// EM iterations per level and neighbourhood size.
    pub iterations: usize,
    /// Pyramid levels, coarse to fine.
    pub levels: usize,
    /// Weight of the forward (coherence) term against the inverse (completeness) term.
    pub alpha: f32,
}

impl Default for Inverse {
    fn default() -> Self {
        Inverse {
            iterations: 4,
            levels: 3,
            alpha: 1.0,
        }
    }
}

impl Inverse {
    /// Inverse synthesis from parameters `iterations`, `levels` and `alpha` (defaults:
    /// [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Inverse {
            iterations: p.usize("iterations", d.iterations)?,
            levels: p.usize("levels", d.levels)?,
            alpha: p.f32("alpha", d.alpha)?,
        })
    }
}

/// The two terms of Φ at the finest scale (8-pixel neighbourhoods), each a mean squared
/// difference per value: (forward, inverse).
pub fn energies(input: &Image, z: &Image, torus: bool) -> (f64, f64) {
    energies_with(&Level::new(input, SAMPLES), input, z, torus)
}

/// [`energies`] with the input's neighbourhood index `level` (8-pixel) built once.
fn energies_with(level: &Level, input: &Image, z: &Image, torus: bool) -> (f64, f64) {
    let n = SAMPLES;
    let dims = (SAMPLES * SAMPLES * input.channels) as f64;
    let zs = sites(z, n, torus);
    let forward: f64 = zs
        .par_iter()
        .map(|&(x, y)| level.nearest(&neighbourhood(z, x, y, n, torus)).1.powi(2))
        .sum::<f64>()
        / zs.len().max(1) as f64;
    let zi = ZIndex::new(z, n, torus);
    let xs = sites(input, n, false);
    let inverse: f64 = xs
        .par_iter()
        .map(|&(x, y)| zi.nearest(&neighbourhood(input, x, y, n, false)).1.powi(2))
        .sum::<f64>()
        / xs.len().max(1) as f64;
    (forward / dims, inverse / dims)
}

/// Crop positions tried per axis by [`best_crop`].
const CROP_STEPS: usize = 4;

/// The `w` × `h` crop of `input` with the lowest Φ among a grid of [`CROP_STEPS`]² positions
/// (its forward term is 0 unless it must tile: every neighbourhood of a crop is in the input),
/// with that Φ. A compaction starts from it and is never worse than it.
pub(crate) fn best_crop(
    input: &Image,
    w: usize,
    h: usize,
    alpha: f32,
    level: &Level,
    torus: bool,
) -> (Image, f64) {
    let at = |k: usize, room: usize| room * k / (CROP_STEPS - 1).max(1);
    let mut best: Option<(Image, f64)> = None;
    for j in 0..CROP_STEPS {
        for i in 0..CROP_STEPS {
            let (x0, y0) = (at(i, input.width - w), at(j, input.height - h));
            let crop = input.crop(x0, y0, w, h);
            let (f, inv) = energies_with(level, input, &crop, torus);
            let phi = inv + alpha as f64 * f;
            if best.as_ref().is_none_or(|b| phi < b.1) {
                best = Some((crop, phi));
            }
        }
    }
    best.unwrap_or_else(|| (input.crop(0, 0, w, h), f64::INFINITY))
}

/// Neighbourhood origins a quarter neighbourhood apart.
fn sites(img: &Image, n: usize, torus: bool) -> Vec<(usize, usize)> {
    let step = (n / 4).max(1);
    let xs = origins(img.width, n, step, torus);
    let ys = origins(img.height, n, step, torus);
    ys.iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .collect()
}

/// An index over every neighbourhood of the compaction (wrapping if it is a torus).
struct ZIndex<'a> {
    z: &'a Image,
    n: usize,
    torus: bool,
    nx: usize,
    index: Index,
}

impl<'a> ZIndex<'a> {
    fn new(z: &'a Image, n: usize, torus: bool) -> Self {
        let (nx, ny) = if torus {
            (z.width, z.height)
        } else {
            (z.width - n + 1, z.height - n + 1)
        };
        let index = Index::build(nx * ny, |i| neighbourhood(z, i % nx, i / nx, n, torus));
        ZIndex {
            z,
            n,
            torus,
            nx,
            index,
        }
    }

    fn nearest(&self, q: &[f32]) -> ((usize, usize), f64) {
        let nx = self.nx;
        let (i, d2) = self.index.nearest(q, |i| {
            distance2(
                q,
                &neighbourhood(self.z, i % nx, i / nx, self.n, self.torus),
            )
        });
        ((i % nx, i / nx), d2.sqrt())
    }
}

impl Inverse {
    fn iterate(&self, z: &Image, level: &Level, torus: bool) -> Image {
        let (n, x) = (level.n, level.ex);
        let (w, h, ch) = (z.width, z.height, z.channels);
        let mut sum = vec![0.0f64; w * h * ch];
        let mut weight = vec![0.0f64; w * h];
        let mut add = |px: usize, py: usize, src: (usize, usize), wgt: f64| {
            for j in 0..n {
                for i in 0..n {
                    let (qx, qy) = if torus {
                        ((px + i) % w, (py + j) % h)
                    } else if px + i < w && py + j < h {
                        (px + i, py + j)
                    } else {
                        continue;
                    };
                    let p = qy * w + qx;
                    weight[p] += wgt;
                    for (c, &v) in x.pixel(src.0 + i, src.1 + j).iter().enumerate() {
                        sum[p * ch + c] += wgt * v as f64;
                    }
                }
            }
        };
        // Forward: each neighbourhood of Z proposes its nearest input neighbourhood.
        let zs = sites(z, n, torus);
        let fwd: Vec<((usize, usize), f64)> = zs
            .par_iter()
            .map(|&(a, b)| level.nearest(&neighbourhood(z, a, b, n, torus)))
            .collect();
        let wf = self.alpha as f64 / zs.len().max(1) as f64;
        for (&(a, b), &(src, d)) in zs.iter().zip(&fwd) {
            add(a, b, src, wf * (d + 1e-3).powf(ROBUST - 2.0));
        }
        // Inverse: each input neighbourhood proposes itself to its nearest place in Z.
        let zi = ZIndex::new(z, n, torus);
        let xs = sites(x, n, false);
        let inv: Vec<((usize, usize), f64)> = xs
            .par_iter()
            .map(|&(a, b)| zi.nearest(&neighbourhood(x, a, b, n, false)))
            .collect();
        let wi = 1.0 / xs.len().max(1) as f64;
        for (&src, &((qa, qb), d)) in xs.iter().zip(&inv) {
            add(qa, qb, src, wi * (d + 1e-3).powf(ROBUST - 2.0));
        }
        let mut next = z.clone();
        for p in 0..w * h {
            if weight[p] > 0.0 {
                for c in 0..ch {
                    next.data[p * ch + c] = (sum[p * ch + c] / weight[p]) as f32;
                }
            }
        }
        next
    }
}

impl Synthesizer for Inverse {
    fn name(&self) -> &'static str {
        "inverse"
    }

    fn synthesize(&self, input: &Image, w: usize, h: usize, o: &Options) -> Result<Image> {
        if w < 2 * SAMPLES || h < 2 * SAMPLES {
            return Err(Error::Param(format!(
                "a {w}x{h} compaction is too small: at least {s}x{s}",
                s = 2 * SAMPLES
            )));
        }
        if w > input.width || h > input.height {
            return Err(Error::Param(format!(
                "a {w}x{h} compaction of a {}x{} input must not be larger than it",
                input.width, input.height
            )));
        }
        if self.iterations == 0 || self.levels == 0 {
            return Err(Error::Param(
                "iterations and levels must be at least 1".into(),
            ));
        }
        if !(self.alpha >= 0.0 && self.alpha.is_finite()) {
            return Err(Error::Param(format!("alpha {} must be ≥ 0", self.alpha)));
        }
        let mut xs = vec![input.clone()];
        let mut sizes = vec![(w, h)];
        while xs.len() < self.levels {
            let (x, (zw, zh)) = (xs.last().unwrap(), *sizes.last().unwrap());
            if zw / 2 < 2 * SAMPLES || zh / 2 < 2 * SAMPLES {
                break;
            }
            xs.push(x.gaussian_half());
            sizes.push((zw / 2, zh / 2));
        }
        // Start from the best crop, reduced as the input is: a random start of a stationary
        // texture converges to a flat average, and the crop is the compaction to beat.
        let fine = Level::new(input, SAMPLES);
        let (crop, crop_phi) = best_crop(input, w, h, self.alpha, &fine, o.tileable);
        let (cw, chh) = *sizes.last().unwrap();
        let mut z = crop.clone();
        for _ in 1..xs.len() {
            z = z.gaussian_half();
        }
        if (z.width, z.height) != (cw, chh) {
            z = z.resized(cw, chh);
        }
        let plan: Vec<(usize, usize)> = (0..xs.len())
            .rev()
            .flat_map(|l| {
                let (zw, zh) = sizes[l];
                [32usize, 16, 8]
                    .into_iter()
                    .filter(move |&n| n <= zw.min(zh) / 2)
                    .map(move |n| (l, n))
            })
            .collect();
        let total = (plan.len() * self.iterations) as f32;
        let (mut done, mut current) = (0, xs.len() - 1);
        for (l, n) in plan {
            if l != current {
                z = z.resized(sizes[l].0, sizes[l].1);
                current = l;
            }
            let level = Level::new(&xs[l], n);
            for _ in 0..self.iterations {
                z = self.iterate(&z, &level, o.tileable);
                done += 1;
                o.report(done as f32 / total);
            }
        }
        let (f, inv) = energies_with(&fine, input, &z, o.tileable);
        Ok(if inv + self.alpha as f64 * f <= crop_phi {
            z
        } else {
            crop
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_texture_input_keeps_both_in_its_compaction() {
        // Left half dark stripes, right half bright dots: a centre crop of a quarter of the
        // width sees little of either side's far content, the compaction must keep both.
        let (w, h) = (96, 48);
        let mut input = Image::new(w, h, 1);
        for y in 0..h {
            for x in 0..w {
                input.pixel_mut(x, y)[0] = if x < w / 2 {
                    0.1 + 0.1 * ((x / 3) % 2) as f32
                } else {
                    0.7 + 0.3 * ((x % 5 == 0 && y % 5 == 0) as u8 as f32)
                };
            }
        }
        let inv = Inverse {
            iterations: 2,
            levels: 1,
            alpha: 1.0,
        };
        let z = inv.synthesize(&input, 32, 32, &Options::default()).unwrap();
        let dark = z.data.iter().filter(|&&v| v < 0.4).count();
        let bright = z.data.iter().filter(|&&v| v > 0.6).count();
        assert!(
            dark > 150 && bright > 150,
            "dark {dark} bright {bright} of 1024"
        );
    }
}
