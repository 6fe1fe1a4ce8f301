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
            WrapMode::Repeat => i.rem_euclid(n) as usize,
            WrapMode::Clamp => i.clamp(0, n - 1) as usize,
            WrapMode::Mirror => {
                let p = i.rem_euclid(2 * n);
                (if p >= n { 2 * n - 1 - p } else { p }) as usize
            }
        }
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
}
