//! The output of graphcut textures under construction, and the min-cut step that lays one
//! patch over it: each uncovered pixel takes the patch, each covered one keeps its patch or
//! takes the new one as the minimum cut of the seam-cost graph decides (old seams enter as
//! seam nodes, so the new patch may cut through them, paying for the part it keeps).

use crate::graphcut::seam::SeamCost;
use crate::maxflow::{FlowGraph, INFINITE, SINK, SOURCE};
use crate::Image;

/// Seam costs are quantised to integers for the flow: 1/4096 of a unit cost.
const SCALE: f64 = 4096.0;
/// Marks an uncovered output pixel's source.
pub(super) const UNFILLED: [i32; 2] = [i32::MIN, i32::MIN];

/// The output under construction: values, and for each pixel the exemplar pixel it shows.
pub(super) struct Canvas {
    pub(super) w: usize,
    pub(super) h: usize,
    pub(super) torus: bool,
    pub(super) img: Image,
    pub(super) src: Vec<[i32; 2]>,
    /// Per pixel, the placement that last put it in a box, and its index in that box.
    pub(super) stamp: Vec<u32>,
    pub(super) slot: Vec<u32>,
    pub(super) generation: u32,
}

/// A patch placed over the output: its box, and the exemplar pixel its top-left shows.
pub(super) struct Placed {
    pub(super) x0: usize,
    pub(super) y0: usize,
    pub(super) bw: usize,
    pub(super) bh: usize,
    pub(super) sx: i32,
    pub(super) sy: i32,
}

pub(super) const DIRS: [[i32; 2]; 4] = [[1, 0], [0, 1], [-1, 0], [0, -1]];

impl Canvas {
    pub(super) fn new(w: usize, h: usize, ch: usize, torus: bool) -> Self {
        Canvas {
            w,
            h,
            torus,
            img: Image::new(w, h, ch),
            src: vec![UNFILLED; w * h],
            stamp: vec![0; w * h],
            slot: vec![0; w * h],
            generation: 0,
        }
    }

    pub(super) fn filled(&self, p: usize) -> bool {
        self.src[p] != UNFILLED
    }

    /// The pixel at `p` + `d`, wrapping on a torus.
    pub(super) fn step(&self, p: usize, d: [i32; 2]) -> Option<usize> {
        let (x, y) = (
            (p % self.w) as i64 + d[0] as i64,
            (p / self.w) as i64 + d[1] as i64,
        );
        let (w, h) = (self.w as i64, self.h as i64);
        if self.torus {
            return Some((y.rem_euclid(h) * w + x.rem_euclid(w)) as usize);
        }
        ((0..w).contains(&x) && (0..h).contains(&y)).then_some((y * w + x) as usize)
    }

    /// The box's pixels in box order (row-major), as canvas indices.
    pub(super) fn box_pixels(&self, b: &Placed) -> Vec<usize> {
        (0..b.bh)
            .flat_map(|j| (0..b.bw).map(move |i| (i, j)))
            .map(|(i, j)| ((b.y0 + j) % self.h) * self.w + (b.x0 + i) % self.w)
            .collect()
    }

    /// Seam cost between `p` and `q` = `p` + `d` as they stand (0 within one patch).
    pub(super) fn seam(&self, cost: &SeamCost, p: usize, q: usize, d: [i32; 2]) -> f64 {
        let (a, b) = (self.src[p], self.src[q]);
        if a == UNFILLED || b == UNFILLED || b == [a[0] + d[0], a[1] + d[1]] {
            return 0.0;
        }
        cost.cost(a, [b[0] - d[0], b[1] - d[1]], d)
    }

    /// Total seam cost of the pairs touching the given pixels.
    pub(super) fn seams_around(&self, cost: &SeamCost, pixels: &[usize]) -> f64 {
        let mut pairs: Vec<(usize, usize, [i32; 2])> = Vec::new();
        for &p in pixels {
            for d in DIRS {
                if let Some(q) = self.step(p, d) {
                    // Each pair once, keyed by its right/down orientation.
                    if d[0] + d[1] > 0 {
                        pairs.push((p, q, d));
                    } else {
                        pairs.push((q, p, [-d[0], -d[1]]));
                    }
                }
            }
        }
        pairs.sort_unstable_by_key(|&(p, q, _)| (p, q));
        pairs.dedup_by_key(|&mut (p, q, _)| (p, q));
        pairs
            .iter()
            .map(|&(p, q, d)| self.seam(cost, p, q, d))
            .sum()
    }

    /// Lays patch `b` over the output, keeping the part the minimum cut gives it; pixels at
    /// box indices in `forced` must take it.
    pub(super) fn place(&mut self, ex: &Image, cost: &SeamCost, b: &Placed, forced: &[usize]) {
        self.generation += 1;
        let pixels = self.box_pixels(b);
        for (k, &p) in pixels.iter().enumerate() {
            self.stamp[p] = self.generation;
            self.slot[p] = k as u32;
        }
        let new_src = |k: usize| [b.sx + (k % b.bw) as i32, b.sy + (k / b.bw) as i32];
        let cap = |c: f64| (c * SCALE).round().min((1u64 << 40) as f64) as i64;
        let mut g = FlowGraph::new();
        let node: Vec<usize> = pixels
            .iter()
            .map(|&p| {
                if self.filled(p) {
                    g.add_node()
                } else {
                    usize::MAX
                }
            })
            .collect();
        for &k in forced {
            if node[k] != usize::MAX {
                g.add_edge(node[k], SINK, INFINITE, 0);
            }
        }
        for (k, &p) in pixels.iter().enumerate() {
            let bp = new_src(k);
            for d in DIRS {
                let Some(q) = self.step(p, d) else { continue };
                let inside = self.stamp[q] == self.generation;
                let (np, a) = (node[k], self.src[p]);
                if inside {
                    if d[0] + d[1] < 0 {
                        continue; // inner pairs once, from their left/top pixel
                    }
                    let nq = node[self.slot[q] as usize];
                    let aq = self.src[q];
                    match (np != usize::MAX, nq != usize::MAX) {
                        (true, true) => {
                            let aq_at_p = [aq[0] - d[0], aq[1] - d[1]];
                            if aq_at_p == a {
                                let c = cap(cost.cost(a, bp, d));
                                g.add_edge(np, nq, c, c);
                            } else {
                                // An old seam: its node lets the new patch cut through it.
                                let s = g.add_node();
                                let c1 = cap(cost.cost(a, bp, d));
                                let c2 = cap(cost.cost(aq_at_p, bp, d));
                                g.add_edge(np, s, c1, c1);
                                g.add_edge(s, nq, c2, c2);
                                g.add_edge(s, SINK, cap(cost.cost(a, aq_at_p, d)), 0);
                            }
                        }
                        (true, false) => g.add_edge(np, SINK, cap(cost.cost(a, bp, d)), 0),
                        (false, true) => {
                            let aq_at_p = [aq[0] - d[0], aq[1] - d[1]];
                            g.add_edge(nq, SINK, cap(cost.cost(aq_at_p, bp, d)), 0);
                        }
                        (false, false) => {}
                    }
                } else if np != usize::MAX && self.filled(q) {
                    // Taking the new patch at p opens a seam against q's patch outside the box.
                    let aq = self.src[q];
                    let aq_at_p = [aq[0] - d[0], aq[1] - d[1]];
                    g.add_edge(SOURCE, np, cap(cost.cost(aq_at_p, bp, d)), 0);
                }
            }
        }
        g.max_flow();
        let side = g.source_side();
        for (k, &p) in pixels.iter().enumerate() {
            if node[k] == usize::MAX || !side[node[k]] {
                let s = new_src(k);
                let (x, y) = (p % self.w, p / self.w);
                self.img
                    .pixel_mut(x, y)
                    .copy_from_slice(ex.pixel(s[0] as usize, s[1] as usize));
                self.src[p] = s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn two_patches_meet_along_one_cut() {
        // Exemplar: a vertical ramp; output: two patches side by side overlapping by 8.
        // The overlap of a patch with itself shifted by a column costs most where the
        // ramp is flattest, so the cut lies in the steep part.
        let mut ex = Image::new(16, 8, 1);
        for y in 0..8 {
            for x in 0..16 {
                ex.pixel_mut(x, y)[0] = (x as f32 / 15.0).powi(3);
            }
        }
        let cost = SeamCost::new(&ex);
        let mut c = Canvas::new(24, 8, 1, false);
        let b = |x0, sx| Placed {
            x0,
            y0: 0,
            bw: 16,
            bh: 8,
            sx,
            sy: 0,
        };
        c.place(&ex, &cost, &b(0, 0), &[]);
        c.place(&ex, &cost, &b(8, 0), &[]);
        // Every uncovered pixel of the second box took it; the whole output is covered.
        assert!((0..24 * 8).all(|p| c.filled(p)));
        // Each row switches from the first patch to the second exactly once.
        for y in 0..8 {
            let row: Vec<i32> = (0..24).map(|x| c.src[y * 24 + x][0] - x as i32).collect();
            let switches = row.windows(2).filter(|w| w[0] != w[1]).count();
            assert_eq!(switches, 1, "row {y}: {row:?}");
        }
    }
}
