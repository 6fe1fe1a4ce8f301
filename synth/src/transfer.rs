//! Texture transfer (Efros & Freeman 2001, section 3): quilting in which every block also
//! answers to a target image — its luminance should match the target's under it — so the
//! output renders the target in the exemplar's texture.
//!
//! Parameters: `target` (resampled to the output size), `alpha` — the weight of the texture
//! term on the first pass, `iterations` (default 3) and the quilting parameters `patch`,
//! `overlap` and `tolerance` of the first pass. Block error:
//! α · MSE(block, what is laid under it) + (1 − α) · MSE(block luminance, target luminance),
//! each a mean over its pixels so that α means the same at every block size. Each pass after
//! the first shrinks the block by a third, measures the texture term against the previous
//! pass's output over the whole block (as the paper does), and raises α linearly, ending at
//! α + 0.8 (1 − α) — the paper's schedule 0.1 → 0.9 for α = 0.1.

use crate::masked_ssd::Correlator;
use crate::quilt::Blocks;
use crate::{Error, Image, Options, Result, Synthesizer};
use rand::SeedableRng;

/// Texture transfer's parameters.
#[derive(Clone, Debug)]
pub struct Transfer {
    /// The image to render in the exemplar's texture (any channel count; its luminance counts).
    pub target: Image,
    /// Weight of the texture term against the correspondence term on the first pass (0–1).
    pub alpha: f32,
    /// Passes, each with blocks a third smaller than the last.
    pub iterations: usize,
    /// First pass's block side in pixels.
    pub patch: usize,
    /// First pass's overlap (`None`: patch / 6).
    pub overlap: Option<usize>,
    /// Candidates within (1 + tolerance) × the best error are chosen uniformly.
    pub tolerance: f32,
}

/// Default first-pass texture weight α.
pub const ALPHA: f32 = 0.1;
/// Default number of passes.
pub const ITERATIONS: usize = 3;
/// Default first-pass block side.
pub const PATCH: usize = 32;
/// Default candidate tolerance.
pub const TOLERANCE: f32 = 0.1;

impl Transfer {
    /// Transfer onto `target` with the defaults ([`ALPHA`], [`ITERATIONS`], [`PATCH`],
    /// overlap patch / 6, [`TOLERANCE`]).
    pub fn new(target: Image) -> Self {
        Transfer {
            target,
            alpha: ALPHA,
            iterations: ITERATIONS,
            patch: PATCH,
            overlap: None,
            tolerance: TOLERANCE,
        }
    }

    /// Transfer from parameters: `target` (an image path, required), `alpha`, `iterations`,
    /// `patch`, `overlap` and `tolerance` (defaults: [`Transfer::new`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let path = p.path("target")?.ok_or_else(|| {
            crate::Error::Param("method transfer needs `target`, an image path".into())
        })?;
        let d = Transfer::new(Image::load(&path)?);
        Ok(Transfer {
            alpha: p.f32("alpha", d.alpha)?,
            iterations: p.usize("iterations", d.iterations)?,
            patch: p.usize("patch", d.patch)?,
            overlap: p.opt_usize("overlap")?.or(d.overlap),
            tolerance: p.f32("tolerance", d.tolerance)?,
            target: d.target,
        })
    }

    fn check(&self, ex: &Image, w: usize, h: usize) -> Result<()> {
        if w == 0 || h == 0 {
            return Err(Error::Param(format!(
                "output size {w}x{h}: each side must be at least 1"
            )));
        }
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err(Error::Param(format!(
                "alpha {} must be in 0..=1",
                self.alpha
            )));
        }
        if self.iterations == 0 {
            return Err(Error::Param("iterations must be at least 1".into()));
        }
        let b = self.patch;
        if b < 4 || b > ex.width || b > ex.height {
            return Err(Error::Param(format!(
                "patch {b} must be at least 4 and fit in the {}x{} exemplar",
                ex.width, ex.height
            )));
        }
        if let Some(ov) = self.overlap {
            if ov == 0 || ov >= b {
                return Err(Error::Param(format!(
                    "overlap {ov} must be in 1..{b} (the patch)"
                )));
            }
        }
        Ok(())
    }
}

impl Synthesizer for Transfer {
    fn name(&self) -> &'static str {
        "transfer"
    }

    fn synthesize(&self, ex: &Image, w: usize, h: usize, o: &Options) -> Result<Image> {
        self.check(ex, w, h)?;
        let ch = ex.channels;
        let target = self.target.resized(w, h).luminance();
        let lum = ex.luminance();
        let texture = Correlator::new(&ex.data, ex.width, ex.height, ch);
        let correspondence = Correlator::new(&lum, ex.width, ex.height, 1);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(o.seed);
        let n = self.iterations;
        let mut previous: Option<Image> = None;
        for pass in 0..n {
            let shrink = (2.0f64 / 3.0).powi(pass as i32);
            let b = ((self.patch as f64 * shrink).round() as usize).max(4);
            let ov = self
                .overlap
                .map_or(b / 6, |v| (v as f64 * shrink).round() as usize);
            let alpha = self.alpha as f64
                + if n > 1 {
                    0.8 * (1.0 - self.alpha as f64) * pass as f64 / (n - 1) as f64
                } else {
                    0.0
                };
            let blocks = Blocks {
                patch: b,
                overlap: ov.clamp(1, b - 1),
                tolerance: self.tolerance,
            };
            let ones = vec![1.0f32; b * b];
            let prev = previous.as_ref();
            let mut cost = |x0: usize, y0: usize, tpl: &[f32], mask: &[f32]| {
                let at = |i: usize, j: usize| {
                    let (x, y) = (x0 + i, y0 + j);
                    if o.tileable {
                        (x % w, y % h)
                    } else {
                        (x.min(w - 1), y.min(h - 1))
                    }
                };
                let goal: Vec<f32> = (0..b * b)
                    .map(|k| {
                        let (x, y) = at(k % b, k / b);
                        target[y * w + x]
                    })
                    .collect();
                let corr = correspondence.ssd(&goal, &ones, b, b);
                // The texture term: what is laid in this pass, and on later passes the
                // previous pass's output everywhere else in the block.
                let (tex, count) = match prev {
                    Some(p) => {
                        let t: Vec<f32> = (0..b * b)
                            .flat_map(|k| {
                                if mask[k] > 0.0 {
                                    tpl[k * ch..(k + 1) * ch].to_vec()
                                } else {
                                    let (x, y) = at(k % b, k / b);
                                    p.pixel(x, y).to_vec()
                                }
                            })
                            .collect();
                        (Some(texture.ssd(&t, &ones, b, b)), (b * b) as f64)
                    }
                    None => {
                        let m: f64 = mask.iter().map(|&v| v as f64).sum();
                        ((m > 0.0).then(|| texture.ssd(tpl, mask, b, b)), m)
                    }
                };
                let (ca, cc) = (
                    alpha / (count.max(1.0) * ch as f64),
                    (1.0 - alpha) / (b * b) as f64,
                );
                Some(match tex {
                    Some(t) => t.iter().zip(&corr).map(|(t, c)| ca * t + cc * c).collect(),
                    None => corr.iter().map(|c| cc * c).collect(),
                })
            };
            let report = |f: f32| o.report((pass as f32 + f) / n as f32);
            let src = blocks.lay(ex, w, h, o.tileable, &mut rng, &mut cost, &report)?;
            previous = Some(crate::source_map::gather(ex, &src, w, h)?);
        }
        Ok(previous.expect("at least one pass"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_target_luminance() {
        // Exemplar: dark noise on the left, bright noise on the right. Target: bright top
        // half, dark bottom half. The output must be bright on top and dark below.
        let (ew, eh) = (48, 48);
        let mut ex = Image::new(ew, eh, 1);
        for y in 0..eh {
            for x in 0..ew {
                let n = ((x * 7919 + y * 104729) % 97) as f32 / 97.0 * 0.2;
                ex.pixel_mut(x, y)[0] = if x < ew / 2 { n } else { 0.8 + n };
            }
        }
        let mut target = Image::new(32, 32, 1);
        for y in 0..32 {
            for x in 0..32 {
                target.pixel_mut(x, y)[0] = if y < 16 { 0.9 } else { 0.1 };
            }
        }
        let mut t = Transfer::new(target);
        t.patch = 8;
        let out = t.synthesize(&ex, 64, 64, &Options::default()).unwrap();
        let mean = |y0: usize, y1: usize| {
            (y0..y1)
                .flat_map(|y| (0..64).map(move |x| (x, y)))
                .map(|(x, y)| out.pixel(x, y)[0])
                .sum::<f32>()
                / (64 * (y1 - y0)) as f32
        };
        let (top, bottom) = (mean(4, 28), mean(36, 60));
        assert!(top > 0.8 && bottom < 0.2, "top {top} bottom {bottom}");
    }
}
