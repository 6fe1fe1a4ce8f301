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

    /// The step from `p` to `q` in exemplar pixels of `p`'s frame (y down, as images are).
    pub fn step(&self, p: usize, q: usize) -> Vec2 {
        let d = self.mcgim.offset(p, q);
        Vec2::new(d.x, -d.y) * self.scale
    }
}
