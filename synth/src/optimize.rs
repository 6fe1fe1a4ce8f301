//! Texture optimization (Kwatra et al. 2005): the output minimises the sum over overlapping
//! neighbourhoods of ‖x_p − z_p‖^r, z_p the exemplar neighbourhood nearest to output
//! neighbourhood x_p, by EM: the E-step finds every z_p ([`crate::nearest`]: PCA + kd-tree,
//! exact re-ranking), the M-step sets each pixel to the robust (IRLS, r = 0.8) weighted mean of
//! the values the neighbourhoods covering it propose, with weights ‖x_p − z_p‖^(r − 2). Coarse to
//! fine: a Gaussian pyramid of `levels` (each level blurred by [1 4 6 4 1] / 16 and halved), and at each
//! level neighbourhoods of 32, 16 then 8 pixels (those that fit), spaced a quarter
//! neighbourhood apart, each sampled on an 8 × 8 grid (stride n / 8) so that the search works
//! in 8·8·channels dimensions at every size. After each M-step the output's per-channel
//! histograms are matched to the exemplar's.
//!
//! Parameters: `iterations` — EM iterations per level and neighbourhood size (default 4);
//! `levels` — pyramid levels (default 3, fewer if the exemplar gets smaller than 16 pixels);
//! `copy_passes` — the final copy passes (default 3, see below).
//! The coarsest output starts as exemplar pixels drawn at random; each finer level starts as
//! the coarser result upsampled. With `tileable` the neighbourhoods wrap around the output.
//! A final pass at the finest level copies, for every pixel, the value its best-matching
//! covering neighbourhood proposes (no averaging), so that regions where neighbourhoods
//! disagree do not stay blurred. Measured on 192² results from 256² crops (seed 11): the least
//! detailed tenth of the brick result kept 0.28 of the exemplar's fine detail without the
//! passes (`metrics::local_sharpness`), 0.51 with one and 0.54 with three; gravel 0.87 → 0.97;
//! mean coherence halves, while p99 coherence rises by about 15% (pixels copied from different
//! sources meet) and the time grows by a third per pass.

use crate::em::{match_histograms, neighbourhood, origins, Level, ROBUST, SAMPLES};
use crate::{Error, Image, Options, Result, Synthesizer};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

/// Texture optimization's parameters.
#[derive(Clone, Debug)]
pub struct Optimize {
    /// EM iterations per level and neighbourhood size.
    pub iterations: usize,
    /// Pyramid levels, coarse to fine.
    pub levels: usize,
    /// A control map: the exemplar's last `control.channels` channels are control channels,
    /// and the output's are held to this map (resampled to each level) instead of being
    /// synthesized — a globally varying texture re-synthesized under the user's control.
    pub control: Option<Image>,
    /// Final passes at the finest level that copy each pixel from its best-matching
    /// neighbourhood instead of averaging (each costs about one EM iteration there; 0 turns
    /// them off).
    pub copy_passes: usize,
}

impl Default for Optimize {
    fn default() -> Self {
        Optimize {
            iterations: 4,
            levels: 3,
            control: None,
            copy_passes: 3,
        }
    }
}

impl Optimize {
    /// Texture optimization from parameters `iterations`, `levels`, `control` (an image path)
    /// and `copy_passes` (defaults: [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Optimize {
            iterations: p.usize("iterations", d.iterations)?,
            levels: p.usize("levels", d.levels)?,
            control: match p.path("control")? {
                Some(path) => Some(Image::load(&path)?),
                None => d.control,
            },
            copy_passes: p.usize("copy_passes", d.copy_passes)?,
        })
    }
}

/// Overwrites the last channels of `out` with `control` resampled to its size.
fn impose(out: &mut Image, control: &Image) {
    let c = control.resized(out.width, out.height);
    let (ch, k) = (out.channels, control.channels);
    for (o, v) in out.data.chunks_exact_mut(ch).zip(c.data.chunks_exact(k)) {
        o[ch - k..].copy_from_slice(v);
    }
}

/// Neighbourhood sites (top-left corners, a quarter neighbourhood apart) of `out` at `level`'s
/// size, in row order.
type Sites = Vec<(usize, usize)>;
/// Each site's nearest exemplar neighbourhood (top-left) and its distance.
type Matches = Vec<((usize, usize), f64)>;

/// The E-step: every site's nearest exemplar neighbourhood (independent: parallel, and returned
/// in site order so the M-steps that follow are deterministic).
fn e_step(out: &Image, level: &Level, torus: bool) -> (Sites, Matches) {
    let n = level.n;
    let (xs, ys) = (
        origins(out.width, n, (n / 4).max(1), torus),
        origins(out.height, n, (n / 4).max(1), torus),
    );
    let sites: Sites = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .collect();
    let matches = sites
        .par_iter()
        .map(|&(x, y)| level.nearest(&neighbourhood(out, x, y, n, torus)))
        .collect();
    (sites, matches)
}

impl Optimize {
    /// The final pass at the finest level: one more E-step, then each pixel takes the value its
    /// best-matching covering neighbourhood proposes, instead of the weighted mean of all of
    /// them — so no region stays an average of disagreeing neighbourhoods (the blotches that
    /// pull `metrics::local_sharpness` down), and every pixel is an exemplar pixel.
    fn copy_pass(&self, out: &Image, level: &Level, torus: bool) -> Image {
        let n = level.n;
        let (w, h, ch) = (out.width, out.height, out.channels);
        let (sites, matches) = e_step(out, level, torus);
        let mut best = vec![f64::INFINITY; w * h];
        let mut next = out.clone();
        // In site order, a strictly better match wins: deterministic.
        for (&(x, y), &((zx, zy), d)) in sites.iter().zip(&matches) {
            for j in 0..n {
                for i in 0..n {
                    let (px, py) = if torus {
                        ((x + i) % w, (y + j) % h)
                    } else if x + i < w && y + j < h {
                        (x + i, y + j)
                    } else {
                        continue;
                    };
                    let p = py * w + px;
                    if d < best[p] {
                        best[p] = d;
                        next.data[p * ch..(p + 1) * ch]
                            .copy_from_slice(level.ex.pixel(zx + i, zy + j));
                    }
                }
            }
        }
        if let Some(c) = &self.control {
            impose(&mut next, c);
        }
        next
    }

    /// One EM iteration at one level: returns the new output.
    fn iterate(&self, out: &Image, level: &Level, torus: bool) -> Image {
        let n = level.n;
        let (w, h, ch) = (out.width, out.height, out.channels);
        let (sites, matches) = e_step(out, level, torus);
        // M-step: robust weighted mean of the proposals (in site order: deterministic).
        let mut sum = vec![0.0f64; w * h * ch];
        let mut weight = vec![0.0f64; w * h];
        for (&(x, y), &((zx, zy), d)) in sites.iter().zip(&matches) {
            let wgt = (d + 1e-3).powf(ROBUST - 2.0);
            for j in 0..n {
                for i in 0..n {
                    let (px, py) = if torus {
                        ((x + i) % w, (y + j) % h)
                    } else if x + i < w && y + j < h {
                        (x + i, y + j)
                    } else {
                        continue;
                    };
                    let p = py * w + px;
                    weight[p] += wgt;
                    let e = level.ex.pixel(zx + i, zy + j);
                    for c in 0..ch {
                        sum[p * ch + c] += wgt * e[c] as f64;
                    }
                }
            }
        }
        let mut next = out.clone();
        for p in 0..w * h {
            if weight[p] > 0.0 {
                for c in 0..ch {
                    next.data[p * ch + c] = (sum[p * ch + c] / weight[p]) as f32;
                }
            }
        }
        match_histograms(&mut next, level.ex);
        if let Some(c) = &self.control {
            impose(&mut next, c);
        }
        next
    }
}

impl Synthesizer for Optimize {
    fn name(&self) -> &'static str {
        "optimize"
    }

    fn synthesize(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Image> {
        if w == 0 || h == 0 {
            return Err(Error::Param(format!(
                "output size {w}x{h}: each side must be at least 1"
            )));
        }
        if self.iterations == 0 || self.levels == 0 {
            return Err(Error::Param(
                "iterations and levels must be at least 1".into(),
            ));
        }
        if ex.width < 2 * SAMPLES || ex.height < 2 * SAMPLES {
            return Err(Error::Param(format!(
                "the {}x{} exemplar is too small: optimize needs at least {s}x{s}",
                ex.width,
                ex.height,
                s = 2 * SAMPLES
            )));
        }
        if let Some(c) = &self.control {
            if c.channels >= ex.channels {
                return Err(Error::Param(format!(
                    "a {}-channel control map needs an exemplar with more channels than it (has {})",
                    c.channels, ex.channels
                )));
            }
        }
        if w < SAMPLES || h < SAMPLES {
            return Err(Error::Param(format!(
                "output {w}x{h}: optimize needs at least {SAMPLES}x{SAMPLES}"
            )));
        }
        // The pyramid, finest first, while the exemplar keeps 16 pixels a side.
        let mut exs = vec![ex.clone()];
        let mut sizes = vec![(w, h)];
        while exs.len() < self.levels {
            let (e, (ow, oh)) = (exs.last().unwrap(), *sizes.last().unwrap());
            if e.width / 2 < 2 * SAMPLES || e.height / 2 < 2 * SAMPLES || ow / 2 < SAMPLES {
                break;
            }
            exs.push(e.gaussian_half());
            sizes.push((ow.div_ceil(2), oh.div_ceil(2)));
        }
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(o.seed);
        let coarsest = exs.last().unwrap();
        let (cw, chh) = *sizes.last().unwrap();
        let mut out = Image::new(cw, chh, ex.channels);
        for p in out.data.chunks_exact_mut(ex.channels) {
            let (x, y) = (
                rng.gen_range(0..coarsest.width),
                rng.gen_range(0..coarsest.height),
            );
            p.copy_from_slice(coarsest.pixel(x, y));
        }
        if let Some(c) = &self.control {
            impose(&mut out, c);
        }
        let plan: Vec<(usize, usize)> = (0..exs.len())
            .rev()
            .flat_map(|l| {
                let (e, (ow, oh)) = (&exs[l], sizes[l]);
                [32usize, 16, 8]
                    .into_iter()
                    .filter(move |&n| n <= e.width.min(e.height) / 2 && n <= ow.min(oh))
                    .map(move |n| (l, n))
            })
            .collect();
        let total = (plan.len() * self.iterations) as f32;
        let mut done = 0;
        let mut current = exs.len() - 1;
        let mut last = None;
        for (l, n) in plan {
            if l != current {
                out = out.resized(sizes[l].0, sizes[l].1);
                if let Some(c) = &self.control {
                    impose(&mut out, c);
                }
                current = l;
            }
            let level = Level::new(&exs[l], n);
            for _ in 0..self.iterations {
                out = self.iterate(&out, &level, o.tileable);
                done += 1;
                o.report(done as f32 / total);
            }
            last = Some(level);
        }
        if current != 0 {
            out = out.resized(w, h);
        } else if let Some(level) = &last {
            for _ in 0..self.copy_passes {
                out = self.copy_pass(&out, level, o.tileable);
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_matching_takes_the_exemplar_values() {
        let ex = Image {
            width: 4,
            height: 1,
            channels: 1,
            data: vec![0.1, 0.2, 0.3, 0.4],
        };
        let mut img = Image {
            width: 4,
            height: 1,
            channels: 1,
            data: vec![9.0, -1.0, 5.0, 0.0],
        };
        match_histograms(&mut img, &ex);
        assert_eq!(img.data, vec![0.4, 0.1, 0.3, 0.2]);
    }

    #[test]
    fn neighbourhoods_sample_on_an_eight_by_eight_grid() {
        let mut img = Image::new(32, 32, 1);
        for (i, v) in img.data.iter_mut().enumerate() {
            *v = i as f32;
        }
        let v = neighbourhood(&img, 2, 3, 16, false);
        assert_eq!(v.len(), 64);
        // Sample (1, 2) of a stride-2 grid from (2, 3): pixel (4, 7).
        assert_eq!(v[2 * 8 + 1], (7 * 32 + 4) as f32);
        // On a torus the grid wraps.
        let t = neighbourhood(&img, 30, 0, 16, true);
        assert_eq!(t[1], 0.0);
    }
}
