//! The geometry image as a graph: every sample joined to its zipped neighbours both ways, and
//! the scale between surface units and exemplar pixels, over which work patches grow.

use super::mcgim::{Mcgim, NONE};
use glam::Vec2;

/// The samples' graph and the scale between surface and exemplar.
pub struct Surface<'a> {
    /// The geometry image.
    pub mcgim: &'a Mcgim,
    /// Symmetric neighbour lists (each sample's zipped neighbours and those that name it).
    pub adjacency: Vec<Vec<u32>>,
    /// Exemplar pixels per surface unit.
    pub scale: f32,
}

impl<'a> Surface<'a> {
    /// The graph of `mcgim` with `texel_size` world units per exemplar pixel.
    pub fn new(mcgim: &'a Mcgim, texel_size: f32) -> Self {
        let mut adjacency: Vec<Vec<u32>> = vec![Vec::with_capacity(4); mcgim.len()];
        for (p, ns) in mcgim.neighbours.iter().enumerate() {
            for &q in ns {
                if q != NONE && q as usize != p {
                    adjacency[p].push(q);
                    adjacency[q as usize].push(p as u32);
                }
            }
        }
        for a in &mut adjacency {
            a.sort_unstable();
            a.dedup();
        }
        Surface {
            mcgim,
            adjacency,
            scale: 1.0 / texel_size,
        }
    }

    /// A work patch: the samples within a `side`-pixel square around `seed` in a discrete
    /// exponential map (each sample at its breadth-first parent's coordinates plus the step
    /// between them, in exemplar pixels), in breadth-first order, with their coordinates.
    pub fn work_patch(&self, seed: usize, side: usize) -> (Vec<u32>, Vec<Vec2>) {
        // A hair over half a side, so that steps of 1 ± rounding still reach the square's edge.
        let half = side as f32 * 0.5 + 1e-3;
        let mut seen = std::collections::HashSet::new();
        seen.insert(seed as u32);
        let (mut members, mut w) = (vec![seed as u32], vec![Vec2::ZERO]);
        let mut head = 0;
        while head < members.len() {
            let (p, wp) = (members[head] as usize, w[head]);
            head += 1;
            for &q in &self.adjacency[p] {
                let wq = wp + self.step(p, q as usize);
                if wq.x.abs() <= half && wq.y.abs() <= half && seen.insert(q) {
                    members.push(q);
                    w.push(wq);
                }
            }
        }
        (members, w)
    }

    /// The step from `p` to `q` in exemplar pixels of `p`'s frame (y down, as images are).
    pub fn step(&self, p: usize, q: usize) -> Vec2 {
        let d = self.mcgim.offset(p, q);
        Vec2::new(d.x, -d.y) * self.scale
    }
}
