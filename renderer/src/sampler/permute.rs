//! Hash-driven permutations of 0..n for any n, and the seeds samplers derive per dimension.
//!
//! Hand-written: a sampler needs a permutation it can evaluate for one element without
//! building the table (the n samples of a pixel are taken independently, possibly in any
//! order). The construction is cycle walking (Black & Rogaway 2002) over a bijection of the
//! smallest power-of-two range holding n, the bijection being a keyed chain of invertible
//! steps modulo 2^bits (xor with a key, odd multiplication, xor-shifts), in the spirit of
//! Kensler's (2013) `permute` for correlated multi-jittered sampling.

use crate::sampling::mix64;

/// A 64-bit hash of a pixel sample's (seed, pixel, dimension): the key of that dimension's
/// shuffle and scramble.
#[inline]
pub fn dimension_key(seed: u64, pixel: u64, dimension: u32) -> u64 {
    let d = DIMENSION_HASHES
        .get(dimension as usize)
        .copied()
        .unwrap_or_else(|| mix64(dimension as u64 + 1));
    mix64(seed ^ mix64(pixel.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ d))
}

/// `mix64(d + 1)` for the first dimensions, computed at compile time: one hash of the three
/// per dimension that the sampler no longer evaluates (the keys are unchanged).
const DIMENSION_HASHES: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut d = 0;
    while d < 256 {
        t[d] = mix64(d as u64 + 1);
        d += 1;
    }
    t
};

/// Element `i` of the permutation of 0..n keyed by `key` (i < n; every key gives a bijection).
pub fn permutation_element(i: u32, n: u32, key: u64) -> u32 {
    debug_assert!(i < n);
    if n <= 1 {
        return 0;
    }
    let bits = 32 - (n - 1).leading_zeros();
    let mask = if bits == 32 {
        u32::MAX
    } else {
        (1u32 << bits) - 1
    };
    let (k0, k1) = (key as u32, (key >> 32) as u32);
    let mut x = i;
    loop {
        x = bijection(x, mask, bits, k0, k1);
        if x < n {
            return x;
        }
    }
}

/// A keyed bijection of 0..=mask (mask = 2^bits − 1): each step is invertible modulo 2^bits.
#[inline]
fn bijection(mut x: u32, mask: u32, bits: u32, k0: u32, k1: u32) -> u32 {
    let half = (bits / 2).max(1);
    x ^= k0 & mask;
    x = x.wrapping_mul(0x2c1b_3c6d | 1) & mask;
    x ^= x >> half;
    x = x.wrapping_add(k1) & mask;
    x = x.wrapping_mul(0x297a_2d39 | 1) & mask;
    x ^= (x << half.min(31)) & mask;
    x ^= (k1 >> 7) & mask;
    x = x.wrapping_mul(0x8429_97b5 | 1) & mask;
    x ^= x >> half;
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_size_and_key_gives_a_permutation() {
        for n in [1u32, 2, 3, 7, 16, 17, 100, 1000] {
            for key in [0u64, 1, 0xdead_beef, u64::MAX] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permutation_element(i, n, key) as usize;
                    assert!(!seen[p], "n={n} key={key}: {p} twice");
                    seen[p] = true;
                }
            }
        }
    }

    #[test]
    fn different_keys_shuffle_differently() {
        let a: Vec<u32> = (0..64).map(|i| permutation_element(i, 64, 1)).collect();
        let b: Vec<u32> = (0..64).map(|i| permutation_element(i, 64, 2)).collect();
        assert_ne!(a, b);
        // Not the identity.
        assert!(
            a.iter()
                .enumerate()
                .filter(|(i, &p)| *i as u32 == p)
                .count()
                < 8
        );
    }
}
