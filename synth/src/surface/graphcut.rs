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

use super::exemplar::{bilinear, rotate, rotated};
pub use super::graph::Surface;
pub use super::indirection::Indirection;
use super::mcgim::NONE;
use crate::graphcut::seam::{kwatra, mean_gradient};
use crate::graphcut::{draw, mean_variance};
use crate::masked_ssd::Correlator;
use crate::maxflow::{FlowGraph, SINK, SOURCE};
use crate::{Error, Image, Options, Result};
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::collections::BTreeSet;

/// Samples per work pixel (relative to the density) beyond which a work patch is folded.
const MAX_FOLD: f32 = 1.5;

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

/// One rotated copy of the exemplar for matching.
struct Copy {
    img: Image,
    /// The copy's centre in its own pixels, and its rotation.
    own: Vec2,
    angle: f32,
    correlator: Correlator,
}

/// The state of one synthesis.
struct Run<'a> {
    s: &'a Surface<'a>,
    ex: &'a Image,
    copies: Vec<Copy>,
    centre: Vec2,
    eps: f64,
    temperature: f64,
    rng: Pcg64Mcg,
    src: Vec<Vec2>,
    angle: Vec<f32>,
    patch: Vec<u32>,
    value: Vec<f32>,
    /// Per sample, its synthesized neighbours, and the unsynthesized by that count.
    count: Vec<u8>,
    buckets: Vec<BTreeSet<u32>>,
    /// Per sample, the generation that last put it in a patch, and its index there.
    stamp: Vec<u32>,
    slot: Vec<u32>,
    generation: u32,
}

impl SurfaceGraphcut {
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
        self.check(ex)?;
        if s.mcgim.is_empty() {
            return Err(Error::Param(
                "the atlas has no texels inside a chart".into(),
            ));
        }
        let mut run = Run::new(self, s, ex, o.seed);
        let total = s.mcgim.len();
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
        Ok(Indirection {
            src: run.src,
            angle: run.angle,
            patch: run.patch,
            texel_size: 1.0 / s.scale,
        })
    }
}

impl<'a> Run<'a> {
    fn new(gc: &'a SurfaceGraphcut, s: &'a Surface<'a>, ex: &'a Image, seed: u64) -> Self {
        let n = s.mcgim.len();
        let centre = Vec2::new(ex.width as f32 - 1.0, ex.height as f32 - 1.0) * 0.5;
        let copies = (0..gc.rotations)
            .map(|j| {
                let angle = std::f32::consts::TAU * j as f32 / gc.rotations as f32;
                let (img, own) = if j == 0 {
                    (ex.clone(), centre)
                } else {
                    let r = rotated(ex, angle);
                    let own = Vec2::splat(r.width as f32 - 1.0) * 0.5;
                    (r, own)
                };
                let correlator = Correlator::new(&img.data, img.width, img.height, img.channels);
                Copy {
                    img,
                    own,
                    angle,
                    correlator,
                }
            })
            .collect();
        let ch = ex.channels;
        let mut buckets = vec![BTreeSet::new(); 1];
        buckets[0] = (0..n as u32).collect();
        Run {
            s,
            ex,
            copies,
            centre,
            eps: mean_gradient(ex),
            temperature: gc.k as f64 * mean_variance(ex).max(1e-12),
            rng: Pcg64Mcg::seed_from_u64(seed),
            src: vec![Vec2::ZERO; n],
            angle: vec![0.0; n],
            patch: vec![NONE; n],
            value: vec![0.0; n * ch],
            count: vec![0; n],
            buckets,
            stamp: vec![0; n],
            slot: vec![0; n],
            generation: 0,
        }
    }

    fn largest_patch(&self) -> usize {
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

    /// The copy and the template's top-left in it that the patch takes, matched against the
    /// synthesized samples under it.
    fn matching(&mut self, members: &[u32], w: &[Vec2], side: usize) -> (usize, Vec2) {
        let ch = self.ex.channels;
        let b = side + 1;
        let half = side as f32 * 0.5;
        let mut tpl = vec![0.0f32; b * b * ch];
        let mut mask = vec![0.0f32; b * b];
        for (&q, &wq) in members.iter().zip(w) {
            let q = q as usize;
            if self.patch[q] == NONE {
                continue;
            }
            let (x, y) = (
                (wq.x + half).round() as usize,
                (wq.y + half).round() as usize,
            );
            let (x, y) = (x.min(side), y.min(side));
            mask[y * b + x] = 1.0;
            tpl[(y * b + x) * ch..(y * b + x + 1) * ch]
                .copy_from_slice(&self.value[q * ch..(q + 1) * ch]);
        }
        let n: f32 = mask.iter().sum();
        if n == 0.0 {
            let c = self.rng.gen_range(0..self.copies.len());
            let img = &self.copies[c].img;
            let tx = self.rng.gen_range(0..=img.width - b);
            let ty = self.rng.gen_range(0..=img.height - b);
            return (c, Vec2::new(tx as f32, ty as f32));
        }
        let norm = 1.0 / (n as f64 * ch as f64);
        let mut cands: Vec<(f64, (usize, usize, usize))> = Vec::new();
        for (c, copy) in self.copies.iter().enumerate() {
            let ssd = copy.correlator.ssd(&tpl, &mask, b, b);
            let (cw, chh) = (copy.img.width, copy.img.height);
            for y in 0..=chh - b {
                for x in 0..=cw - b {
                    cands.push((ssd[y * cw + x] * norm, (c, x, y)));
                }
            }
        }
        let (c, x, y) = draw(&cands, self.temperature, &mut self.rng);
        (c, Vec2::new(x as f32, y as f32))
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

    /// Which members take the new patch by the minimum cut, and the mean seam cost of the
    /// result along the pairs it leaves between different patches.
    fn cut(
        &mut self,
        members: &[u32],
        w: &[Vec2],
        copy: usize,
        t: Vec2,
        side: usize,
    ) -> (Vec<bool>, f64) {
        let ch = self.ex.channels;
        let angle_b = self.copies[copy].angle;
        let src_b: Vec<Vec2> = w
            .iter()
            .map(|&wq| self.new_src(copy, t, side, wq))
            .collect();
        let mut bval = vec![0.0f32; members.len() * ch];
        for (v, &s) in bval.chunks_exact_mut(ch).zip(&src_b) {
            self.read(s, v);
        }
        let cap = |c: f64| (c * SCALE).round().min((1u64 << 40) as f64) as i64;
        let mut g = FlowGraph::new();
        let node: Vec<usize> = members
            .iter()
            .map(|&p| {
                if self.patch[p as usize] != NONE {
                    g.add_node()
                } else {
                    usize::MAX
                }
            })
            .collect();
        let (mut e1, mut e2, mut e3, mut e4) =
            (vec![0.0; ch], vec![0.0; ch], vec![0.0; ch], vec![0.0; ch]);
        for (i, &p) in members.iter().enumerate() {
            let p = p as usize;
            let bp = &bval[i * ch..(i + 1) * ch];
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                let filled_p = node[i] != usize::MAX;
                let filled_q = self.patch[q] != NONE;
                if let Some(j) = self.in_patch(q) {
                    if j < i {
                        continue;
                    }
                    let bq = &bval[j * ch..(j + 1) * ch];
                    match (filled_p, filled_q) {
                        (true, true) => {
                            let (ap, cq) = (self.val(p), self.val(q));
                            if self.patch[p] == self.patch[q] {
                                let c = cap(self.seam(ap, cq, bp, bq));
                                g.add_edge(node[i], node[j], c, c);
                            } else {
                                // An old seam: its node lets the new patch cut through it.
                                self.read(self.extend(self.src[p], self.angle[p], p, q), &mut e1);
                                self.read(self.extend(self.src[q], self.angle[q], q, p), &mut e2);
                                let s = g.add_node();
                                let c1 = cap(self.seam(ap, &e1, bp, bq));
                                let c2 = cap(self.seam(&e2, cq, bp, bq));
                                let c3 = cap(self.seam(ap, &e1, &e2, cq));
                                g.add_edge(node[i], s, c1, c1);
                                g.add_edge(s, node[j], c2, c2);
                                g.add_edge(s, SINK, c3, 0);
                            }
                        }
                        (true, false) => {
                            self.read(self.extend(self.src[p], self.angle[p], p, q), &mut e1);
                            let c = cap(self.seam(self.val(p), &e1, bp, bq));
                            g.add_edge(node[i], SINK, c, 0);
                        }
                        (false, true) => {
                            self.read(self.extend(self.src[q], self.angle[q], q, p), &mut e2);
                            let c = cap(self.seam(&e2, self.val(q), bp, bq));
                            g.add_edge(node[j], SINK, c, 0);
                        }
                        (false, false) => {}
                    }
                } else if filled_p && filled_q {
                    // Taking the new patch at p opens a seam against q outside the patch.
                    self.read(self.extend(self.src[q], self.angle[q], q, p), &mut e2);
                    self.read(self.extend(src_b[i], angle_b, p, q), &mut e3);
                    let c = cap(self.seam(&e2, self.val(q), bp, &e3));
                    g.add_edge(SOURCE, node[i], c, 0);
                }
            }
        }
        g.max_flow();
        let side_of = g.source_side();
        let takes: Vec<bool> = node
            .iter()
            .map(|&nd| nd == usize::MAX || !side_of[nd])
            .collect();
        // The seams the piece leaves: new-patch samples against kept neighbours.
        let (mut sum, mut pairs) = (0.0f64, 0usize);
        for (i, &p) in members.iter().enumerate() {
            if !takes[i] {
                continue;
            }
            let p = p as usize;
            let bp = &bval[i * ch..(i + 1) * ch];
            for &q in &self.s.adjacency[p] {
                let q = q as usize;
                let kept = match self.in_patch(q) {
                    Some(j) => !takes[j],
                    None => true,
                };
                if !kept || self.patch[q] == NONE {
                    continue;
                }
                self.read(self.extend(src_b[i], angle_b, p, q), &mut e3);
                self.read(self.extend(self.src[q], self.angle[q], q, p), &mut e4);
                sum += self.seam(bp, &e3, &e4, self.val(q));
                pairs += 1;
            }
        }
        (takes, if pairs == 0 { 0.0 } else { sum / pairs as f64 })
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
