//! Non-parametric pixel synthesis, one output pixel at a time, in two orders:
//!
//! - `scan` (default) — Wei & Levoy 2000: a pyramid of `levels`, each level synthesized in
//!   scan order; a pixel's neighbourhood is its causal L-shaped `window` × `window` half
//!   (the pixels above it and to its left, already synthesized) plus the 3 × 3 block under it at
//!   the coarser level; its match is the exemplar pixel of nearest neighbourhood, found by
//!   [`crate::nearest`] (PCA + kd-tree, exact re-ranking) — or, when it is within
//!   (1 + `coherence`) of that distance, the best of Ashikhmin's coherent candidates (each
//!   synthesized neighbour's source shifted back by its offset), which continue the patches
//!   already laid. Toroidal neighbourhoods; with `tileable` the first rows and columns are
//!   synthesized again once the rest exists, so the wrap is continued too.
//! - `grow` — Efros & Leung 1999: from a 3 × 3 seed, the unfilled pixels with the most
//!   synthesized neighbours first; the neighbourhood is the `window`² square of whatever is
//!   synthesized, weighted by a Gaussian (σ = window / 6.4); the SSD against every exemplar
//!   position comes from masked FFT correlation ([`crate::masked_ssd`]), and the pixel copies one of
//!   the positions within (1 + 0.1) of the best at random. One correlation per pixel: meant for
//!   small outputs, as in the paper.

use crate::masked_ssd::Correlator;
use crate::nearest::{distance2, Index};
use crate::{Error, Image, Options, Result, Synthesizer};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// The order pixels are synthesized in, and the method that goes with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Order {
    /// Wei & Levoy 2000: scan order, causal neighbourhoods, multiresolution, tree search.
    #[default]
    Scan,
    /// Efros & Leung 1999: growing outward with variable neighbourhoods.
    Grow,
}

impl std::str::FromStr for Order {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "scan" => Ok(Order::Scan),
            "grow" => Ok(Order::Grow),
            _ => Err(format!("unknown order `{s}`, expected scan or grow")),
        }
    }
}

impl std::fmt::Display for Order {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Order::Scan => "scan",
            Order::Grow => "grow",
        })
    }
}

/// Pixel synthesis parameters.
#[derive(Clone, Copy, Debug)]
pub struct Pixel {
    /// Synthesis order (and method).
    pub order: Order,
    /// Neighbourhood side in pixels (odd).
    pub window: usize,
    /// Pyramid levels (`scan`).
    pub levels: usize,
    /// Ashikhmin candidates win when within (1 + coherence) of the tree's best (`scan`).
    pub coherence: f32,
}

impl Default for Pixel {
    fn default() -> Self {
        Pixel {
            order: Order::Scan,
            window: 7,
            levels: 3,
            coherence: 0.5,
        }
    }
}

impl Pixel {
    /// Pixel synthesis from parameters `order`, `window`, `levels` and `coherence` (defaults:
    /// [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Pixel {
            order: p.parse("order", d.order)?,
            window: p.usize("window", d.window)?,
            levels: p.usize("levels", d.levels)?,
            coherence: p.f32("coherence", d.coherence)?,
        })
    }
}

/// Causal offsets of a `window`-wide neighbourhood: the rows above and the pixels to the left.
fn causal(window: usize) -> Vec<[i32; 2]> {
    let r = (window / 2) as i32;
    (-r..=0)
        .flat_map(|dy| (-r..=r).map(move |dx| [dx, dy]))
        .filter(|&[dx, dy]| dy < 0 || dx < 0)
        .collect()
}

/// One pyramid level's images: exemplar and output, each with its coarser parent.
struct Pyramid<'a> {
    ex: &'a Image,
    ex_parent: Option<&'a Image>,
    offsets: &'a [[i32; 2]],
}

impl Pyramid<'_> {
    /// The neighbourhood vector of pixel (x, y) of `img` (wrapping if `torus`, else clamped),
    /// with the parent block of `parent`.
    fn vector(&self, img: &Image, parent: Option<&Image>, x: i64, y: i64, torus: bool) -> Vec<f32> {
        let at = |im: &Image, px: i64, py: i64| -> Vec<f32> {
            let (w, h) = (im.width as i64, im.height as i64);
            let (qx, qy) = if torus {
                (px.rem_euclid(w), py.rem_euclid(h))
            } else {
                (px.clamp(0, w - 1), py.clamp(0, h - 1))
            };
            im.pixel(qx as usize, qy as usize).to_vec()
        };
        let mut v = Vec::new();
        for d in self.offsets {
            v.extend(at(img, x + d[0] as i64, y + d[1] as i64));
        }
        if let Some(p) = parent {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    v.extend(at(p, x / 2 + dx, y / 2 + dy));
                }
            }
        }
        v
    }
}

impl Pixel {
    fn check(&self, ex: &Image, w: usize, h: usize) -> Result<()> {
        if w == 0 || h == 0 {
            return Err(Error::Param(format!(
                "output size {w}x{h}: each side must be at least 1"
            )));
        }
        if self.window < 3 || self.window.is_multiple_of(2) {
            return Err(Error::Param(format!(
                "window {} must be odd and at least 3",
                self.window
            )));
        }
        if self.window > ex.width || self.window > ex.height {
            return Err(Error::Param(format!(
                "window {} must fit in the {}x{} exemplar",
                self.window, ex.width, ex.height
            )));
        }
        if self.levels == 0 {
            return Err(Error::Param("levels must be at least 1".into()));
        }
        if !(self.coherence >= 0.0 && self.coherence.is_finite()) {
            return Err(Error::Param(format!(
                "coherence {} must be ≥ 0",
                self.coherence
            )));
        }
        Ok(())
    }

    /// Wei & Levoy with Ashikhmin candidates.
    fn scan(&self, ex: &Image, w: usize, h: usize, o: &Options) -> (Image, Vec<[i32; 2]>) {
        let r = self.window / 2;
        let mut exs = vec![ex.clone()];
        let mut sizes = vec![(w, h)];
        while exs.len() < self.levels {
            let e = exs.last().unwrap();
            let (ow, oh) = *sizes.last().unwrap();
            if e.width / 2 < 2 * self.window || e.height / 2 < 2 * self.window || ow < 4 || oh < 4 {
                break;
            }
            exs.push(e.gaussian_half());
            sizes.push((ow.div_ceil(2), oh.div_ceil(2)));
        }
        let offsets = causal(self.window);
        let mut rng = Pcg64Mcg::seed_from_u64(o.seed);
        let mut outs: Vec<Image> = Vec::new();
        let mut sources = Vec::new();
        let levels = exs.len();
        let total: usize = sizes.iter().map(|(a, b)| a * b).sum();
        let mut done = 0usize;
        for l in (0..levels).rev() {
            let (ow, oh) = sizes[l];
            let e = &exs[l];
            // Start from exemplar pixels at random: what toroidal neighbourhoods see before
            // their pixels are synthesized.
            let mut out = Image::new(ow, oh, ex.channels);
            for p in out.data.chunks_exact_mut(ex.channels) {
                let (x, y) = (rng.gen_range(0..e.width), rng.gen_range(0..e.height));
                p.copy_from_slice(e.pixel(x, y));
            }
            let parent_out = outs.last();
            let pyr = Pyramid {
                ex: e,
                ex_parent: exs.get(l + 1),
                offsets: &offsets,
            };
            // Exemplar pixels whose causal window fits: x in r..w−r, y in r..h.
            let (vx, vy) = (e.width - 2 * r, e.height - r);
            let site = |i: usize| ((i % vx + r) as i64, (i / vx + r) as i64);
            let ex_vec = |i: usize| {
                let (x, y) = site(i);
                pyr.vector(pyr.ex, pyr.ex_parent, x, y, false)
            };
            let index = Index::build(vx * vy, ex_vec);
            let valid = |s: [i64; 2]| {
                (r as i64..(e.width - r) as i64).contains(&s[0])
                    && (r as i64..e.height as i64).contains(&s[1])
            };
            let mut src = vec![[-1i64; 2]; ow * oh];
            let visit = |out: &mut Image, src: &mut Vec<[i64; 2]>, x: usize, y: usize| {
                let q = pyr.vector(out, parent_out, x as i64, y as i64, true);
                let (best, d_tree) = index.nearest(&q, |i| distance2(&q, &ex_vec(i)));
                let (tx, ty) = site(best);
                let mut pick = ([tx, ty], d_tree);
                // Ashikhmin: continue each synthesized neighbour's patch.
                let mut cands: Vec<[i64; 2]> = offsets
                    .iter()
                    .filter_map(|d| {
                        let qx = (x as i64 + d[0] as i64).rem_euclid(ow as i64) as usize;
                        let qy = (y as i64 + d[1] as i64).rem_euclid(oh as i64) as usize;
                        let s = src[qy * ow + qx];
                        (s[0] >= 0).then(|| [s[0] - d[0] as i64, s[1] - d[1] as i64])
                    })
                    .filter(|&s| valid(s))
                    .collect();
                cands.sort_unstable();
                cands.dedup();
                let limit = d_tree * (1.0 + self.coherence as f64).powi(2);
                let coherent = cands
                    .iter()
                    .map(|&s| {
                        (
                            s,
                            distance2(&q, &pyr.vector(e, pyr.ex_parent, s[0], s[1], false)),
                        )
                    })
                    .fold(None, |b: Option<([i64; 2], f64)>, c| match b {
                        Some(b) if b.1 <= c.1 => Some(b),
                        _ => Some(c),
                    });
                if let Some(c) = coherent.filter(|c| c.1 <= limit) {
                    pick = c;
                }
                let s = pick.0;
                src[y * ow + x] = s;
                out.pixel_mut(x, y)
                    .copy_from_slice(e.pixel(s[0] as usize, s[1] as usize));
            };
            for y in 0..oh {
                for x in 0..ow {
                    visit(&mut out, &mut src, x, y);
                }
                done += ow;
                o.report(done as f32 / total as f32);
            }
            if o.tileable {
                // Again, now that what the wrapped neighbourhoods see is synthesized.
                for y in 0..oh {
                    for x in 0..ow {
                        if y < r || x < r {
                            visit(&mut out, &mut src, x, y);
                        }
                    }
                }
            }
            outs.push(out);
            sources = src;
        }
        let sources = sources.iter().map(|s| [s[0] as i32, s[1] as i32]).collect();
        (outs.pop().expect("at least one level"), sources)
    }

    /// Efros & Leung: growing outward from a seed.
    fn grow(&self, ex: &Image, w: usize, h: usize, o: &Options) -> (Image, Vec<[i32; 2]>) {
        let (win, r) = (self.window, self.window as i64 / 2);
        let ch = ex.channels;
        let corr = Correlator::new(&ex.data, ex.width, ex.height, ch);
        let mut rng = Pcg64Mcg::seed_from_u64(o.seed);
        let mut out = Image::new(w, h, ch);
        let mut filled = vec![false; w * h];
        let mut src = vec![[0i32; 2]; w * h];
        // The seed: a random 3 × 3 of the exemplar at the centre.
        let (sx, sy) = (
            rng.gen_range(0..ex.width - 2),
            rng.gen_range(0..ex.height - 2),
        );
        for j in 0..3.min(h) {
            for i in 0..3.min(w) {
                let (x, y) = ((w / 2 + i).min(w - 1), (h / 2 + j).min(h - 1));
                out.pixel_mut(x, y)
                    .copy_from_slice(ex.pixel(sx + i, sy + j));
                filled[y * w + x] = true;
            }
        }
        let sigma = win as f64 / 6.4;
        let gauss: Vec<f32> = (0..win * win)
            .map(|k| {
                let (dx, dy) = ((k % win) as f64 - r as f64, (k / win) as f64 - r as f64);
                (-(dx * dx + dy * dy) / (2.0 * sigma * sigma)).exp() as f32
            })
            .collect();
        let at = |x: i64, y: i64| -> Option<usize> {
            if o.tileable {
                Some((y.rem_euclid(h as i64) * w as i64 + x.rem_euclid(w as i64)) as usize)
            } else {
                ((0..w as i64).contains(&x) && (0..h as i64).contains(&y))
                    .then(|| (y * w as i64 + x) as usize)
            }
        };
        let (nx, ny) = (ex.width - win + 1, ex.height - win + 1);
        let total = (w * h) as f32;
        let mut count = filled.iter().filter(|&&f| f).count();
        while count < w * h {
            // The frontier, most-constrained first (ties in scan order).
            let mut frontier: Vec<(usize, usize)> = (0..w * h)
                .filter(|&p| !filled[p])
                .map(|p| {
                    let (x, y) = ((p % w) as i64, (p / w) as i64);
                    let n = (-1..=1)
                        .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                        .filter_map(|(dx, dy)| at(x + dx, y + dy))
                        .filter(|&q| filled[q])
                        .count();
                    (n, p)
                })
                .filter(|&(n, _)| n > 0)
                .collect();
            frontier.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
            for &(_, p) in &frontier {
                let (x, y) = ((p % w) as i64, (p / w) as i64);
                let mut tpl = vec![0.0f32; win * win * ch];
                let mut mask = vec![0.0f32; win * win];
                for k in 0..win * win {
                    let (dx, dy) = ((k % win) as i64 - r, (k / win) as i64 - r);
                    if let Some(q) = at(x + dx, y + dy).filter(|&q| filled[q]) {
                        mask[k] = gauss[k];
                        let (qx, qy) = (q % w, q / w);
                        tpl[k * ch..(k + 1) * ch].copy_from_slice(out.pixel(qx, qy));
                    }
                }
                let ssd = corr.ssd(&tpl, &mask, win, win);
                let best = (0..ny)
                    .flat_map(|j| (0..nx).map(move |i| (i, j)))
                    .map(|(i, j)| ssd[j * ex.width + i])
                    .fold(f64::INFINITY, f64::min);
                let limit = best * 1.1 + 1e-9;
                let cands: Vec<(usize, usize)> = (0..ny)
                    .flat_map(|j| (0..nx).map(move |i| (i, j)))
                    .filter(|&(i, j)| ssd[j * ex.width + i] <= limit)
                    .collect();
                let (cx, cy) = cands[rng.gen_range(0..cands.len())];
                out.pixel_mut(p % w, p / w)
                    .copy_from_slice(ex.pixel(cx + r as usize, cy + r as usize));
                filled[p] = true;
                src[p] = [(cx + r as usize) as i32, (cy + r as usize) as i32];
                count += 1;
            }
            o.report(count as f32 / total);
        }
        (out, src)
    }
}

impl Synthesizer for Pixel {
    fn name(&self) -> &'static str {
        "pixel"
    }

    fn synthesize(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Image> {
        Ok(self.synthesize_with_sources(ex, w, h, o)?.0)
    }

    fn sources(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Vec<[i32; 2]>> {
        Ok(self.synthesize_with_sources(ex, w, h, o)?.1)
    }
}

impl Pixel {
    /// [`Synthesizer::synthesize`], also returning the exemplar pixel (x, y) each output pixel
    /// copies (for [`crate::metrics::seam_energy_of_sources`]).
    pub fn synthesize_with_sources(
        &self,
        ex: &Image,
        w: usize,
        h: usize,
        o: &Options,
    ) -> Result<(Image, Vec<[i32; 2]>)> {
        self.check(ex, w, h)?;
        Ok(match self.order {
            Order::Scan => self.scan(ex, w, h, o),
            Order::Grow => self.grow(ex, w, h, o),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn causal_neighbourhoods_look_back_only() {
        let c = causal(5);
        assert_eq!(c.len(), 12);
        assert!(c.iter().all(|&[dx, dy]| dy < 0 || (dy == 0 && dx < 0)));
    }

    #[test]
    fn a_constant_exemplar_gives_a_constant_output() {
        let ex = Image {
            width: 20,
            height: 20,
            channels: 1,
            data: vec![0.25; 400],
        };
        for order in [Order::Scan, Order::Grow] {
            let p = Pixel {
                order,
                window: 5,
                ..Default::default()
            };
            let out = p.synthesize(&ex, 12, 9, &Options::default()).unwrap();
            assert!(out.data.iter().all(|&v| v == 0.25), "{order:?}");
        }
    }
}
