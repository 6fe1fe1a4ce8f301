//! Mip bleed of an atlas texture: how often a mipmap level's texel at a chart border takes a
//! value the surface around it does not have, because its footprint averages gutter texels in.
//!
//! Levels are box-filtered 2 × 2 reductions of the atlas (the pyramid a mipmapping filter
//! reads, up to the filter kernel). A level-L texel is on a border when its 2^L × 2^L footprint
//! holds both chart and gutter texels; it *bleeds* when some channel of its value lies outside
//! the range of the surface around its chart texels — the samples within 2^L steps of them on
//! the zipped sample graph, across seams included — widened by half an 8-bit step. Gutters
//! filled from across the seams continue the surface, so their averages stay in range; an
//! unfilled (black) gutter pulls border texels out of it.

use super::graph::Surface;
use super::mcgim::NONE;
use crate::Image;

/// Half an 8-bit step: the tolerance of the range test.
const TOLERANCE: f32 = 0.5 / 255.0;

/// One level's bleed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LevelBleed {
    /// Mip level (0 is the atlas; reported from 1).
    pub level: usize,
    /// Texels whose footprint mixes chart and gutter texels.
    pub border: usize,
    /// Border texels whose value leaves the surface's local range.
    pub bleeding: usize,
    /// bleeding / border (0 when there is no border).
    pub fraction: f64,
}

/// The bleed of every level from 1 to the coarsest whose texels are 32 atlas texels wide (no
/// finer than 4 texels per side), for the atlas texture `img` of the surface `s`.
pub fn mip_bleed(s: &Surface, img: &Image) -> Vec<LevelBleed> {
    let mcgim = s.mcgim;
    let n = mcgim.n;
    let mut depth = vec![u32::MAX; mcgim.len()];
    let mut touched: Vec<u32> = Vec::new();
    let ch = img.channels;
    let inside: Vec<bool> = mcgim.index.iter().map(|&i| i != NONE).collect();
    let mut out = Vec::new();
    let mut level = 1;
    while level <= 5 && (n >> level) >= 4 {
        let size = 1usize << level;
        let m = n / size;
        let (mut border, mut bleeding) = (0usize, 0usize);
        let mut lo = vec![0.0f32; ch];
        let mut hi = vec![0.0f32; ch];
        let mut mean = vec![0.0f64; ch];
        for ty in 0..m {
            for tx in 0..m {
                let (mut chart, mut gutter) = (0usize, 0usize);
                mean.iter_mut().for_each(|v| *v = 0.0);
                for y in ty * size..(ty + 1) * size {
                    for x in tx * size..(tx + 1) * size {
                        if inside[y * n + x] {
                            chart += 1;
                        } else {
                            gutter += 1;
                        }
                        for (c, v) in mean.iter_mut().enumerate() {
                            *v += img.pixel(x, y)[c] as f64;
                        }
                    }
                }
                if chart == 0 || gutter == 0 {
                    continue;
                }
                border += 1;
                lo.iter_mut().for_each(|v| *v = f32::INFINITY);
                hi.iter_mut().for_each(|v| *v = f32::NEG_INFINITY);
                // Breadth-first from the footprint's samples, `size` steps over the surface.
                for &p in &touched {
                    depth[p as usize] = u32::MAX;
                }
                touched.clear();
                for y in ty * size..(ty + 1) * size {
                    for x in tx * size..(tx + 1) * size {
                        let p = mcgim.index[y * n + x];
                        if p != NONE {
                            depth[p as usize] = 0;
                            touched.push(p);
                        }
                    }
                }
                let mut head = 0;
                while head < touched.len() {
                    let p = touched[head] as usize;
                    head += 1;
                    let t = mcgim.texel[p] as usize;
                    let v = img.pixel(t % n, t / n);
                    for c in 0..ch {
                        lo[c] = lo[c].min(v[c]);
                        hi[c] = hi[c].max(v[c]);
                    }
                    if depth[p] as usize >= size {
                        continue;
                    }
                    for &q in &s.adjacency[p] {
                        if depth[q as usize] == u32::MAX {
                            depth[q as usize] = depth[p] + 1;
                            touched.push(q);
                        }
                    }
                }
                let count = (size * size) as f64;
                if (0..ch).any(|c| {
                    let v = (mean[c] / count) as f32;
                    v < lo[c] - TOLERANCE || v > hi[c] + TOLERANCE
                }) {
                    bleeding += 1;
                }
            }
        }
        out.push(LevelBleed {
            level,
            border,
            bleeding,
            fraction: if border == 0 {
                0.0
            } else {
                bleeding as f64 / border as f64
            },
        });
        level += 1;
    }
    out
}
