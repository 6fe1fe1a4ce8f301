//! Graphcut textures (Kwatra et al. 2003): patches of the exemplar are laid over the output and
//! each keeps the region that a minimum cut chooses, the cut minimising the gradient-normalised
//! seam cost ([`crate::seam`]) by max-flow ([`crate::maxflow`]). Pixels already cut from
//! different patches keep their seam as a seam node, so a later patch can replace the old
//! seam (paying for its part of it) or leave it. After the output is covered, refinement
//! passes place patches over the windows of highest seam cost, keeping a placement only if it
//! lowers the seams it touches.
//!
//! Parameters: `placement` — `random` (a random block of the exemplar), `entire` (the whole
//! exemplar, at the output translation whose overlap matches best) or `sub-patch` (a block of
//! the exemplar whose content matches best the output region it will cover); matching draws
//! translation t with probability ∝ exp(−C(t) / (k σ²)), C the mean squared difference over
//! the overlap and σ² the exemplar's variance; `patch` — the block side for `random` and
//! `sub-patch` (default: a third of the exemplar's smaller side; `entire` always uses the
//! whole exemplar); `k` (default 0.01; smaller is greedier); `refine` — refinement passes
//! (default: as many as patches fit in the output). While filling, each patch covers the first
//! uncovered pixel in scan order, which it holds a quarter patch in from its top-left corner
//! (`random`, `sub-patch`) or anywhere in its top-left quadrant (`entire`). With `tileable`
//! the output is a torus; it must be larger than the patch.

mod canvas;
pub mod seam;

use crate::graphcut::seam::SeamCost;
use crate::masked_ssd::{smooth_size, Correlator, Overlay};
use crate::{Error, Image, Options, Result, Synthesizer};
use canvas::{Canvas, Placed, UNFILLED};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// How graphcut chooses each new patch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Placement {
    /// A random block of the exemplar.
    Random,
    /// The whole exemplar, at a translation matched against the output.
    Entire,
    /// A block of the exemplar matched against the output region it covers.
    #[default]
    SubPatch,
}

impl std::str::FromStr for Placement {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "random" => Ok(Placement::Random),
            "entire" => Ok(Placement::Entire),
            "sub-patch" => Ok(Placement::SubPatch),
            _ => Err(format!(
                "unknown placement `{s}`, expected random, entire or sub-patch"
            )),
        }
    }
}

impl std::fmt::Display for Placement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Placement::Random => "random",
            Placement::Entire => "entire",
            Placement::SubPatch => "sub-patch",
        })
    }
}

/// Graphcut textures' parameters.
#[derive(Clone, Copy, Debug)]
pub struct Graphcut {
    /// How each patch is chosen.
    pub placement: Placement,
    /// Block side for `random` and `sub-patch` (`None`: a third of the exemplar's smaller side).
    pub patch: Option<usize>,
    /// Matching temperature: translations are drawn ∝ exp(−C / (k σ²)).
    pub k: f32,
    /// Refinement passes after the output is covered (`None`: as many as patches fit in it).
    pub refine: Option<usize>,
}

impl Default for Graphcut {
    fn default() -> Self {
        Graphcut {
            placement: Placement::default(),
            patch: None,
            k: 0.01,
            refine: None,
        }
    }
}

impl Graphcut {
    /// Graphcut from parameters `placement`, `patch`, `k` and `refine` (defaults: [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Graphcut {
            placement: p.parse("placement", d.placement)?,
            patch: p.opt_usize("patch")?.or(d.patch),
            k: p.f32("k", d.k)?,
            refine: p.opt_usize("refine")?.or(d.refine),
        })
    }
}

/// σ² of the matching temperature: the exemplar's variance, averaged over its channels.
pub(crate) fn mean_variance(ex: &Image) -> f64 {
    let n = (ex.width * ex.height) as f64;
    (0..ex.channels)
        .map(|c| {
            let v = ex.plane(c);
            let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n;
            v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n
        })
        .sum::<f64>()
        / ex.channels as f64
}

/// Draws one of `cands` (cost, value) with probability ∝ exp(−(cost − min) / temperature).
pub(crate) fn draw<T: Copy>(cands: &[(f64, T)], temperature: f64, rng: &mut Pcg64Mcg) -> T {
    let min = cands.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let weights: Vec<f64> = cands
        .iter()
        .map(|c| (-(c.0 - min) / temperature.max(1e-30)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    let mut u = rng.gen::<f64>() * total;
    for (w, c) in weights.iter().zip(cands) {
        if u < *w {
            return c.1;
        }
        u -= w;
    }
    cands[cands.len() - 1].1
}

/// Sliding sums of `map` over every `rw` × `rh` window; entry `y * nx + x` for the window at
/// (x, y), with nx = w on a torus (windows wrap) and w − rw + 1 otherwise.
fn window_sums(map: &[f64], w: usize, h: usize, rw: usize, rh: usize, torus: bool) -> Vec<f64> {
    let (nx, ny) = if torus {
        (w, h)
    } else {
        (w - rw + 1, h - rh + 1)
    };
    // Running sums along rows, then along columns (each window adds one value and drops one).
    let slide = |get: &dyn Fn(usize) -> f64, len: usize, r: usize, n: usize| -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        let mut acc: f64 = (0..r).map(|i| get(i % len)).sum();
        for x in 0..n {
            out.push(acc);
            acc += get((x + r) % len) - get(x);
        }
        out
    };
    let mut rows = vec![0.0; nx * h];
    for y in 0..h {
        let r = slide(&|x| map[y * w + x], w, rw, nx);
        rows[y * nx..(y + 1) * nx].copy_from_slice(&r);
    }
    let mut out = vec![0.0; nx * ny];
    for x in 0..nx {
        let c = slide(&|y| rows[y * nx + x], h, rh, ny);
        for (y, v) in c.into_iter().enumerate() {
            out[y * nx + x] = v;
        }
    }
    out
}

impl Graphcut {
    fn patch_side(&self, ex: &Image) -> usize {
        self.patch.unwrap_or((ex.width.min(ex.height) / 3).max(2))
    }

    fn check(&self, ex: &Image, w: usize, h: usize, tileable: bool) -> Result<()> {
        if w == 0 || h == 0 {
            return Err(Error::Param(format!(
                "output size {w}x{h}: each side must be at least 1"
            )));
        }
        if !(self.k > 0.0 && self.k.is_finite()) {
            return Err(Error::Param(format!("k {} must be > 0", self.k)));
        }
        let (pw, ph) = match self.placement {
            Placement::Entire => {
                if self.patch.is_some() {
                    return Err(Error::Param(
                        "placement entire uses the whole exemplar: drop --patch".into(),
                    ));
                }
                (ex.width, ex.height)
            }
            _ => {
                let b = self.patch_side(ex);
                if b < 2 || b > ex.width || b > ex.height {
                    return Err(Error::Param(format!(
                        "patch {b} must be at least 2 and fit in the {}x{} exemplar",
                        ex.width, ex.height
                    )));
                }
                (b, b)
            }
        };
        if tileable && (w <= pw || h <= ph) {
            return Err(Error::Param(format!(
                "a tileable {w}x{h} output must be larger than the {pw}x{ph} patch"
            )));
        }
        Ok(())
    }
}

impl Synthesizer for Graphcut {
    fn name(&self) -> &'static str {
        "graphcut"
    }

    fn synthesize(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Image> {
        Ok(self.synthesize_with_sources(ex, w, h, o)?.0)
    }

    fn sources(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Vec<[i32; 2]>> {
        Ok(self.synthesize_with_sources(ex, w, h, o)?.1)
    }
}

impl Graphcut {
    /// [`Synthesizer::synthesize`], also returning the exemplar pixel (x, y) each output pixel
    /// copies: where neighbours' sources are not adjacent lies a seam
    /// ([`crate::metrics::seam_energy_of_sources`]).
    pub fn synthesize_with_sources(
        &self,
        ex: &Image,
        w: usize,
        h: usize,
        o: &Options,
    ) -> Result<(Image, Vec<[i32; 2]>)> {
        self.check(ex, w, h, o.tileable)?;
        let mut run = Run::new(self, ex, w, h, o);
        run.fill();
        run.refine();
        Ok((run.canvas.img, run.canvas.src))
    }
}

/// One synthesis: the canvas, the matchers and the random stream.
struct Run<'a> {
    gc: &'a Graphcut,
    ex: &'a Image,
    o: &'a Options<'a>,
    canvas: Canvas,
    cost: SeamCost<'a>,
    rng: Pcg64Mcg,
    /// Sub-patch matching's exemplar spectra.
    correlator: Option<Correlator>,
    /// Entire-patch matching's exemplar spectra, and its circular domain.
    overlay: Option<(Overlay, usize, usize)>,
    temperature: f64,
    /// Block side (random, sub-patch), clipped to the output.
    bw: usize,
    bh: usize,
}

impl<'a> Run<'a> {
    fn new(gc: &'a Graphcut, ex: &'a Image, w: usize, h: usize, o: &'a Options<'a>) -> Self {
        let ch = ex.channels;
        let variance = mean_variance(ex);
        let b = gc.patch_side(ex);
        let (correlator, overlay) = match gc.placement {
            Placement::SubPatch => (
                Some(Correlator::new(&ex.data, ex.width, ex.height, ch)),
                None,
            ),
            Placement::Entire => {
                let (dw, dh) = if o.tileable {
                    (w, h)
                } else {
                    (smooth_size(w + ex.width), smooth_size(h + ex.height))
                };
                let ov = Overlay::new(&ex.data, ex.width, ex.height, ch, dw, dh);
                (None, Some((ov, dw, dh)))
            }
            Placement::Random => (None, None),
        };
        Run {
            gc,
            ex,
            o,
            canvas: Canvas::new(w, h, ch, o.tileable),
            cost: SeamCost::new(ex),
            rng: Pcg64Mcg::seed_from_u64(o.seed),
            correlator,
            overlay,
            temperature: gc.k as f64 * variance.max(1e-12),
            bw: if o.tileable { b } else { b.min(w) },
            bh: if o.tileable { b } else { b.min(h) },
        }
    }

    /// Covers the output: each patch over the first uncovered pixel in scan order.
    fn fill(&mut self) {
        let total = (self.canvas.w * self.canvas.h) as f32;
        let mut first = 0;
        while let Some(p) = (first..self.canvas.src.len()).find(|&p| !self.canvas.filled(p)) {
            first = p;
            let (px, py) = ((p % self.canvas.w) as i64, (p / self.canvas.w) as i64);
            let b = match self.gc.placement {
                Placement::Entire => {
                    let (qw, qh) = ((self.ex.width / 2).max(1), (self.ex.height / 2).max(1));
                    let ts: Vec<(i64, i64)> = (0..qh as i64)
                        .flat_map(|dy| (0..qw as i64).map(move |dx| (px - dx, py - dy)))
                        .collect();
                    self.entire(&ts)
                }
                _ => {
                    let (x0, y0) = (self.origin(px, self.bw, 0), self.origin(py, self.bh, 1));
                    self.block(x0, y0)
                }
            };
            self.canvas.place(self.ex, &self.cost, &b, &[]);
            let done = self.canvas.src.iter().filter(|s| **s != UNFILLED).count();
            self.o.report(0.6 * done as f32 / total);
        }
    }

    /// The box origin along an axis that holds coordinate `c` a quarter box in.
    fn origin(&self, c: i64, side: usize, axis: usize) -> usize {
        let len = if axis == 0 {
            self.canvas.w
        } else {
            self.canvas.h
        } as i64;
        let o = c - side as i64 / 4;
        if self.canvas.torus {
            o.rem_euclid(len) as usize
        } else {
            o.clamp(0, len - side as i64) as usize
        }
    }

    /// A block for the box at (x0, y0): random, or matched against what is under it.
    fn block(&mut self, x0: usize, y0: usize) -> Placed {
        let (bw, bh, ex) = (self.bw, self.bh, self.ex);
        let (nx, ny) = (ex.width - bw + 1, ex.height - bh + 1);
        let mut b = Placed {
            x0,
            y0,
            bw,
            bh,
            sx: 0,
            sy: 0,
        };
        let pixels = self.canvas.box_pixels(&b);
        let mask: Vec<f32> = pixels
            .iter()
            .map(|&p| self.canvas.filled(p) as u8 as f32)
            .collect();
        let n: f32 = mask.iter().sum();
        let (sx, sy) = match &self.correlator {
            Some(corr) if n > 0.0 => {
                let ch = ex.channels;
                let tpl: Vec<f32> = pixels
                    .iter()
                    .flat_map(|&p| {
                        let (x, y) = (p % self.canvas.w, p / self.canvas.w);
                        self.canvas.img.pixel(x, y).to_vec()
                    })
                    .collect();
                let ssd = corr.ssd(&tpl, &mask, bw, bh);
                let norm = 1.0 / (n as f64 * ch as f64);
                let cands: Vec<(f64, (usize, usize))> = (0..ny)
                    .flat_map(|y| (0..nx).map(move |x| (x, y)))
                    .map(|(x, y)| (ssd[y * ex.width + x] * norm, (x, y)))
                    .collect();
                draw(&cands, self.temperature, &mut self.rng)
            }
            _ => (self.rng.gen_range(0..nx), self.rng.gen_range(0..ny)),
        };
        (b.sx, b.sy) = (sx as i32, sy as i32);
        b
    }

    /// The whole exemplar at one of the output translations `ts` (its top-left corner), drawn
    /// by how well it matches the output under it.
    fn entire(&mut self, ts: &[(i64, i64)]) -> Placed {
        let (ov, dw, dh) = self
            .overlay
            .as_ref()
            .expect("entire placement has its overlay");
        let (dw, dh) = (*dw, *dh);
        let (w, h, ch) = (self.canvas.w, self.canvas.h, self.ex.channels);
        let mut canvas = vec![0.0f32; dw * dh * ch];
        let mut mask = vec![0.0f32; dw * dh];
        for y in 0..h {
            for x in 0..w {
                let p = y * w + x;
                if self.canvas.filled(p) {
                    mask[y * dw + x] = 1.0;
                    let src = self.canvas.img.pixel(x, y);
                    canvas[(y * dw + x) * ch..(y * dw + x + 1) * ch].copy_from_slice(src);
                }
            }
        }
        let (ssd, n) = ov.costs(&canvas, &mask);
        let at = |t: (i64, i64)| {
            t.1.rem_euclid(dh as i64) as usize * dw + t.0.rem_euclid(dw as i64) as usize
        };
        let most = ts.iter().map(|&t| n[at(t)]).fold(0.0, f64::max);
        let t = if most == 0.0 {
            ts[self.rng.gen_range(0..ts.len())]
        } else {
            let cands: Vec<(f64, (i64, i64))> = ts
                .iter()
                .filter(|&&t| n[at(t)] >= 0.25 * most)
                .map(|&t| (ssd[at(t)] / (n[at(t)] * ch as f64), t))
                .collect();
            draw(&cands, self.temperature, &mut self.rng)
        };
        let (ew, eh) = (self.ex.width as i64, self.ex.height as i64);
        if self.canvas.torus {
            return Placed {
                x0: t.0.rem_euclid(w as i64) as usize,
                y0: t.1.rem_euclid(h as i64) as usize,
                bw: ew as usize,
                bh: eh as usize,
                sx: 0,
                sy: 0,
            };
        }
        // Clip the exemplar's footprint to the output.
        let (x0, y0) = (t.0.max(0), t.1.max(0));
        let (x1, y1) = ((t.0 + ew).min(w as i64), (t.1 + eh).min(h as i64));
        Placed {
            x0: x0 as usize,
            y0: y0 as usize,
            bw: (x1 - x0) as usize,
            bh: (y1 - y0) as usize,
            sx: (x0 - t.0) as i32,
            sy: (y0 - t.1) as i32,
        }
    }

    /// Refinement: patches over the windows of highest seam cost, each kept only if it lowers
    /// the seams it touches.
    fn refine(&mut self) {
        let (w, h) = (self.canvas.w, self.canvas.h);
        let (rw, rh) = match self.gc.placement {
            Placement::Entire => (
                (self.ex.width / 2).clamp(1, w),
                (self.ex.height / 2).clamp(1, h),
            ),
            _ => (self.bw, self.bh),
        };
        let passes = self
            .gc
            .refine
            .unwrap_or((w * h).div_ceil(self.bw * self.bh));
        // Windows already refined are not chosen again.
        let mut alive = vec![1.0f64; w * h];
        // Per pixel, the seam cost to its right and lower neighbours.
        let seam_at = |c: &Canvas, cost: &SeamCost, p: usize| -> f64 {
            [[1, 0], [0, 1]]
                .iter()
                .filter_map(|&d| c.step(p, d).map(|q| c.seam(cost, p, q, d)))
                .sum()
        };
        let mut map: Vec<f64> = (0..w * h)
            .map(|p| seam_at(&self.canvas, &self.cost, p))
            .collect();
        for pass in 0..passes {
            let live: Vec<f64> = map.iter().zip(&alive).map(|(s, a)| s * a).collect();
            let sums = window_sums(&live, w, h, rw, rh, self.canvas.torus);
            let nx = if self.canvas.torus { w } else { w - rw + 1 };
            let (best, worst) =
                sums.iter().enumerate().fold(
                    (0, 0.0),
                    |acc, (i, &s)| if s > acc.1 { (i, s) } else { acc },
                );
            if worst <= 0.0 {
                break;
            }
            let (wx, wy) = (best % nx, best / nx);
            let (b, forced) = match self.gc.placement {
                Placement::Entire => {
                    // Translations that put the window inside the exemplar.
                    let (ew, eh) = (self.ex.width as i64, self.ex.height as i64);
                    let (mx, my) = (ew - rw as i64, eh - rh as i64);
                    let ts: Vec<(i64, i64)> = (0..=my)
                        .flat_map(|dy| (0..=mx).map(move |dx| (dx, dy)))
                        .map(|(dx, dy)| (wx as i64 - dx, wy as i64 - dy))
                        .collect();
                    let b = self.entire(&ts);
                    let forced = self.window_in_box(&b, wx, wy, rw, rh);
                    (b, forced)
                }
                _ => {
                    let b = self.block(wx, wy);
                    let (qw, qh) = (rw / 4, rh / 4);
                    let forced = (qh..rh - qh)
                        .flat_map(|j| (qw..rw - qw).map(move |i| j * rw + i))
                        .collect();
                    (b, forced)
                }
            };
            self.try_place(&b, &forced);
            for p in self.canvas.box_pixels(&b) {
                for d in [[0, 0], [-1, 0], [0, -1]] {
                    if let Some(q) = self.canvas.step(p, d) {
                        map[q] = seam_at(&self.canvas, &self.cost, q);
                    }
                }
            }
            for j in 0..rh {
                for i in 0..rw {
                    alive[((wy + j) % h) * w + (wx + i) % w] = 0.0;
                }
            }
            self.o.report(0.6 + 0.4 * (pass + 1) as f32 / passes as f32);
        }
    }

    /// Box indices of the window's pixels, for a box that contains it.
    fn window_in_box(&self, b: &Placed, wx: usize, wy: usize, rw: usize, rh: usize) -> Vec<usize> {
        let (w, h) = (self.canvas.w, self.canvas.h);
        (0..rh)
            .flat_map(|j| (0..rw).map(move |i| (i, j)))
            .filter_map(|(i, j)| {
                let bi = ((wx + i) + w - b.x0) % w;
                let bj = ((wy + j) + h - b.y0) % h;
                (bi < b.bw && bj < b.bh).then_some(bj * b.bw + bi)
            })
            .collect()
    }

    /// Places a refinement patch, and undoes it unless the seams it touches got cheaper.
    fn try_place(&mut self, b: &Placed, forced: &[usize]) {
        let pixels = self.canvas.box_pixels(b);
        let ch = self.ex.channels;
        let before = self.canvas.seams_around(&self.cost, &pixels);
        let saved: Vec<([i32; 2], Vec<f32>)> = pixels
            .iter()
            .map(|&p| {
                let i = p * ch;
                (self.canvas.src[p], self.canvas.img.data[i..i + ch].to_vec())
            })
            .collect();
        self.canvas.place(self.ex, &self.cost, b, forced);
        let after = self.canvas.seams_around(&self.cost, &pixels);
        if after >= before {
            for (&p, (s, v)) in pixels.iter().zip(saved) {
                self.canvas.src[p] = s;
                self.canvas.img.data[p * ch..(p + 1) * ch].copy_from_slice(&v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_sums_wrap_on_a_torus() {
        let map: Vec<f64> = (0..12).map(|v| v as f64).collect(); // 4 × 3
        let s = window_sums(&map, 4, 3, 2, 2, true);
        // Window at (3, 2) wraps to pixels (3,2) (0,2) (3,0) (0,0): 11 + 8 + 3 + 0.
        assert_eq!(s[2 * 4 + 3], 22.0);
        let c = window_sums(&map, 4, 3, 2, 2, false);
        assert_eq!(c.len(), 3 * 2);
        assert_eq!(c[0], 0.0 + 1.0 + 4.0 + 5.0);
    }
}
