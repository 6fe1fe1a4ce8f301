//! Wrap modes: what a texel index outside the image maps to.

use serde::Deserialize;

/// How one axis treats coordinates outside [0, 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WrapMode {
    /// Tile the image.
    #[default]
    Repeat,
    /// Extend the edge texels.
    Clamp,
    /// Tile with every other copy flipped.
    Mirror,
}

impl WrapMode {
    /// Maps texel index `i` into [0, n).
    #[inline(always)]
    pub fn apply(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        // In range, every mode is the identity: the common case skips the i64 division of
        // `rem_euclid`, which dominated bilinear and EWA lookups (BENCHMARKS.md).
        if (0..n).contains(&i) {
            return i as usize;
        }
        match self {
            WrapMode::Repeat => rem_euclid(i, n) as usize,
            WrapMode::Clamp => i.clamp(0, n - 1) as usize,
            WrapMode::Mirror => {
                let p = rem_euclid(i, 2 * n);
                (if p >= n { 2 * n - 1 - p } else { p }) as usize
            }
        }
    }

    /// Indices `i` and `i + 1` mapped into [0, n), as two calls to [`WrapMode::apply`] give
    /// them, with at most one division: a bilinear footprint's two columns (or rows) out on a
    /// tiled surface each paid one before.
    #[inline(always)]
    pub fn apply_pair(self, i: i64, n: usize) -> (usize, usize) {
        match self {
            WrapMode::Repeat if i != i64::MAX => {
                let a = self.apply(i, n);
                (a, if a + 1 == n { 0 } else { a + 1 })
            }
            // `wrapping_add`, as `i + 1` was in a release build.
            _ => (self.apply(i, n), self.apply(i.wrapping_add(1), n)),
        }
    }
}

/// `i.rem_euclid(n)` for n > 0, in 32-bit arithmetic when both fit: a 64-bit division takes
/// several times as long as a 32-bit one on x86-64, and texel indices almost always fit.
#[inline(always)]
fn rem_euclid(i: i64, n: i64) -> i64 {
    match (i32::try_from(i), i32::try_from(n)) {
        (Ok(i), Ok(n)) => i.rem_euclid(n) as i64,
        _ => i.rem_euclid(n),
    }
}

/// Wrap modes for the u and v axes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Wrap {
    /// Along u (image columns).
    pub u: WrapMode,
    /// Along v (image rows).
    pub v: WrapMode,
}

impl Wrap {
    /// The same mode on both axes.
    pub fn both(m: WrapMode) -> Self {
        Wrap { u: m, v: m }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_map_out_of_range_indices() {
        assert_eq!(WrapMode::Repeat.apply(-1, 4), 3);
        assert_eq!(WrapMode::Clamp.apply(-1, 4), 0);
        assert_eq!(WrapMode::Mirror.apply(-1, 4), 0);
        assert_eq!(WrapMode::Mirror.apply(4, 4), 3);
        assert_eq!(WrapMode::Mirror.apply(8, 4), 0);
    }

    /// The 32-bit remainder and the paired indices agree with `i64::rem_euclid` and two
    /// `apply` calls, across the 32-bit boundary and at the ends of `i64`.
    #[test]
    fn pairs_and_remainders_match_the_plain_forms() {
        let far = [
            i32::MAX as i64,
            i32::MIN as i64,
            i64::MAX,
            i64::MIN,
            1 << 40,
        ];
        for m in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            for n in [1usize, 2, 3, 7, 64, 1000, 1 << 31, (1 << 31) + 5] {
                let near = (-3 * n as i64 - 2..3 * n as i64 + 2).step_by(n.div_ceil(50).max(1));
                let edges = far
                    .iter()
                    .flat_map(|&f| [f, f.saturating_sub(1), f.saturating_add(1)]);
                for i in near.chain(edges) {
                    let plain = |i: i64| {
                        let n = n as i64;
                        match m {
                            WrapMode::Repeat => i.rem_euclid(n) as usize,
                            WrapMode::Clamp => i.clamp(0, n - 1) as usize,
                            WrapMode::Mirror => {
                                let p = i.rem_euclid(2 * n);
                                (if p >= n { 2 * n - 1 - p } else { p }) as usize
                            }
                        }
                    };
                    assert_eq!(m.apply(i, n), plain(i), "{m:?} {i} {n}");
                    let pair = (plain(i), plain(i.wrapping_add(1)));
                    assert_eq!(m.apply_pair(i, n), pair, "{m:?} {i} {n}");
                }
            }
        }
    }
}
