//! Graphcut texture painting (Zhou et al. 2005, §IV): new features — dirt, cracks, rust — are
//! painted where a target mask says, on a surface or on a flat image ([`super::plane`]).
//!
//! The exemplar comes with a feature mask (1 on the feature, 0 elsewhere). The target mask is
//! softened across a transition zone: 1 inside, falling linearly to 0 at `transition` exemplar
//! pixels outside, measured along the surface — an abrupt mask edge breaks the patterns that
//! cross it, a ramp lets patches with partial features settle there. Surface graphcut
//! ([`super::graphcut`]) then covers the zone under a constraint: each piece's matching cost and
//! each sample's cut cost add `weight × |m_patch − m_target|` (squared in matching, so that the
//! FFT computes it; on binary masks the two agree) to the seam costs, and samples outside the
//! zone keep the background. Without a background image, the background is quilted first under
//! the target 0 everywhere, i.e. from the exemplar's feature-free parts.
//!
//! `verbatim` instead copies the exemplar's feature (its bounding box plus `transition` pixels
//! of context) whole, centred on the target's innermost sample, and merges the rest of the piece
//! with the background by graphcut — the baseline painting is measured against.
//!
//! Parameters: `transition` (width of the zone in exemplar pixels, default 8), `weight`
//! (constraint cost of a fully mismatched sample in seam-cost units, default 3: on a
//! stained brick wall, 3 keeps coverage above 94% over eight seeds with seams cheaper than a
//! verbatim paste's, where 10 wins coverage but lets the mask override the seams), `verbatim`.

use super::graph::Surface;
use super::graphcut::{Constraint, Run, SurfaceGraphcut, BACKGROUND};
use super::indirection::Indirection;
use crate::{Error, Image, Options, Result};
use glam::Vec2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Painting's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Painting {
    /// Width of the transition zone outside the target, in exemplar pixels.
    pub transition: f32,
    /// Constraint cost of one sample whose feature mask is fully wrong, in seam-cost units.
    pub weight: f32,
    /// Copy the exemplar's feature whole and merge it, instead of quilting to the target.
    pub verbatim: bool,
}

impl Default for Painting {
    fn default() -> Self {
        Painting {
            transition: 8.0,
            weight: 3.0,
            verbatim: false,
        }
    }
}

/// The painted surface and how well it meets the target.
pub struct Painted {
    /// Per sample, its values (sample-major, the exemplar's channels).
    pub values: Vec<f32>,
    /// Per sample, its source in the exemplar; `None` when a background image was given
    /// (its samples have no source).
    pub indirection: Option<Indirection>,
    /// Fraction of the target's samples (mask ≥ ½) whose painted feature mask is ≥ ½.
    pub coverage: f32,
    /// Fraction of the painted feature's samples that lie outside the target and its zone.
    pub spill: f32,
    /// Mean seam cost per seam pair (neighbours from different patches) within `transition`
    /// of the target's edge, on either side: how visible the painting's seams there are.
    pub seam_energy: f64,
    /// Summed seam cost over all neighbour pairs in that band, divided by their number.
    pub band_energy: f64,
    /// Seam pairs in the band.
    pub seam_pairs: usize,
    /// All neighbour pairs in the band.
    pub band_pairs: usize,
}

/// Per sample, the surface distance in exemplar pixels to the nearest sample of `from`
/// (Dijkstra over the sample graph; infinite when none is reachable).
pub fn distances(s: &Surface, from: &[bool]) -> Vec<f32> {
    let mut d = vec![f32::INFINITY; from.len()];
    // Non-negative f32 order as their bits do: the heap stays deterministic and exact.
    let mut heap = BinaryHeap::new();
    for (p, _) in from.iter().enumerate().filter(|(_, &f)| f) {
        d[p] = 0.0;
        heap.push(Reverse((0u32, p as u32)));
    }
    while let Some(Reverse((bits, p))) = heap.pop() {
        let p = p as usize;
        if f32::from_bits(bits) > d[p] {
            continue;
        }
        for &q in &s.adjacency[p] {
            let q = q as usize;
            let nd = d[p] + s.step(p, q).length();
            if nd < d[q] {
                d[q] = nd;
                heap.push(Reverse((nd.to_bits(), q as u32)));
            }
        }
    }
    d
}

impl Painting {
    fn check(&self, ex: &Image, feature: &Image, target: &[f32], n: usize) -> Result<()> {
        if !(self.transition >= 0.0 && self.transition.is_finite()) {
            return Err(Error::Param(format!(
                "transition {} must be ≥ 0",
                self.transition
            )));
        }
        if !(self.weight > 0.0 && self.weight.is_finite()) {
            return Err(Error::Param(format!("weight {} must be > 0", self.weight)));
        }
        if (feature.width, feature.height, feature.channels) != (ex.width, ex.height, 1) {
            return Err(Error::Param(format!(
                "the feature mask is {}x{} with {} channels; it must be one channel of the \
                 exemplar's {}x{}",
                feature.width, feature.height, feature.channels, ex.width, ex.height
            )));
        }
        if !feature.data.iter().any(|&m| m >= 0.5) {
            return Err(Error::Param(
                "the feature mask marks nothing (no value ≥ 0.5)".into(),
            ));
        }
        if target.len() != n {
            return Err(Error::Param(format!(
                "the target has {} samples, the surface {n}",
                target.len()
            )));
        }
        if !target.iter().any(|&m| m >= 0.5) {
            return Err(Error::Param(
                "the target mask marks nothing on the surface (no value ≥ 0.5)".into(),
            ));
        }
        Ok(())
    }

    /// Paints the exemplar's feature over `target` (per sample, in [0, 1]) on `s`, over
    /// `background` (per-sample values) or over a quilt of the exemplar's feature-free parts.
    #[allow(clippy::too_many_arguments)]
    pub fn paint(
        &self,
        gc: &SurfaceGraphcut,
        s: &Surface,
        ex: &Image,
        feature: &Image,
        target: &[f32],
        background: Option<&[f32]>,
        o: &Options,
    ) -> Result<Painted> {
        let n = s.mcgim.len();
        self.check(ex, feature, target, n)?;
        if let Some(b) = background {
            if b.len() != n * ex.channels {
                return Err(Error::Param(format!(
                    "the background has {} values, {n} samples × {} channels expected",
                    b.len(),
                    ex.channels
                )));
            }
        }
        let inside: Vec<bool> = target.iter().map(|&m| m >= 0.5).collect();
        let outside: Vec<bool> = inside.iter().map(|&i| !i).collect();
        let d_out = distances(s, &inside);
        let d_in = distances(s, &outside);
        let w = self.transition;
        let soft: Vec<f32> = (0..n)
            .map(|p| {
                if inside[p] {
                    1.0
                } else if w > 0.0 {
                    (1.0 - d_out[p] / w).max(0.0)
                } else {
                    0.0
                }
            })
            .collect();
        let share = if background.is_some() { 0.0 } else { 0.8 };
        let stage = |from: f32, to: f32| move |f: f32| o.report(from + (to - from) * f);
        // The background: given, or quilted from the exemplar's feature-free parts.
        let first_report = stage(0.0, share);
        let quilted = match background {
            Some(_) => None,
            None => {
                let o1 = Options {
                    seed: o.seed,
                    tileable: false,
                    progress: Some(&first_report),
                };
                let run = gc.run(
                    s,
                    ex,
                    &o1,
                    Some(self.constraint(feature, vec![0.0; n], None, vec![true; n], false)),
                )?;
                Some(run)
            }
        };
        let bg: &[f32] = match (&quilted, background) {
            (Some(r), _) => &r.value,
            (None, Some(b)) => b,
            (None, None) => unreachable!("a background is given or quilted"),
        };
        let second_report = stage(share, 1.0);
        let o2 = Options {
            seed: o.seed.wrapping_add(1),
            tileable: false,
            progress: Some(&second_report),
        };
        let run = if self.verbatim {
            let c = self.constraint(feature, soft, Some(bg), vec![false; n], true);
            let mut run = gc.run(s, ex, &o2, Some(c))?;
            let (side, at) = self.verbatim_piece(feature, run.largest_patch(), gc.min_patch);
            let seed = (0..n)
                .filter(|&p| inside[p])
                .fold(None, |best: Option<usize>, p| match best {
                    Some(b) if d_in[b] >= d_in[p] => Some(b),
                    _ => Some(p),
                })
                .unwrap_or(0);
            run.paste(seed, side, at);
            run
        } else {
            let region: Vec<bool> = soft.iter().map(|&m| m > 0.0).collect();
            let c = self.constraint(feature, soft, Some(bg), region, false);
            gc.run(s, ex, &o2, Some(c))?
        };
        let band: Vec<bool> = (0..n)
            .map(|p| {
                let reach = w.max(1.0);
                if inside[p] {
                    d_in[p] <= reach
                } else {
                    d_out[p] <= reach
                }
            })
            .collect();
        let (sum, seam_pairs, band_pairs) = run.seam_energy(&band);
        let seam_energy = sum / seam_pairs.max(1) as f64;
        let band_energy = sum / band_pairs.max(1) as f64;
        let painted: Vec<bool> = (0..n).map(|p| run.old_mask(p) >= 0.5).collect();
        let hits = (0..n).filter(|&p| inside[p] && painted[p]).count();
        let coverage = hits as f32 / inside.iter().filter(|&&i| i).count() as f32;
        let far = (0..n)
            .filter(|&p| painted[p] && !inside[p] && d_out[p] > w)
            .count();
        let spill = far as f32 / painted.iter().filter(|&&m| m).count().max(1) as f32;
        let indirection = quilted
            .as_ref()
            .map(|q| indirection(&run, q, 1.0 / s.scale));
        Ok(Painted {
            values: run.value,
            indirection,
            coverage,
            spill,
            seam_energy,
            band_energy,
            seam_pairs,
            band_pairs,
        })
    }

    fn constraint<'a>(
        &self,
        feature: &'a Image,
        target: Vec<f32>,
        background: Option<&'a [f32]>,
        region: Vec<bool>,
        verbatim: bool,
    ) -> Constraint<'a> {
        Constraint {
            feature,
            target,
            weight: self.weight,
            background,
            region,
            verbatim,
        }
    }

    /// The verbatim piece: its side (the feature's bounding box and `transition` pixels of
    /// context, within the exemplar) and its centre in the exemplar.
    fn verbatim_piece(&self, feature: &Image, largest: usize, smallest: usize) -> (usize, Vec2) {
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for y in 0..feature.height {
            for x in 0..feature.width {
                if feature.pixel(x, y)[0] >= 0.5 {
                    let p = Vec2::new(x as f32, y as f32);
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
        let extent = (hi - lo).max_element() + 2.0 * self.transition;
        let side = (extent.ceil() as usize).clamp(smallest, largest.max(smallest));
        let half = side as f32 * 0.5;
        let limit = Vec2::new(feature.width as f32 - 1.0, feature.height as f32 - 1.0);
        let centre =
            ((lo + hi) * 0.5).clamp(Vec2::splat(half), (limit - half).max(Vec2::splat(half)));
        (side, centre)
    }
}

/// The painting's indirection: painted samples from the painting run, the rest from the
/// background quilt under it.
fn indirection(run: &Run, quilt: &Run, texel_size: f32) -> Indirection {
    let n = run.patch.len();
    let mut ind = Indirection {
        src: quilt.src.clone(),
        angle: quilt.angle.clone(),
        patch: quilt.patch.clone(),
        texel_size,
    };
    let after = quilt.patch.iter().max().map_or(0, |&m| m + 1);
    for p in (0..n).filter(|&p| run.patch[p] != BACKGROUND) {
        ind.src[p] = run.src[p];
        ind.angle[p] = run.angle[p];
        // Painted patches are numbered after the quilt's.
        ind.patch[p] = run.patch[p] + after;
    }
    ind
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::plane::Plane;

    #[test]
    fn distances_on_the_plane_are_manhattan() {
        let plane = Plane::new(9, 6).unwrap();
        let s = plane.surface();
        let mut from = vec![false; 54];
        from[2 * 9 + 3] = true;
        let d = distances(&s, &from);
        for y in 0..6 {
            for x in 0..9 {
                let want = (x as f32 - 3.0).abs() + (y as f32 - 2.0).abs();
                assert!(
                    (d[y * 9 + x] - want).abs() < 1e-3,
                    "({x}, {y}): {}",
                    d[y * 9 + x]
                );
            }
        }
    }

    #[test]
    fn an_empty_target_or_mismatched_feature_is_refused() {
        let plane = Plane::new(16, 16).unwrap();
        let s = plane.surface();
        let ex = Image::new(12, 12, 3);
        let mut feature = Image::new(12, 12, 1);
        let o = Options {
            seed: 0,
            tileable: false,
            progress: None,
        };
        let gc = SurfaceGraphcut::default();
        let p = Painting::default();
        let e = p.paint(&gc, &s, &ex, &feature, &[1.0; 256], None, &o);
        assert!(e.err().unwrap().to_string().contains("marks nothing"));
        feature.data.fill(1.0);
        let e = p.paint(&gc, &s, &ex, &feature, &[0.0; 256], None, &o);
        assert!(e
            .err()
            .unwrap()
            .to_string()
            .contains("target mask marks nothing"));
        let wrong = Image::new(10, 12, 1);
        let e = p.paint(&gc, &s, &ex, &wrong, &[1.0; 256], None, &o);
        assert!(e
            .err()
            .unwrap()
            .to_string()
            .contains("one channel of the exemplar's 12x12"));
    }
}
