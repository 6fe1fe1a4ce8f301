//! The stratified sampler: each 1D dimension cut into `spp` strata and each 2D pair into a
//! grid of `spp` cells, the sample index shuffled per dimension so that each pixel uses every
//! stratum exactly once, jittered within it.
//!
//! 2D grids are nx × ny with nx · ny = spp and nx the largest divisor of spp not above its
//! square root (16 → 4 × 4, 12 → 3 × 4, a prime p → 1 × p): any spp stratifies, square spp
//! best. Jitter comes from the pixel sample's own PCG32 stream.

use super::permute::{dimension_key, permutation_element};
use super::Sampler;
use crate::sampling::Rng;
use glam::Vec2;

/// Stratified samples for one pixel sample.
#[derive(Clone, Debug)]
pub struct Stratified {
    seed: u64,
    pixel: u64,
    index: u32,
    spp: u32,
    grid: (u32, u32),
    dimension: u32,
    jitter: Rng,
}

/// The nx × ny grid of `n` cells closest to square with nx ≤ ny.
pub fn grid_of(n: u32) -> (u32, u32) {
    let n = n.max(1);
    let mut nx = (n as f64).sqrt() as u32;
    while nx > 1 && !n.is_multiple_of(nx) {
        nx -= 1;
    }
    let nx = nx.max(1);
    (nx, n / nx)
}

impl Stratified {
    /// Sample `index` of `spp` of pixel number `pixel`.
    pub fn new(seed: u64, pixel: u64, index: u32, spp: u32) -> Self {
        let spp = spp.max(1);
        Stratified {
            seed,
            pixel,
            // Reduced once here rather than by a division per dimension.
            index: index % spp,
            spp,
            grid: grid_of(spp),
            dimension: 0,
            jitter: Rng::for_sample(seed ^ 0x5151_7a7a, pixel, index as u64),
        }
    }

    fn stratum(&mut self) -> u32 {
        let key = dimension_key(self.seed, self.pixel, self.dimension);
        permutation_element(self.index, self.spp, key)
    }
}

impl Sampler for Stratified {
    fn next_f32(&mut self) -> f32 {
        let s = self.stratum();
        self.dimension += 1;
        let v = (s as f32 + self.jitter.next_f32()) / self.spp as f32;
        v.min(ONE_MINUS_EPSILON)
    }

    fn next_2d(&mut self) -> Vec2 {
        let s = self.stratum();
        self.dimension += 2;
        let (nx, ny) = self.grid;
        let (cx, cy) = (s % nx, s / nx);
        let j = self.jitter.next_2d();
        Vec2::new(
            ((cx as f32 + j.x) / nx as f32).min(ONE_MINUS_EPSILON),
            ((cy as f32 + j.y) / ny as f32).min(ONE_MINUS_EPSILON),
        )
    }
}

/// The largest f32 below 1: samples stay in [0, 1) after rounding.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_multiply_to_spp() {
        assert_eq!(grid_of(16), (4, 4));
        assert_eq!(grid_of(12), (3, 4));
        assert_eq!(grid_of(7), (1, 7));
        assert_eq!(grid_of(1), (1, 1));
        for n in 1..200 {
            let (a, b) = grid_of(n);
            assert_eq!(a * b, n);
        }
    }

    #[test]
    fn stratified_samples_cover_every_stratum_once() {
        for spp in [1u32, 4, 12, 16, 7] {
            let (nx, ny) = grid_of(spp);
            // Dimensions: a 2D pair (the pixel), a 1D, then another 2D pair.
            let mut cells = vec![0u32; spp as usize];
            let mut strata = vec![0u32; spp as usize];
            let mut cells2 = vec![0u32; spp as usize];
            for i in 0..spp {
                let mut s = Stratified::new(11, 42, i, spp);
                let p = s.next_2d();
                let c = (p.y * ny as f32) as u32 * nx + (p.x * nx as f32) as u32;
                cells[c as usize] += 1;
                let u = s.next_f32();
                strata[(u * spp as f32) as usize] += 1;
                let q = s.next_2d();
                let c = (q.y * ny as f32) as u32 * nx + (q.x * nx as f32) as u32;
                cells2[c as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "spp {spp}: {cells:?}");
            assert!(strata.iter().all(|&c| c == 1), "spp {spp}: {strata:?}");
            assert!(cells2.iter().all(|&c| c == 1), "spp {spp}: {cells2:?}");
        }
    }
}
