//! The padded Sobol sampler: every 2D pair of dimensions takes the first two dimensions of the
//! Sobol sequence — a (0, 2)-sequence, so any power-of-two prefix is stratified in every
//! elementary interval — Owen-scrambled and with the sample index shuffled per pair, so that
//! pairs are decorrelated from each other (pbrt-v4's `PaddedSobolSampler`). 1D dimensions
//! take the scrambled van der Corput sequence the same way.
//!
//! Hand-written: no well-kept crate offers Owen-scrambled Sobol points by (index, dimension,
//! seed). The scramble is the hash-based nested uniform scramble of Burley (2020, "Practical
//! Hash-based Owen Scrambling"), the Laine–Karras construction on bit-reversed values.

use super::permute::{dimension_key, permutation_element};
use super::Sampler;
use glam::Vec2;

/// Padded Owen-scrambled Sobol samples for one pixel sample.
#[derive(Clone, Debug)]
pub struct PaddedSobol {
    seed: u64,
    pixel: u64,
    index: u32,
    spp: u32,
    dimension: u32,
}

/// Sobol dimension 1's generator matrix, column k for bit k of the index.
const fn second_dimension() -> [u32; 32] {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut k = 1;
    while k < 32 {
        v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        k += 1;
    }
    v
}
const SOBOL_1: [u32; 32] = second_dimension();

/// Sobol dimension 0 of point `i` (the van der Corput radical inverse, as 32 fraction bits).
#[inline]
pub fn sobol_0(i: u32) -> u32 {
    i.reverse_bits()
}

/// Sobol dimension 1 of point `i`, as 32 fraction bits.
#[inline]
pub fn sobol_1(i: u32) -> u32 {
    // The matrix is linear over GF(2), so the product is the xor of one table entry per
    // byte of the index: four loads instead of a branch per bit.
    let b = i.to_le_bytes();
    SOBOL_1_BYTES[0][b[0] as usize]
        ^ SOBOL_1_BYTES[1][b[1] as usize]
        ^ SOBOL_1_BYTES[2][b[2] as usize]
        ^ SOBOL_1_BYTES[3][b[3] as usize]
}

/// Dimension 1's matrix applied to every value of each byte of the index.
const SOBOL_1_BYTES: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut byte = 0;
    while byte < 4 {
        let mut v = 0;
        while v < 256 {
            let mut x = 0;
            let mut k = 0;
            while k < 8 {
                if v & (1 << k) != 0 {
                    x ^= SOBOL_1[8 * byte + k];
                }
                k += 1;
            }
            t[byte][v] = x;
            v += 1;
        }
        byte += 1;
    }
    t
};

/// Nested uniform (Owen) scramble of the fraction bits `v` with `seed`: each bit flipped by a
/// hash of the bits above it.
#[inline]
pub fn owen_scramble(v: u32, seed: u32) -> u32 {
    let mut x = v.reverse_bits();
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x.reverse_bits()
}

/// 32 fraction bits as a float in [0, 1) (24 significant bits, never 1).
#[inline]
pub fn to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

impl PaddedSobol {
    /// Sample `index` of `spp` of pixel number `pixel`.
    pub fn new(seed: u64, pixel: u64, index: u32, spp: u32) -> Self {
        let spp = spp.max(1);
        PaddedSobol {
            seed,
            pixel,
            // Reduced once here rather than by a division per dimension.
            index: index % spp,
            spp,
            dimension: 0,
        }
    }

    fn shuffled(&self) -> (u32, u64) {
        let key = dimension_key(self.seed, self.pixel, self.dimension);
        let i = permutation_element(self.index, self.spp, key);
        (i, crate::sampling::mix64(key))
    }
}

impl Sampler for PaddedSobol {
    fn next_f32(&mut self) -> f32 {
        let (i, h) = self.shuffled();
        self.dimension += 1;
        to_unit(owen_scramble(sobol_0(i), h as u32))
    }

    fn next_2d(&mut self) -> Vec2 {
        let (i, h) = self.shuffled();
        self.dimension += 2;
        Vec2::new(
            to_unit(owen_scramble(sobol_0(i), h as u32)),
            to_unit(owen_scramble(sobol_1(i), (h >> 32) as u32)),
        )
    }

    fn skip_4d(&mut self) {
        // Each dimension's values depend only on its number: nothing else to advance.
        self.dimension += 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The byte tables give the matrix product bit by bit, for every index tried.
    #[test]
    fn sobol_1_tables_are_the_generator_matrix() {
        let by_bits = |mut i: u32| {
            let (mut x, mut k) = (0, 0);
            while i != 0 {
                if i & 1 != 0 {
                    x ^= SOBOL_1[k];
                }
                i >>= 1;
                k += 1;
            }
            x
        };
        for i in (0..1 << 16).chain((0..4096).map(|k| k * 1_048_573 + 7)) {
            assert_eq!(sobol_1(i), by_bits(i), "index {i}");
        }
        assert_eq!(sobol_1(u32::MAX), by_bits(u32::MAX));
    }

    /// Each of the 2^m × 2^(k−m) elementary intervals of a 2^k-point prefix holds one point.
    fn is_02_net(pts: &[Vec2], k: u32) -> bool {
        (0..=k).all(|m| {
            let (nx, ny) = (1usize << m, 1usize << (k - m));
            let mut cells = vec![0; nx * ny];
            for p in pts {
                let (cx, cy) = ((p.x * nx as f32) as usize, (p.y * ny as f32) as usize);
                cells[cy * nx + cx] += 1;
            }
            cells.iter().all(|&c| c == 1)
        })
    }

    #[test]
    fn first_points_are_the_sobol_sequence() {
        let p: Vec<(f32, f32)> = (0..4)
            .map(|i| (to_unit(sobol_0(i)), to_unit(sobol_1(i))))
            .collect();
        assert_eq!(p, vec![(0.0, 0.0), (0.5, 0.5), (0.25, 0.75), (0.75, 0.25)]);
    }

    #[test]
    fn every_dimension_pair_of_a_pixel_is_a_scrambled_02_net() {
        for spp in [16u32, 64] {
            let k = spp.trailing_zeros();
            for pixel in [0u64, 77] {
                let mut streams: Vec<PaddedSobol> = (0..spp)
                    .map(|i| PaddedSobol::new(5, pixel, i, spp))
                    .collect();
                for pair in 0..6 {
                    let pts: Vec<Vec2> = streams.iter_mut().map(|s| s.next_2d()).collect();
                    assert!(is_02_net(&pts, k), "spp {spp} pixel {pixel} pair {pair}");
                    let us: Vec<f32> = streams.iter_mut().map(|s| s.next_f32()).collect();
                    let mut strata = vec![0; spp as usize];
                    for u in us {
                        strata[(u * spp as f32) as usize] += 1;
                    }
                    assert!(strata.iter().all(|&c| c == 1));
                }
            }
        }
    }

    #[test]
    fn scrambles_differ_between_pixels_and_dimensions() {
        let a = PaddedSobol::new(1, 0, 3, 16).next_2d();
        let b = PaddedSobol::new(1, 1, 3, 16).next_2d();
        let mut s = PaddedSobol::new(1, 0, 3, 16);
        s.next_2d();
        let c = s.next_2d();
        assert!(a != b && a != c);
    }
}
