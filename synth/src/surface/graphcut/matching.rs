//! Matching one work patch against every rotated copy of the exemplar: the synthesized samples
//! under the patch (and, when painting, the target mask) as an FFT template, one transform of
//! it shared by all copies, the SSD per copy and translation, and a draw ∝ exp(−C / (k σ²)).

use super::Run;
use crate::graphcut::draw;
use crate::surface::mcgim::NONE;
use glam::Vec2;
use rand::Rng;
use rayon::prelude::*;

impl Run<'_> {
    /// The copy and the template's top-left in it that the patch takes, matched against the
    /// synthesized samples under it.
    pub(super) fn matching(&mut self, members: &[u32], w: &[Vec2], side: usize) -> (usize, Vec2) {
        let ch = self.ex.channels;
        let b = side + 1;
        let half = side as f32 * 0.5;
        let mut tpl = vec![0.0f32; b * b * ch];
        let mut mask = vec![0.0f32; b * b];
        // With a constraint, the target under every member against the feature mask.
        let painting = self.constraint.as_ref().filter(|c| !c.verbatim);
        let (mut target, mut every) = (vec![0.0f32; b * b], vec![0.0f32; b * b]);
        for (&q, &wq) in members.iter().zip(w) {
            let q = q as usize;
            let (x, y) = (
                (wq.x + half).round() as usize,
                (wq.y + half).round() as usize,
            );
            let (x, y) = (x.min(side), y.min(side));
            if let Some(c) = painting {
                every[y * b + x] = 1.0;
                target[y * b + x] = c.target[q];
            }
            if self.patch[q] == NONE {
                continue;
            }
            mask[y * b + x] = 1.0;
            tpl[(y * b + x) * ch..(y * b + x + 1) * ch]
                .copy_from_slice(&self.value[q * ch..(q + 1) * ch]);
        }
        let n: f32 = mask.iter().sum();
        let m: f32 = every.iter().sum();
        if n == 0.0 && painting.is_none() {
            let c = self.rng.gen_range(0..self.copies.len());
            let img = &self.copies[c].img;
            let tx = self.rng.gen_range(0..=img.width - b);
            let ty = self.rng.gen_range(0..=img.height - b);
            return (c, Vec2::new(tx as f32, ty as f32));
        }
        let norm = 1.0 / (n.max(1.0) as f64 * ch as f64);
        // The constraint in the matching cost's units: weight × σ² per mismatched sample.
        let mask_norm =
            painting.map_or(0.0, |c| c.weight as f64 * self.variance / m.max(1.0) as f64);
        let mut cands: Vec<(f64, (usize, usize, usize))> = Vec::new();
        // The template and the target mask are transformed once, then matched against every
        // copy in parallel (each copy's result depends on it alone: deterministic).
        let first = &self.copies[0];
        let tpl_spectra = (n > 0.0).then(|| first.correlator.template(&tpl, &mask, b, b));
        let target_spectra = match (&first.mask, painting) {
            (Some(mc), Some(_)) => Some(mc.template(&target, &every, b, b)),
            _ => None,
        };
        let costs: Vec<Vec<f64>> = self
            .copies
            .par_iter()
            .map(|copy| {
                let ssd = tpl_spectra
                    .as_ref()
                    .map_or_else(Vec::new, |t| copy.correlator.ssd_of(t));
                let constraint = match (&copy.mask, &target_spectra) {
                    (Some(mc), Some(t)) => mc.ssd_of(t),
                    _ => Vec::new(),
                };
                let (cw, chh) = (copy.img.width, copy.img.height);
                let mut out = Vec::with_capacity((cw - b + 1) * (chh - b + 1));
                for y in 0..=chh - b {
                    for x in 0..=cw - b {
                        let i = y * cw + x;
                        let colour = ssd.get(i).map_or(0.0, |v| v * norm);
                        let feature = constraint.get(i).map_or(0.0, |v| v.max(0.0) * mask_norm);
                        out.push(colour + feature);
                    }
                }
                out
            })
            .collect();
        // With many copies, candidates whose weight exp(−(C − min)/T) is below e⁻⁴⁰ (4·10⁻¹⁸
        // of the best's) are left out of the draw: they could only move the sum of weights in
        // its last bits, and keeping all of them (72 × every translation) costs more than the
        // matching. A single copy keeps every candidate and the draws it always made.
        let cutoff = if self.copies.len() > 1 {
            let min = costs.iter().flatten().fold(f64::INFINITY, |m, &c| m.min(c));
            min + 40.0 * self.temperature
        } else {
            f64::INFINITY
        };
        for (c, (copy, cost)) in self.copies.iter().zip(&costs).enumerate() {
            let span = copy.img.width - b + 1;
            for (i, &v) in cost.iter().enumerate() {
                if v <= cutoff {
                    cands.push((v, (c, i % span, i / span)));
                }
            }
        }
        let (c, x, y) = draw(&cands, self.temperature, &mut self.rng);
        (c, Vec2::new(x as f32, y as f32))
    }
}
