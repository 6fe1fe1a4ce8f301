//! Per-sample neighbourhood synthesis on the surface (Wei & Levoy 2001, "Texture synthesis over
//! arbitrary manifold surfaces"): the baseline Zhou et al. compare surface quilting against.
//!
//! Coarse to fine over `levels` geometry images of the same atlas (side n, n/2, …) and a
//! Gaussian pyramid of the exemplar, each sample takes the exemplar pixel whose neighbourhood
//! best matches the sample's own — gathered on the surface, in the sample's field-aligned
//! tangent frame (the square of side `window` of a discrete exponential map around it), so
//! that it reaches across chart seams — plus, below the coarsest level, the coarser level's
//! neighbourhood of the same point. Samples are visited in breadth-first order over the sample
//! graph; the first pass at a level sees only samples already synthesized (causal), later
//! passes (`passes`, default 2) see all of them. Candidates are Ashikhmin's coherent ones (each
//! synthesized neighbour's source shifted by its offset), the coarser level's source, the
//! sample's current source and `random` (2) random pixels, not a search over the whole
//! exemplar: Wei & Levoy's tree-structured search is what this replaces, at a fixed cost
//! per sample.
//!
//! Parameters: `window` (neighbourhood side in exemplar pixels, odd, default 5), `levels` (2),
//! `passes` (2), `random` (2).

use super::field::Field;
use super::graph::Surface;
use super::indirection::Indirection;
use super::mcgim::{Mcgim, NONE};
use super::mesh::SurfaceMesh;
use crate::{Error, Image, Options, Result};
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// The pixel method's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePixel {
    /// Neighbourhood side in exemplar pixels (odd).
    pub window: usize,
    /// Pyramid levels, coarsest first.
    pub levels: usize,
    /// Passes per level (the first causal).
    pub passes: usize,
    /// Random candidates per sample.
    pub random: usize,
}

impl Default for SurfacePixel {
    fn default() -> Self {
        SurfacePixel {
            window: 5,
            levels: 2,
            passes: 2,
            random: 2,
        }
    }
}

/// One level: its samples, neighbourhoods (sample, offset in exemplar pixels) and exemplar.
struct Level<'a> {
    mcgim: &'a Mcgim,
    nbr: Vec<Vec<(u32, [i32; 2])>>,
    order: Vec<u32>,
    ex: Image,
}

impl<'a> Level<'a> {
    fn new(mcgim: &'a Mcgim, texel_size: f32, window: usize, ex: Image) -> Level<'a> {
        let s = Surface::new(mcgim, texel_size);
        let nbr: Vec<Vec<(u32, [i32; 2])>> = (0..mcgim.len())
            .map(|p| {
                let (members, w) = s.work_patch(p, window - 1);
                let mut out: Vec<(u32, [i32; 2])> = Vec::new();
                for (&q, wq) in members.iter().zip(&w).skip(1) {
                    let d = [wq.x.round() as i32, wq.y.round() as i32];
                    if d != [0, 0] && !out.iter().any(|o| o.1 == d) {
                        out.push((q, d));
                    }
                }
                out
            })
            .collect();
        // Breadth-first order over every component, from its lowest sample.
        let n = mcgim.len();
        let mut seen = vec![false; n];
        let mut order = Vec::with_capacity(n);
        for start in 0..n {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            let mut head = order.len();
            order.push(start as u32);
            while head < order.len() {
                let p = order[head] as usize;
                head += 1;
                for &q in &s.adjacency[p] {
                    if !seen[q as usize] {
                        seen[q as usize] = true;
                        order.push(q);
                    }
                }
            }
        }
        Level {
            mcgim,
            nbr,
            order,
            ex,
        }
    }

    fn read(&self, at: [i32; 2]) -> &[f32] {
        let x = at[0].clamp(0, self.ex.width as i32 - 1) as usize;
        let y = at[1].clamp(0, self.ex.height as i32 - 1) as usize;
        self.ex.pixel(x, y)
    }

    /// The sample of this level at atlas texel (x, y) of a level `shift` times finer.
    fn below(&self, texel: usize, n_fine: usize, shift: usize) -> u32 {
        let (x, y) = ((texel % n_fine) >> shift, (texel / n_fine) >> shift);
        let n = self.mcgim.n;
        if x < n && y < n {
            self.mcgim.index[y * n + x]
        } else {
            NONE
        }
    }
}

impl SurfacePixel {
    fn check(&self, ex: &Image) -> Result<()> {
        if self.window < 3 || self.window.is_multiple_of(2) || self.window > 15 {
            return Err(Error::Param(format!(
                "window {} must be odd, within 3–15",
                self.window
            )));
        }
        if !(1..=4).contains(&self.levels) || !(1..=8).contains(&self.passes) {
            return Err(Error::Param(format!(
                "levels {} must be within 1–4 and passes {} within 1–8",
                self.levels, self.passes
            )));
        }
        let side = ex.width.min(ex.height) >> (self.levels - 1);
        if side < self.window {
            return Err(Error::Param(format!(
                "the {}x{} exemplar is too small for {} levels of {}-pixel windows",
                ex.width, ex.height, self.levels, self.window
            )));
        }
        Ok(())
    }

    /// Synthesizes `ex` over every sample of `s` (the geometry image of `mesh`'s atlas along
    /// `field`), coarse to fine.
    pub fn synthesize(
        &self,
        mesh: &SurfaceMesh,
        field: &Field,
        s: &Surface,
        ex: &Image,
        o: &Options,
    ) -> Result<Indirection> {
        self.check(ex)?;
        if s.mcgim.is_empty() {
            return Err(Error::Param(
                "the atlas has no texels inside a chart".into(),
            ));
        }
        let texel_size = 1.0 / s.scale;
        let n = s.mcgim.n;
        let mut rng = Pcg64Mcg::seed_from_u64(o.seed);
        let mut pyramid = vec![ex.clone()];
        for l in 1..self.levels {
            let next = pyramid[l - 1].gaussian_half();
            pyramid.push(next);
        }
        let ch = ex.channels;
        let total: usize = (0..self.levels).map(|l| (n >> l).pow(2)).sum::<usize>() * self.passes;
        let mut done = 0usize;
        // The coarser levels' geometry images; level 0 is the caller's.
        let coarser: Vec<Mcgim> = (1..self.levels)
            .map(|l| Mcgim::new(mesh, n >> l, field))
            .collect();
        let mut coarse: Option<(Level, Vec<[i32; 2]>)> = None;
        for l in (0..self.levels).rev() {
            let mcgim = if l == 0 { s.mcgim } else { &coarser[l - 1] };
            let level = Level::new(
                mcgim,
                texel_size * (1 << l) as f32,
                self.window,
                pyramid[l].clone(),
            );
            let m = level.mcgim.len();
            let (ew, eh) = (level.ex.width as i32, level.ex.height as i32);
            let r = (self.window / 2) as i32;
            let mut src: Vec<[i32; 2]> = vec![[0, 0]; m];
            let mut known = vec![false; m];
            // Each sample's sample one level coarser, if any.
            let up: Vec<u32> = match &coarse {
                Some((c, _)) => level
                    .mcgim
                    .texel
                    .iter()
                    .map(|&t| c.below(t as usize, level.mcgim.n, 1))
                    .collect(),
                None => vec![NONE; m],
            };
            let mut cands: Vec<[i32; 2]> = Vec::new();
            for _ in 0..self.passes {
                for &p in &level.order {
                    let p = p as usize;
                    cands.clear();
                    for &(q, d) in &level.nbr[p] {
                        if known[q as usize] {
                            let sq = src[q as usize];
                            cands.push([sq[0] - d[0], sq[1] - d[1]]);
                        }
                    }
                    if let (Some((_, csrc)), c) = (&coarse, up[p]) {
                        if c != NONE {
                            let sc = csrc[c as usize];
                            cands.push([2 * sc[0], 2 * sc[1]]);
                        }
                    }
                    if known[p] {
                        cands.push(src[p]);
                    }
                    for _ in 0..self.random {
                        cands.push([rng.gen_range(r..ew - r), rng.gen_range(r..eh - r)]);
                    }
                    let mut best = (f64::INFINITY, [0, 0]);
                    for &cand in &cands {
                        // Whole windows only: a clamped read would smear the border.
                        let cand = [cand[0].clamp(r, ew - 1 - r), cand[1].clamp(r, eh - 1 - r)];
                        let mut cost = 0.0f64;
                        let mut count = 0usize;
                        for &(q, d) in &level.nbr[p] {
                            if !known[q as usize] {
                                continue;
                            }
                            let a = level.read(src[q as usize]);
                            let b = level.read([cand[0] + d[0], cand[1] + d[1]]);
                            cost += ssd(a, b);
                            count += 1;
                        }
                        if let (Some((c, csrc)), cp) = (&coarse, up[p]) {
                            if cp != NONE {
                                let half = [cand[0] / 2, cand[1] / 2];
                                let a = c.read(csrc[cp as usize]);
                                let b = c.read(half);
                                cost += ssd(a, b);
                                count += 1;
                                for &(q, d) in &c.nbr[cp as usize] {
                                    let a = c.read(csrc[q as usize]);
                                    let b = c.read([half[0] + d[0], half[1] + d[1]]);
                                    cost += ssd(a, b);
                                    count += 1;
                                }
                            }
                        }
                        let cost = if count == 0 {
                            0.0
                        } else {
                            cost / (count * ch) as f64
                        };
                        if cost < best.0 {
                            best = (cost, cand);
                        }
                    }
                    src[p] = best.1;
                    known[p] = true;
                    done += 1;
                    if done.is_multiple_of(4096) {
                        o.report(done as f32 / total.max(1) as f32);
                    }
                }
            }
            coarse = Some((level, src));
        }
        let (_, src) = coarse.expect("at least one level");
        Ok(Indirection {
            src: src
                .iter()
                .map(|s| Vec2::new(s[0] as f32, s[1] as f32))
                .collect(),
            angle: vec![0.0; src.len()],
            patch: chains(&src, s),
            texel_size,
        })
    }
}

/// Sum of squared differences of two pixels' values.
fn ssd(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum()
}

/// Patch ids: neighbours whose sources continue each other (the step between the samples,
/// rounded, equals the step between their sources) share one (union–find over the graph).
fn chains(src: &[[i32; 2]], s: &Surface) -> Vec<u32> {
    let n = src.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            p[i as usize] = p[p[i as usize] as usize];
            i = p[i as usize];
        }
        i
    }
    for p in 0..n {
        for &q in &s.adjacency[p] {
            let d = s.step(p, q as usize);
            let (a, b) = (src[p], src[q as usize]);
            if [b[0] - a[0], b[1] - a[1]] == [d.x.round() as i32, d.y.round() as i32] {
                let (ra, rb) = (root(&mut parent, p as u32), root(&mut parent, q));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
    }
    (0..n as u32).map(|p| root(&mut parent, p)).collect()
}
