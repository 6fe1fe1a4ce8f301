//! Image pyramids built once per texture, in linear space, in parallel: the mipmap (Williams
//! 1983) and the ripmap (every pair of u and v reductions, for axis-aligned anisotropy).
//!
//! Each level is made from the previous one with the separable Lanczos-3 filter of
//! [`super::resample`] (box-filtered levels alias). A side of n texels becomes max(1, ⌈n/2⌉),
//! so non-power-of-two images keep their exact level 0.

use super::resample::{resample_x, resample_y};
use super::{Image, Wrap};

/// Side of the next level down.
#[inline]
pub fn next_side(n: usize) -> usize {
    n.div_ceil(2).max(1)
}

/// Number of levels until both sides reach 1.
pub fn level_count(w: usize, h: usize) -> usize {
    let mut n = 1;
    let (mut w, mut h) = (w, h);
    while w > 1 || h > 1 {
        w = next_side(w);
        h = next_side(h);
        n += 1;
    }
    n
}

/// A mipmap: level 0 is the image, each next level halves both sides.
#[derive(Debug)]
pub struct MipMap {
    /// Levels, finest first.
    pub levels: Vec<Image>,
}

impl MipMap {
    /// Builds every level of `base`.
    pub fn build(base: &Image, wrap: Wrap) -> Self {
        let mut levels = vec![base.clone()];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let x = resample_x(last, next_side(last.width), wrap.u);
            let next = resample_y(&x, next_side(last.height), wrap.v);
            levels.push(next);
        }
        MipMap { levels }
    }

    /// Bytes of texel storage, all levels.
    pub fn memory_bytes(&self) -> usize {
        self.levels
            .iter()
            .map(|l| l.texels.len() * std::mem::size_of::<glam::Vec4>())
            .sum()
    }
}

/// A ripmap: level (i, j) has the width reduced i times and the height j times.
#[derive(Debug)]
pub struct RipMap {
    /// Levels in u.
    pub nu: usize,
    /// Levels in v.
    pub nv: usize,
    /// Level (i, j) at index j · nu + i.
    pub levels: Vec<Image>,
}

impl RipMap {
    /// Builds every (u, v) level of `base`: column 0 by halving heights, then each row of
    /// levels by halving widths.
    pub fn build(base: &Image, wrap: Wrap) -> Self {
        let mut column = vec![base.clone()];
        while let Some(last) = column.last().filter(|l| l.height > 1) {
            column.push(resample_y(last, next_side(last.height), wrap.v));
        }
        let nv = column.len();
        let mut rows: Vec<Vec<Image>> = Vec::with_capacity(nv);
        for first in column {
            let mut row = vec![first];
            while let Some(last) = row.last().filter(|l| l.width > 1) {
                let next = resample_x(last, next_side(last.width), wrap.u);
                row.push(next);
            }
            rows.push(row);
        }
        let nu = rows[0].len();
        RipMap {
            nu,
            nv,
            levels: rows.into_iter().flatten().collect(),
        }
    }

    /// Level (i, j), clamped to the table.
    pub fn level(&self, i: usize, j: usize) -> &Image {
        &self.levels[j.min(self.nv - 1) * self.nu + i.min(self.nu - 1)]
    }

    /// Bytes of texel storage, all levels.
    pub fn memory_bytes(&self) -> usize {
        self.levels
            .iter()
            .map(|l| l.texels.len() * std::mem::size_of::<glam::Vec4>())
            .sum()
    }
}

/// Continuous level for a footprint `len` level-0 texels long: log2, clamped to the pyramid.
#[inline]
pub fn level_of(len: f32, n_levels: usize) -> f32 {
    if len <= 1.0 || !len.is_finite() {
        return 0.0;
    }
    len.log2().min((n_levels - 1) as f32)
}

impl MipMap {
    /// Bilinear lookup of level `l` (clamped) at `uv`.
    #[inline]
    pub fn bilinear(&self, l: usize, uv: glam::Vec2, wrap: Wrap) -> glam::Vec4 {
        let img = &self.levels[l.min(self.levels.len() - 1)];
        let (x, y) = img.uv_to_texel(uv);
        super::bilinear::bilinear_at(img, wrap, x, y)
    }

    /// Trilinear lookup: bilinear on the two levels around continuous level `level`, blended.
    /// Returns the value and the texels read.
    #[inline]
    pub fn trilinear(&self, level: f32, uv: glam::Vec2, wrap: Wrap) -> (glam::Vec4, u64) {
        let l0 = level.floor().max(0.0) as usize;
        let f = level - l0 as f32;
        if f <= 0.0 || l0 + 1 >= self.levels.len() {
            return (self.bilinear(l0, uv, wrap), 4);
        }
        (
            self.bilinear(l0, uv, wrap) * (1.0 - f) + self.bilinear(l0 + 1, uv, wrap) * f,
            8,
        )
    }
}

/// Colour of level `k` of `n` in a level-marker pyramid: red = k / (n − 1), so that linear
/// blending between levels keeps the fractional level readable; green = 1 − red; blue
/// alternates so neighbouring levels stand apart on screen.
pub fn level_marker_color(k: usize, n: usize) -> glam::Vec4 {
    let r = k as f32 / (n.max(2) - 1) as f32;
    glam::Vec4::new(r, 1.0 - r, (k % 2) as f32, 1.0)
}

/// The level a lookup of a level-marker texture read, from its red channel.
pub fn level_from_marker(c: glam::Vec4, n: usize) -> f32 {
    c.x * (n.max(2) - 1) as f32
}

impl MipMap {
    /// A `size` × `size` pyramid whose level k is the constant [`level_marker_color`]: shows
    /// which level each lookup reads (OpenImageIO's `testtex --filtertest` idea).
    pub fn level_markers(size: usize) -> Self {
        let n = level_count(size, size);
        let mut levels = Vec::with_capacity(n);
        let mut side = size;
        for k in 0..n {
            levels.push(Image::filled(side, side, level_marker_color(k, n)));
            side = next_side(side);
        }
        MipMap { levels }
    }
}

impl RipMap {
    /// The ripmap counterpart of [`MipMap::level_markers`]: level (i, j) has the colour of
    /// level min(i, j), the finer of its two reductions.
    pub fn level_markers(size: usize) -> Self {
        let n = level_count(size, size);
        let mut levels = Vec::with_capacity(n * n);
        let sides: Vec<usize> =
            std::iter::successors(Some(size), |&s| (s > 1).then(|| next_side(s))).collect();
        for (j, &h) in sides.iter().enumerate() {
            for (i, &w) in sides.iter().enumerate() {
                levels.push(Image::filled(w, h, level_marker_color(i.min(j), n)));
            }
        }
        RipMap {
            nu: sides.len(),
            nv: sides.len(),
            levels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn non_power_of_two_levels_reach_one_texel() {
        let img = Image::filled(37, 10, Vec4::splat(0.5));
        let m = MipMap::build(&img, Wrap::default());
        let sizes: Vec<(usize, usize)> = m.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(
            sizes,
            vec![(37, 10), (19, 5), (10, 3), (5, 2), (3, 1), (2, 1), (1, 1)]
        );
        assert_eq!(level_count(37, 10), 7);
        assert!(m
            .levels
            .iter()
            .all(|l| l.texels.iter().all(|t| (t.x - 0.5).abs() < 1e-4)));
        let r = RipMap::build(&img, Wrap::default());
        assert_eq!((r.nu, r.nv), (7, 5));
        assert_eq!((r.level(6, 4).width, r.level(6, 4).height), (1, 1));
        assert_eq!((r.level(0, 4).width, r.level(0, 4).height), (37, 1));
    }
}
