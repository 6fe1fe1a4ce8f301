//! Image quilting (Efros & Freeman 2001): square blocks of the exemplar laid in raster order,
//! each chosen at random among the candidates whose overlap with what is already laid down
//! differs by at most (1 + tolerance) × the best's sum of squared differences, and joined
//! along the minimum-error boundary cut.
//!
//! Parameters: `patch` (block side, pixels), `overlap` (default patch / 6), `tolerance`
//! (default 0.1). Overlap errors for every candidate at once come from FFT correlation
//! ([`crate::masked_ssd`]). With `tileable` the blocks are laid on a torus: the last column and row
//! also overlap the first, through their own cuts, so the output wraps without a seam.

pub mod cut;

use crate::masked_ssd::Correlator;
use crate::quilt::cut::min_cut;
use crate::{Error, Image, Options, Result, Synthesizer};
use rand::{Rng, SeedableRng};

/// Image quilting's parameters.
#[derive(Clone, Copy, Debug)]
pub struct Quilt {
    /// Block side in pixels.
    pub patch: usize,
    /// Overlap between neighbouring blocks in pixels (`None`: patch / 6, at least 1).
    pub overlap: Option<usize>,
    /// Candidates within (1 + tolerance) × the best overlap error are chosen from uniformly.
    pub tolerance: f32,
}

impl Default for Quilt {
    fn default() -> Self {
        Quilt {
            patch: 32,
            overlap: None,
            tolerance: 0.1,
        }
    }
}

impl Quilt {
    /// Quilting from parameters `patch`, `overlap` and `tolerance` (defaults: [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Quilt {
            patch: p.usize("patch", d.patch)?,
            overlap: p.opt_usize("overlap")?.or(d.overlap),
            tolerance: p.f32("tolerance", d.tolerance)?,
        })
    }
}

/// Block origins along one axis of length `len`, and the canvas length they cover.
fn origins(len: usize, b: usize, ov: usize, tileable: bool) -> Result<(Vec<usize>, usize)> {
    let step = b - ov;
    if tileable {
        // n blocks spaced len / n apart (at most `step`), wrapping round: the canvas is the output.
        let n = len.div_ceil(step).max(2);
        if len < b {
            return Err(Error::Param(format!(
                "a tileable output side ({len}) must be at least the patch ({b})"
            )));
        }
        return Ok(((0..n).map(|k| k * len / n).collect(), len));
    }
    let n = if len <= b {
        1
    } else {
        (len - b).div_ceil(step) + 1
    };
    Ok(((0..n).map(|k| k * step).collect(), (n - 1) * step + b))
}

impl Quilt {
    fn overlap(&self) -> usize {
        self.overlap.unwrap_or((self.patch / 6).max(1))
    }

    fn check(&self, ex: &Image, w: usize, h: usize) -> Result<()> {
        let (b, ov) = (self.patch, self.overlap());
        if w == 0 || h == 0 {
            return Err(Error::Param(format!(
                "output size {w}x{h}: each side must be at least 1"
            )));
        }
        if b < 2 || b > ex.width || b > ex.height {
            return Err(Error::Param(format!(
                "patch {b} must be at least 2 and fit in the {}x{} exemplar",
                ex.width, ex.height
            )));
        }
        if ov == 0 || ov >= b {
            return Err(Error::Param(format!(
                "overlap {ov} must be in 1..{b} (the patch)"
            )));
        }
        if !(self.tolerance >= 0.0 && self.tolerance.is_finite()) {
            return Err(Error::Param(format!(
                "tolerance {} must be ≥ 0",
                self.tolerance
            )));
        }
        Ok(())
    }
}

impl Synthesizer for Quilt {
    fn name(&self) -> &'static str {
        "quilt"
    }

    fn sources(
        &self,
        ex: &Image,
        width: usize,
        height: usize,
        o: &Options,
    ) -> Result<Vec<[i32; 2]>> {
        self.check(ex, width, height)?;
        let corr = Correlator::new(&ex.data, ex.width, ex.height, ex.channels);
        let blocks = Blocks {
            patch: self.patch,
            overlap: self.overlap(),
            tolerance: self.tolerance,
        };
        let mut cost = |_: usize, _: usize, tpl: &[f32], mask: &[f32]| {
            (mask.iter().any(|&m| m > 0.0)).then(|| corr.ssd(tpl, mask, self.patch, self.patch))
        };
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(o.seed);
        blocks.lay(ex, width, height, o.tileable, &mut rng, &mut cost, &|f| {
            o.report(f)
        })
    }

    fn synthesize(&self, ex: &Image, width: usize, height: usize, o: &Options) -> Result<Image> {
        crate::source_map::gather(ex, &self.sources(ex, width, height, o)?, width, height)
    }
}

/// One quilting pass: block side, overlap and tolerance (shared with texture transfer).
pub(crate) struct Blocks {
    pub patch: usize,
    pub overlap: usize,
    pub tolerance: f32,
}

/// A block's candidate costs: given the block's top-left in the output and what is already
/// laid under it (values and a 0/1 mask, block-sized), the error of each exemplar window
/// (entry `y * exemplar width + x`), or `None` when any window will do.
pub(crate) type BlockCost<'a> = dyn FnMut(usize, usize, &[f32], &[f32]) -> Option<Vec<f64>> + 'a;

impl Blocks {
    /// Lays blocks in raster order over a `width` × `height` output (a torus with
    /// `tileable`), each chosen at random within (1 + tolerance) of the cheapest by `cost` and
    /// joined along minimum-error cuts; returns the exemplar pixel (x, y) each output pixel
    /// copies, row-major (read values through [`crate::source_map::gather`]).
    #[allow(clippy::too_many_arguments)]
    pub fn lay(
        &self,
        ex: &Image,
        width: usize,
        height: usize,
        tileable: bool,
        rng: &mut rand_pcg::Pcg64Mcg,
        cost: &mut BlockCost,
        report: &dyn Fn(f32),
    ) -> Result<Vec<[i32; 2]>> {
        let (b, ov, ch) = (self.patch, self.overlap, ex.channels);
        let (xs, cw) = origins(width, b, ov, tileable)?;
        let (ys, chh) = origins(height, b, ov, tileable)?;
        let mut canvas = Image::new(cw, chh, ch);
        let mut filled = vec![false; cw * chh];
        let mut src = vec![[0i32; 2]; cw * chh];
        let (nx, ny) = (ex.width - b + 1, ex.height - b + 1);
        let wrap = |v: usize, n: usize| if tileable { v % n } else { v };
        let total = (xs.len() * ys.len()) as f32;
        let mut tpl = vec![0.0f32; b * b * ch];
        let mut mask = vec![0.0f32; b * b];
        for (by, &y0) in ys.iter().enumerate() {
            for (bx, &x0) in xs.iter().enumerate() {
                // What is already laid under this block.
                for j in 0..b {
                    for i in 0..b {
                        let (cx, cy) = (wrap(x0 + i, cw), wrap(y0 + j, chh));
                        let f = filled[cy * cw + cx];
                        mask[j * b + i] = f as u8 as f32;
                        let dst = &mut tpl[(j * b + i) * ch..(j * b + i + 1) * ch];
                        dst.copy_from_slice(canvas.pixel(cx, cy));
                    }
                }
                let (sx, sy) = if let Some(ssd) = cost(x0, y0, &tpl, &mask) {
                    let best = (0..ny)
                        .flat_map(|y| (0..nx).map(move |x| (x, y)))
                        .map(|(x, y)| ssd[y * ex.width + x])
                        .fold(f64::INFINITY, f64::min);
                    let limit = best * (1.0 + self.tolerance as f64) + 1e-9;
                    let cands: Vec<(usize, usize)> = (0..ny)
                        .flat_map(|y| (0..nx).map(move |x| (x, y)))
                        .filter(|&(x, y)| ssd[y * ex.width + x] <= limit)
                        .collect();
                    cands[rng.gen_range(0..cands.len())]
                } else {
                    (rng.gen_range(0..nx), rng.gen_range(0..ny))
                };
                // Squared differences in the overlap, for the cuts.
                let err = |i: usize, j: usize| -> f64 {
                    if mask[j * b + i] == 0.0 {
                        return 0.0;
                    }
                    let e = ex.pixel(sx + i, sy + j);
                    let t = &tpl[(j * b + i) * ch..(j * b + i + 1) * ch];
                    e.iter().zip(t).map(|(a, c)| ((a - c) as f64).powi(2)).sum()
                };
                // Overlap widths with the neighbours laid before (and, tileable, after: wrapped).
                let left = if bx > 0 { xs[bx - 1] + b - x0 } else { 0 };
                let top = if by > 0 { ys[by - 1] + b - y0 } else { 0 };
                let right = if tileable && bx + 1 == xs.len() {
                    (x0 + b).saturating_sub(cw)
                } else {
                    0
                };
                let bottom = if tileable && by + 1 == ys.len() {
                    (y0 + b).saturating_sub(chh)
                } else {
                    0
                };
                let vcut = |from: usize, n: usize| -> Vec<usize> {
                    let e: Vec<f64> = (0..b)
                        .flat_map(|j| (0..n).map(move |k| (j, k)))
                        .map(|(j, k)| err(from + k, j))
                        .collect();
                    min_cut(&e, b, n).into_iter().map(|k| from + k).collect()
                };
                let hcut = |from: usize, n: usize| -> Vec<usize> {
                    let e: Vec<f64> = (0..b)
                        .flat_map(|i| (0..n).map(move |k| (i, k)))
                        .map(|(i, k)| err(i, from + k))
                        .collect();
                    min_cut(&e, b, n).into_iter().map(|k| from + k).collect()
                };
                let vl = (left > 0).then(|| vcut(0, left.min(b)));
                let vr = (right > 0).then(|| vcut(b - right.min(b), right.min(b)));
                let ht = (top > 0).then(|| hcut(0, top.min(b)));
                let hb = (bottom > 0).then(|| hcut(b - bottom.min(b), bottom.min(b)));
                for j in 0..b {
                    for i in 0..b {
                        let new = mask[j * b + i] == 0.0
                            || (vl.as_ref().is_none_or(|c| i >= c[j])
                                && vr.as_ref().is_none_or(|c| i <= c[j])
                                && ht.as_ref().is_none_or(|c| j >= c[i])
                                && hb.as_ref().is_none_or(|c| j <= c[i]));
                        if new {
                            let (cx, cy) = (wrap(x0 + i, cw), wrap(y0 + j, chh));
                            canvas
                                .pixel_mut(cx, cy)
                                .copy_from_slice(ex.pixel(sx + i, sy + j));
                            filled[cy * cw + cx] = true;
                            src[cy * cw + cx] = [(sx + i) as i32, (sy + j) as i32];
                        }
                    }
                }
                report((by * xs.len() + bx + 1) as f32 / total);
            }
        }
        Ok((0..height)
            .flat_map(|y| src[y * cw..y * cw + width].iter().copied())
            .collect())
    }
}
