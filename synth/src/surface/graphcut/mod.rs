//! Surface quilting with graphcut (Zhou et al. 2005, §III): patches of the exemplar are laid on
//! the surface's multi-chart geometry image, each fitted against what is already there by a
//! minimum cut of the gradient-normalised seam cost (Kwatra et al. 2003), old seams included.
//!
//! Each step takes the most constrained unsynthesized sample (most synthesized neighbours;
//! the lowest index among equals) and grows a work patch around it by breadth-first search on
//! the zipped sample graph. Its work image is a parametrization that follows the orientation
//! field: every sample's coordinates are its BFS parent's plus the step between them in the
//! parent's tangent frame (a discrete exponential map), in exemplar pixels. Charts do not
//! matter to it, so a patch crosses seams like any other edge. The exemplar (or one of
//! `rotations` rotated copies) is matched against the work image's synthesized samples by FFT
//! SSD over all translations, a translation is drawn ∝ exp(−C / (k σ²)) as in graphcut
//! textures, and the patch is cut in. A piece whose mean seam cost exceeds `max_seam` is
//! refused and the patch shrunk by 0.8, down to `min_patch` pixels, whose piece is kept.
//!
//! Every sample stores its source — exemplar coordinates, rotation and patch — not a colour:
//! that is the indirection a BTF needs, and colours of any channel count are read through it.
//!
//! Parameters: `patch` (work patch side in exemplar pixels, default 32), `min_patch` (4),
//! `k` (0.01), `max_seam` (mean seam cost per cut pair above which a piece is refused,
//! default 1.0), `rotations` (rotated exemplar copies matched, default 1: with an
//! orientation field the work image is already aligned with it; more copies let an isotropic
//! texture turn for a better fit, at one FFT per copy per patch).
//!
//! Painting ([`super::paint`]) runs the same loop under a [`Constraint`]: each piece's matching
//! cost and cut add the difference between its feature mask and a target mask, and samples
//! outside the painted region may keep a fixed background.

mod cut;
mod matching;

use super::exemplar::{bilinear, rotate, rotated};
pub use super::graph::Surface;
pub use super::indirection::Indirection;
use super::mcgim::NONE;
use crate::graphcut::mean_variance;
use crate::graphcut::seam::{kwatra, mean_gradient};
use crate::masked_ssd::Correlator;
use crate::{Error, Image, Options, Result};
use glam::Vec2;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use std::collections::BTreeSet;

/// Samples per work pixel (relative to the density) beyond which a work patch is folded.
const MAX_FOLD: f32 = 1.5;

/// Patch id of a sample that keeps the background of a painting.
pub(crate) const BACKGROUND: u32 = u32::MAX - 1;

/// Seam costs are quantised to integers for the flow: 1/4096 of a unit cost.
const SCALE: f64 = 4096.0;

/// Surface graphcut's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceGraphcut {
    /// Work patch side in exemplar pixels.
    pub patch: usize,
    /// Smallest patch side tried before a piece is kept whatever its seams.
    pub min_patch: usize,
    /// Matching temperature: translations are drawn ∝ exp(−C / (k σ²)).
    pub k: f32,
    /// Mean seam cost per cut pair above which a piece is refused and its patch shrunk.
    pub max_seam: f32,
    /// Rotated copies of the exemplar matched per patch (1: the field's orientation only).
    pub rotations: usize,
}

impl Default for SurfaceGraphcut {
    fn default() -> Self {
        SurfaceGraphcut {
            patch: 32,
            min_patch: 4,
            k: 0.01,
            max_seam: 1.0,
            rotations: 1,
        }
    }
}

/// What constrains a painting's run: a feature mask over the exemplar, a target per sample,
/// and optionally a background that samples outside the region keep.
pub(crate) struct Constraint<'a> {
    /// The exemplar's feature mask (one channel, the exemplar's size, values in [0, 1]).
    pub feature: &'a Image,
    /// Per sample, the target mask value the painted feature should have.
    pub target: Vec<f32>,
    /// Cost of one sample's full mask mismatch, in seam-cost units (in matching, × σ²).
    pub weight: f32,
    /// Per sample values (sample-major) of the background, or `None` (nothing is there yet).
    pub background: Option<&'a [f32]>,
    /// Per sample, whether it is to be synthesized (the others keep the background).
    pub region: Vec<bool>,
    /// Whether the cut's target is the new piece's own mask (a verbatim paste: its feature is
    /// kept whole and only the rest of the piece is cut).
    pub verbatim: bool,
}

/// One rotated copy of the exemplar for matching.
struct Copy {
    img: Image,
    /// The copy's centre in its own pixels, and its rotation.
    own: Vec2,
    angle: f32,
    correlator: Correlator,
    /// The feature mask rotated alike, when painting.
    mask: Option<Correlator>,
}

/// The state of one synthesis.
pub(crate) struct Run<'a> {
    s: &'a Surface<'a>,
    ex: &'a Image,
    copies: Vec<Copy>,
    centre: Vec2,
    eps: f64,
    temperature: f64,
    /// σ²: the exemplar's variance.
    variance: f64,
    rng: Pcg64Mcg,
    constraint: Option<Constraint<'a>>,
    /// Per sample, its source, rotation and patch ([`NONE`] unsynthesized, [`BACKGROUND`]).
    pub src: Vec<Vec2>,
    pub angle: Vec<f32>,
    pub patch: Vec<u32>,
    /// Per sample, its values (sample-major).
    pub value: Vec<f32>,
    /// Per sample, its synthesized neighbours, and the unsynthesized by that count.
    count: Vec<u8>,
    buckets: Vec<BTreeSet<u32>>,
    /// Per sample, the generation that last put it in a patch, and its index there.
    stamp: Vec<u32>,
    slot: Vec<u32>,
    generation: u32,
}

impl SurfaceGraphcut {
    /// Surface graphcut from parameters `patch`, `min_patch`, `k`, `max_seam` and `rotations`
    /// (defaults: [`Default`]); scene files read it here.
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(SurfaceGraphcut {
            patch: p.usize("patch", d.patch)?,
            min_patch: p.usize("min_patch", d.min_patch)?,
            k: p.f32("k", d.k)?,
            max_seam: p.f32("max_seam", d.max_seam)?,
            rotations: p.usize("rotations", d.rotations)?,
        })
    }

    fn check(&self, ex: &Image) -> Result<()> {
        if self.min_patch < 2 || self.patch < self.min_patch {
            return Err(Error::Param(format!(
                "patch {} and min_patch {} must satisfy 2 ≤ min_patch ≤ patch",
                self.patch, self.min_patch
            )));
        }
        if !(self.k > 0.0 && self.k.is_finite() && self.max_seam >= 0.0) {
            return Err(Error::Param(format!(
                "k {} must be > 0 and max_seam {} ≥ 0",
                self.k, self.max_seam
            )));
        }
        if !(1..=360).contains(&self.rotations) {
            return Err(Error::Param(format!(
                "rotations {} must be within 1–360",
                self.rotations
            )));
        }
        let side = ex.width.min(ex.height);
        let smallest = if self.rotations > 1 {
            (side as f32 / std::f32::consts::SQRT_2) as usize
        } else {
            side
        };
        if self.min_patch + 1 > smallest {
            return Err(Error::Param(format!(
                "the {}x{} exemplar is too small for patches of {} pixels",
                ex.width, ex.height, self.min_patch
            )));
        }
        Ok(())
    }

    /// Quilts the exemplar over every sample of `s`.
    pub fn synthesize(&self, s: &Surface, ex: &Image, o: &Options) -> Result<Indirection> {
        let run = self.run(s, ex, o, None)?;
        Ok(Indirection {
            src: run.src,
            angle: run.angle,
            patch: run.patch,
            texel_size: 1.0 / s.scale,
        })
    }

    /// Quilts the exemplar over the samples of `s` that the constraint's region names (all of
    /// them without one); the run's state is the result.
    pub(crate) fn run<'a>(
        &'a self,
        s: &'a Surface<'a>,
        ex: &'a Image,
        o: &Options,
        constraint: Option<Constraint<'a>>,
    ) -> Result<Run<'a>> {
        self.check(ex)?;
        if s.mcgim.is_empty() {
            return Err(Error::Param(
                "the atlas has no texels inside a chart".into(),
            ));
        }
        let mut run = Run::new(self, s, ex, o.seed, constraint);
        let total = run.buckets.iter().map(|b| b.len()).sum::<usize>().max(1);
        let mut filled = 0usize;
        while let Some(seed) = run.most_constrained() {
            let mut side = self.patch.min(run.largest_patch());
            loop {
                let (members, w) = run.grow(seed, side);
                if side > self.min_patch && run.folded(&w, side) {
                    side = ((side as f32 * 0.8) as usize).max(self.min_patch);
                    continue;
                }
                let (copy, t) = run.matching(&members, &w, side);
                let (takes, seam) = run.cut(&members, &w, copy, t, side);
                if seam <= self.max_seam as f64 || side <= self.min_patch {
                    filled += run.apply(&members, &w, copy, t, side, &takes);
                    break;
                }
                side = ((side as f32 * 0.8) as usize).max(self.min_patch);
            }
            o.report(filled as f32 / total as f32);
        }
        Ok(run)
    }
}

impl<'a> Run<'a> {
    fn new(
        gc: &'a SurfaceGraphcut,
        s: &'a Surface<'a>,
        ex: &'a Image,
        seed: u64,
        constraint: Option<Constraint<'a>>,
    ) -> Self {
        let n = s.mcgim.len();
        let centre = Vec2::new(ex.width as f32 - 1.0, ex.height as f32 - 1.0) * 0.5;
        // Every copy is transformed at the unturned exemplar's size (the largest), so that one
        // transform of each work template serves all of them.
        let size = (
            crate::masked_ssd::smooth_size(ex.width),
            crate::masked_ssd::smooth_size(ex.height),
        );
        let copies = (0..gc.rotations)
            .into_par_iter()
            .map(|j| {
                let angle = std::f32::consts::TAU * j as f32 / gc.rotations as f32;
                let turn = |im: &Image| {
                    if j == 0 {
                        im.clone()
                    } else {
                        rotated(im, angle)
                    }
                };
                let img = turn(ex);
                let own = if j == 0 {
                    centre
                } else {
                    Vec2::splat(img.width as f32 - 1.0) * 0.5
                };
                // Many copies are matched by half spectra (what streams from memory bounds
                // them); a single copy keeps the full product and the results it always gave.
                let halve = |c: Correlator| if gc.rotations > 1 { c.halved() } else { c };
                let correlator = halve(Correlator::with_size(
                    &img.data,
                    img.width,
                    img.height,
                    img.channels,
                    size.0,
                    size.1,
                ));
                let mask = constraint.as_ref().map(|c| {
                    let m = turn(c.feature);
                    halve(Correlator::with_size(
                        &m.data, m.width, m.height, 1, size.0, size.1,
                    ))
                });
                Copy {
                    img,
                    own,
                    angle,
                    correlator,
                    mask,
                }
            })
            .collect();
        let ch = ex.channels;
        let mut patch = vec![NONE; n];
        let mut value = vec![0.0; n * ch];
        if let Some(c) = &constraint {
            if let Some(b) = c.background {
                for p in (0..n).filter(|&p| !c.region[p]) {
                    patch[p] = BACKGROUND;
                    value[p * ch..(p + 1) * ch].copy_from_slice(&b[p * ch..(p + 1) * ch]);
                }
            }
        }
        // Unsynthesized samples by their number of synthesized neighbours.
        let mut count = vec![0u8; n];
        let mut buckets = vec![BTreeSet::new(); 1];
        for p in (0..n).filter(|&p| patch[p] == NONE) {
            let c = s.adjacency[p]
                .iter()
                .filter(|&&q| patch[q as usize] != NONE)
                .count()
                .min(u8::MAX as usize);
            count[p] = c as u8;
            if buckets.len() <= c {
                buckets.resize(c + 1, BTreeSet::new());
            }
            buckets[c].insert(p as u32);
        }
        Run {
            s,
            ex,
            copies,
            centre,
            eps: mean_gradient(ex),
            temperature: gc.k as f64 * mean_variance(ex).max(1e-12),
            variance: mean_variance(ex).max(1e-12),
            rng: Pcg64Mcg::seed_from_u64(seed),
            constraint,
            src: vec![Vec2::ZERO; n],
            angle: vec![0.0; n],
            patch,
            value,
            count,
            buckets,
            stamp: vec![0; n],
            slot: vec![0; n],
            generation: 0,
        }
    }

    /// Lays one piece of side `side` with its centre at the exemplar point `at` over the
    /// work patch around `seed` (no matching), fitted by the cut; a verbatim paste.
    pub(crate) fn paste(&mut self, seed: usize, side: usize, at: Vec2) {
        let (members, w) = self.grow(seed, side);
        let t = at - Vec2::splat(side as f32 * 0.5);
        let (takes, _) = self.cut(&members, &w, 0, t, side);
        self.apply(&members, &w, 0, t, side, &takes);
    }

    /// The largest work patch side every copy holds.
    pub(crate) fn largest_patch(&self) -> usize {
        let side = self
            .copies
            .iter()
            .map(|c| c.img.width.min(c.img.height))
            .min();
        side.unwrap_or(2) - 1
    }

    fn most_constrained(&self) -> Option<usize> {
        self.buckets
            .iter()
            .rev()
            .find_map(|b| b.first())
            .map(|&p| p as usize)
    }

    /// The work patch of side `side` around `seed`: its samples in BFS order and their work
    /// coordinates (exemplar pixels, the seed at 0).
    fn grow(&mut self, seed: usize, side: usize) -> (Vec<u32>, Vec<Vec2>) {
        self.generation += 1;
        let half = side as f32 * 0.5;
        let (mut members, mut w) = (vec![seed as u32], vec![Vec2::ZERO]);
        self.stamp[seed] = self.generation;
        self.slot[seed] = 0;
        let mut head = 0;
        while head < members.len() {
            let p = members[head] as usize;
            let wp = w[head];
            head += 1;
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                if self.stamp[q] == self.generation {
                    continue;
                }
                let wq = wp + self.s.step(p, q);
                if wq.x.abs() <= half && wq.y.abs() <= half {
                    self.stamp[q] = self.generation;
                    self.slot[q] = members.len() as u32;
                    members.push(q as u32);
                    w.push(wq);
                }
            }
        }
        (members, w)
    }

    /// Whether the work patch covers its work image more than [`MAX_FOLD`] times over: a
    /// patch that wraps around a curved part of the surface (the exponential map overlaps
    /// itself) or is strongly distorted.
    fn folded(&self, w: &[Vec2], side: usize) -> bool {
        let b = side + 1;
        let half = side as f32 * 0.5;
        let mut hit = vec![false; b * b];
        for wq in w {
            let (x, y) = (
                (wq.x + half).round() as usize,
                (wq.y + half).round() as usize,
            );
            hit[y.min(side) * b + x.min(side)] = true;
        }
        let distinct = hit.iter().filter(|&&h| h).count().max(1);
        // Samples per work pixel expected from the densities (1 when texel sizes agree).
        let density = (self.s.mcgim.texel_world * self.s.scale).powi(-2).max(1.0);
        w.len() as f32 > MAX_FOLD * density * distinct as f32
    }

    fn in_patch(&self, q: usize) -> Option<usize> {
        (self.stamp[q] == self.generation).then_some(self.slot[q] as usize)
    }

    /// The source of the new patch at work coordinates `wq`.
    fn new_src(&self, copy: usize, t: Vec2, side: usize, wq: Vec2) -> Vec2 {
        let c = &self.copies[copy];
        let u = t + wq + Vec2::splat(side as f32 * 0.5);
        self.centre + rotate(u - c.own, c.angle)
    }

    /// Sample `p`'s patch continued one step to its neighbour `q`.
    fn extend(&self, src: Vec2, angle: f32, p: usize, q: usize) -> Vec2 {
        src + rotate(self.s.step(p, q), angle)
    }

    fn seam(&self, ap: &[f32], aq: &[f32], bp: &[f32], bq: &[f32]) -> f64 {
        kwatra(ap, aq, bp, bq, self.eps)
    }

    fn read(&self, p: Vec2, out: &mut [f32]) {
        bilinear(self.ex, p, out);
    }

    fn is_filled(&self, p: usize) -> bool {
        self.patch[p] != NONE
    }

    /// Sample `p`'s content continued to its neighbour `q`: its patch read one step on, or the
    /// background's own value at `q`.
    fn continued(&self, p: usize, q: usize, out: &mut [f32]) {
        match (
            self.patch[p],
            self.constraint.as_ref().and_then(|c| c.background),
        ) {
            (BACKGROUND, Some(b)) => {
                let ch = self.ex.channels;
                out.copy_from_slice(&b[q * ch..(q + 1) * ch]);
            }
            _ => self.read(self.extend(self.src[p], self.angle[p], p, q), out),
        }
    }

    /// The feature mask at exemplar point `src` (0 when not painting).
    pub(crate) fn mask_at(&self, src: Vec2) -> f32 {
        let mut m = [0.0f32];
        if let Some(c) = &self.constraint {
            bilinear(c.feature, src, &mut m);
        }
        m[0]
    }

    /// The feature mask sample `p` holds now (a background holds none).
    pub(crate) fn old_mask(&self, p: usize) -> f32 {
        match self.patch[p] {
            NONE | BACKGROUND => 0.0,
            _ => self.mask_at(self.src[p]),
        }
    }

    fn val(&self, p: usize) -> &[f32] {
        let ch = self.ex.channels;
        &self.value[p * ch..(p + 1) * ch]
    }

    /// Writes the piece; returns how many samples were synthesized for the first time.
    fn apply(
        &mut self,
        members: &[u32],
        w: &[Vec2],
        copy: usize,
        t: Vec2,
        side: usize,
        takes: &[bool],
    ) -> usize {
        let ch = self.ex.channels;
        // The generation of the patch's growth is unique to it.
        let id = self.generation;
        let angle = self.copies[copy].angle;
        let mut fresh = 0;
        let mut v = vec![0.0f32; ch];
        for ((&p, &wq), &take) in members.iter().zip(w).zip(takes) {
            if !take {
                continue;
            }
            let p = p as usize;
            let s = self.new_src(copy, t, side, wq);
            self.read(s, &mut v);
            self.value[p * ch..(p + 1) * ch].copy_from_slice(&v);
            self.src[p] = s;
            self.angle[p] = angle;
            if self.patch[p] == NONE {
                fresh += 1;
                let c = self.count[p] as usize;
                self.buckets[c].remove(&(p as u32));
                for &q in &self.s.adjacency[p] {
                    let q = q as usize;
                    if self.patch[q] == NONE
                        && self.buckets[self.count[q] as usize].remove(&(q as u32))
                    {
                        self.count[q] += 1;
                        let c = self.count[q] as usize;
                        if self.buckets.len() <= c {
                            self.buckets.resize(c + 1, BTreeSet::new());
                        }
                        self.buckets[c].insert(q as u32);
                    }
                }
            }
            self.patch[p] = id;
        }
        fresh
    }
}
