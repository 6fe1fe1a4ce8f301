//! Image pyramids built once per texture, in linear space, in parallel: the mipmap (Williams
//! 1983) and the ripmap (every pair of u and v reductions, for axis-aligned anisotropy).
//!
//! Every level is made directly from level 0 with the separable Lanczos-3 filter of
//! [`super::resample`] scaled to the level's reduction (as OpenImageIO's maketx does), never
//! from the level above: a cascade filters each level once more, so coarse levels come out
//! blurrier than the kernel says. Box-filtered levels would alias. A side of n texels becomes
//! max(1, ⌈n/2⌉), so non-power-of-two images keep their exact level 0; a level is reduced from
//! level 0 by its exact size ratio. The price is one pass over level 0 per level (about six
//! times the cascade's work; pyramids are built once per texture, in parallel).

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
    /// Builds every level of `base`, each reduced directly from it.
    pub fn build(base: &Image, wrap: Wrap) -> Self {
        let mut levels = vec![base.clone()];
        let (mut w, mut h) = (base.width, base.height);
        while w > 1 || h > 1 {
            (w, h) = (next_side(w), next_side(h));
            let x = resample_x(base, w, wrap.u);
            levels.push(resample_y(&x, h, wrap.v));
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

/// `img` halved in x (`x`) or y by a two-texel box: texel k is the mean of texels 2k and
/// 2k + 1, the last one repeated at an odd edge.
pub fn box_half(img: &Image, x: bool) -> Image {
    let (w, h) = if x {
        (next_side(img.width), img.height)
    } else {
        (img.width, next_side(img.height))
    };
    let at =
        |i: usize, j: usize| img.texels[j.min(img.height - 1) * img.width + i.min(img.width - 1)];
    let texels = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            if x {
                0.5 * (at(2 * i, j) + at(2 * i + 1, j))
            } else {
                0.5 * (at(i, 2 * j) + at(i, 2 * j + 1))
            }
        })
        .collect();
    Image {
        width: w,
        height: h,
        channels: img.channels,
        texels,
    }
}

impl MipMap {
    /// Every level of `base` by a 2 × 2 box cascade (each level from the one above, as
    /// OpenImageIO's `maketx --filter box` does): blurrier than [`MipMap::build`] and aliasing
    /// more, for comparing texture systems on the levels others make.
    pub fn build_box(base: &Image) -> Self {
        let mut levels = vec![base.clone()];
        while levels.last().is_some_and(|l| l.width > 1 || l.height > 1) {
            let l = levels.last().unwrap_or(base);
            let next = box_half(&box_half(l, true), false);
            levels.push(next);
        }
        MipMap { levels }
    }
}

impl RipMap {
    /// Every (u, v) level of `base` by box cascades in x, then in y.
    pub fn build_box(base: &Image) -> Self {
        let mut columns = vec![base.clone()];
        while columns.last().is_some_and(|l| l.width > 1) {
            let next = box_half(columns.last().unwrap_or(base), true);
            columns.push(next);
        }
        let nu = columns.len();
        let mut rows: Vec<Vec<Image>> = vec![columns];
        while rows.last().is_some_and(|r| r[0].height > 1) {
            let next = rows
                .last()
                .map(|r| r.iter().map(|l| box_half(l, false)).collect())
                .unwrap_or_default();
            rows.push(next);
        }
        let nv = rows.len();
        RipMap {
            nu,
            nv,
            levels: rows.into_iter().flatten().collect(),
        }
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
    /// Builds every (u, v) level of `base`, each reduced directly from it: level 0 reduced in
    /// x to each width, each of those reduced in y to each height.
    pub fn build(base: &Image, wrap: Wrap) -> Self {
        let sides = |n: usize| -> Vec<usize> {
            std::iter::successors(Some(n), |&s| (s > 1).then(|| next_side(s))).collect()
        };
        let (widths, heights) = (sides(base.width), sides(base.height));
        let columns: Vec<Image> = widths
            .iter()
            .map(|&w| {
                if w == base.width {
                    base.clone()
                } else {
                    resample_x(base, w, wrap.u)
                }
            })
            .collect();
        let mut levels = Vec::with_capacity(widths.len() * heights.len());
        for &h in &heights {
            for col in &columns {
                levels.push(if h == base.height {
                    col.clone()
                } else {
                    resample_y(col, h, wrap.v)
                });
            }
        }
        RipMap {
            nu: widths.len(),
            nv: heights.len(),
            levels,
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

/// `floor(level).max(0.0) as usize`: the finer of the two levels around continuous `level`.
/// A level in [0, 2²³) (every level a lookup computes) is truncated in one instruction; the
/// saturating `as` and [`super::round::floor`]'s cases for NaN, ±0 and large values cost a
/// tenth of a batched trilinear lookup.
#[inline(always)]
pub fn level_index(level: f32) -> usize {
    if (0.0..8_388_608.0).contains(&level) {
        // SAFETY: the value is finite and in [0, 2²³), so it fits in an i32.
        unsafe { level.to_int_unchecked::<i32>() as usize }
    } else {
        super::round::floor(level).max(0.0) as usize
    }
}

/// Continuous `level` split into its finer level, [`level_index`], and the fraction past it.
#[inline(always)]
pub fn split_level(level: f32) -> (usize, f32) {
    let l0 = level_index(level);
    (l0, level - super::round::dim_f32(l0))
}

/// Below this weight a level is left out of a two-level blend: it changes the result by less
/// than 0.1% of the difference between the levels, yet would cost up to 4× the other level's
/// reads (the finer one) — without it, footprints whose level is an integer up to rounding
/// read both.
pub const LEVEL_EPSILON: f32 = 1.0 / 1024.0;

/// `eval` on the two levels around continuous `level` of an `n`-level pyramid, blended
/// linearly (`area`'s blend; EWA sets both levels up before summing either, so it takes
/// [`blend_weights`] and blends the same way). Returns the value and the levels read.
pub fn blend_levels(
    level: f32,
    n: usize,
    mut eval: impl FnMut(usize) -> glam::Vec4,
) -> (glam::Vec4, u64) {
    match blend_weights(level, n) {
        (l0, f, true) => (eval(l0) * (1.0 - f) + eval(l0 + 1) * f, 2),
        (l0, _, false) => (eval(l0), 1),
    }
}

/// The levels [`blend_levels`] reads for continuous `level` of an `n`-level pyramid: the finer
/// level, the coarser one's weight, and whether the coarser one is read at all.
pub fn blend_weights(level: f32, n: usize) -> (usize, f32, bool) {
    let (mut l0, mut f) = split_level(level);
    if f < LEVEL_EPSILON {
        f = 0.0;
    } else if f > 1.0 - LEVEL_EPSILON && l0 + 1 < n {
        l0 += 1;
        f = 0.0;
    }
    (l0, f, f > 0.0 && l0 + 1 < n)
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
    /// Returns the value and the texels read. Batches go through [`MipMap::trilinear_taps`] and
    /// [`MipMap::trilinear_gather`] instead (the same bits); one lookup alone is faster here,
    /// where a single level needs one corner set, not two.
    #[inline(always)]
    pub fn trilinear(&self, level: f32, uv: glam::Vec2, wrap: Wrap) -> (glam::Vec4, u64) {
        let (l0, f) = split_level(level);
        if f <= 0.0 || l0 + 1 >= self.levels.len() {
            return (self.bilinear(l0, uv, wrap), 4);
        }
        let (fine, coarse) = bilinear_pair(&self.levels[l0], &self.levels[l0 + 1], uv, wrap);
        (fine * (1.0 - f) + coarse * f, 8)
    }
}

/// Where one trilinear lookup reads and how it blends, found before any texel is loaded, so
/// that a batch of lookups can prefetch all their texels first
/// ([`MipMap::trilinear_taps`], [`MipMap::trilinear_gather`]).
#[derive(Clone, Copy, Debug)]
pub struct TrilinearTaps {
    /// The finer and the coarser level (the same level when only one is read).
    levels: [usize; 2],
    /// Each level's four corner texels (row-major indices), in [`corner_indices`]' order.
    texels: [[usize; 4]; 2],
    /// Bilinear fractions: fine x, fine y, coarse x, coarse y.
    frac: glam::Vec4,
    /// The coarser level's blend weight, when two levels are read.
    blend: Option<f32>,
}

impl MipMap {
    /// The taps of [`MipMap::trilinear`]`(level, uv, wrap)`: gathered by
    /// [`MipMap::trilinear_gather`], they give its value and texel count bit for bit.
    #[inline(always)]
    pub fn trilinear_taps(&self, level: f32, uv: glam::Vec2, wrap: Wrap) -> TrilinearTaps {
        let (l0, f) = split_level(level);
        let (levels, blend) = if f <= 0.0 || l0 + 1 >= self.levels.len() {
            let l = l0.min(self.levels.len() - 1);
            ([l, l], None)
        } else {
            ([l0, l0 + 1], Some(f))
        };
        let (a, b) = (&self.levels[levels[0]], &self.levels[levels[1]]);
        let (frac, i) = pair_coords(a, b, uv);
        TrilinearTaps {
            levels,
            texels: [
                corner_indices(a, wrap, i[0], i[1]),
                corner_indices(b, wrap, i[2], i[3]),
            ],
            frac,
            blend,
        }
    }

    /// Brings the cache lines `taps` will read toward L1 (a hint: no effect on results).
    #[inline(always)]
    pub fn prefetch_taps(&self, taps: &TrilinearTaps) {
        let n = if taps.blend.is_some() { 2 } else { 1 };
        for k in 0..n {
            let img = &self.levels[taps.levels[k]];
            img.prefetch(taps.texels[k][0]);
            img.prefetch(taps.texels[k][2]);
        }
    }

    /// The trilinear value and texels read of `taps`.
    #[inline(always)]
    pub fn trilinear_gather(&self, taps: &TrilinearTaps) -> (glam::Vec4, u64) {
        let load = |k: usize| {
            let t = &self.levels[taps.levels[k]].texels;
            taps.texels[k].map(|i| t[i])
        };
        let fine = mix(load(0), taps.frac.x, taps.frac.y);
        match taps.blend {
            None => (fine, 4),
            Some(f) => {
                let coarse = mix(load(1), taps.frac.z, taps.frac.w);
                (fine * (1.0 - f) + coarse * f, 8)
            }
        }
    }
}

/// Both levels' bilinear fractions and lower-left texel coordinates of `uv`, in one set of
/// four lanes: exactly what [`super::bilinear::bilinear_at`] computes per level.
#[inline(always)]
fn pair_coords(a: &Image, b: &Image, uv: glam::Vec2) -> (glam::Vec4, [i64; 4]) {
    use glam::Vec4;
    let (u, v) = (uv.x, 1.0 - uv.y);
    let size = Vec4::new(
        super::round::dim_f32(a.width),
        super::round::dim_f32(a.height),
        super::round::dim_f32(b.width),
        super::round::dim_f32(b.height),
    );
    let p = Vec4::new(u, v, u, v) * size - Vec4::splat(0.5);
    let p0 = super::round::floor4(p);
    (p - p0, super::round::to_i64x4(p0))
}

/// The row-major indices of the four texels from (x0, y0) of `img` to (x0 + 1, y0 + 1),
/// wrapped.
#[inline(always)]
fn corner_indices(img: &Image, wrap: Wrap, x0: i64, y0: i64) -> [usize; 4] {
    // All four inside the image (the common case): one test, no wrapping.
    if x0 >= 0 && y0 >= 0 && x0 + 1 < img.width as i64 && y0 + 1 < img.height as i64 {
        let (w, a) = (img.width, y0 as usize * img.width + x0 as usize);
        return [a, a + 1, a + w, a + w + 1];
    }
    let xa = wrap.u.apply(x0, img.width);
    let xb = wrap.u.apply(x0 + 1, img.width);
    let ya = wrap.v.apply(y0, img.height) * img.width;
    let yb = wrap.v.apply(y0 + 1, img.height) * img.width;
    [ya + xa, ya + xb, yb + xa, yb + xb]
}

/// Bilinear lookups of `uv` on two levels at once: both levels' texel coordinates, floors and
/// fractions in one set of four lanes, then all eight texel loads issued together (two calls
/// to [`super::bilinear::bilinear_at`] left the second level's loads waiting behind the first
/// level's arithmetic). Each lane computes exactly what `bilinear_at` computes, so the two
/// values are bit-identical to its.
#[inline(always)]
fn bilinear_pair(a: &Image, b: &Image, uv: glam::Vec2, wrap: Wrap) -> (glam::Vec4, glam::Vec4) {
    let (frac, i) = pair_coords(a, b, uv);
    let ta = corner_indices(a, wrap, i[0], i[1]).map(|k| a.texels[k]);
    let tb = corner_indices(b, wrap, i[2], i[3]).map(|k| b.texels[k]);
    (mix(ta, frac.x, frac.y), mix(tb, frac.z, frac.w))
}

/// Four corner texels ([`corner_indices`]' order) blended by fractions (fx, fy), in
/// `bilinear_at`'s order.
#[inline(always)]
fn mix(t: [glam::Vec4; 4], fx: f32, fy: f32) -> glam::Vec4 {
    let top = t[0] * (1.0 - fx) + t[1] * fx;
    let bottom = t[2] * (1.0 - fx) + t[3] * fx;
    top * (1.0 - fy) + bottom * fy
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
    fn level_index_and_dim_match_the_plain_conversions() {
        let edge = 8_388_608.0f32;
        for x in [
            f32::NAN,
            f32::NEG_INFINITY,
            -1.5,
            -0.0,
            0.0,
            0.999_999_9,
            1.0,
            3.75,
            edge.next_down(),
            edge,
            1e30,
            f32::INFINITY,
        ] {
            assert_eq!(
                level_index(x),
                super::super::round::floor(x).max(0.0) as usize,
                "{x}"
            );
        }
        for n in [
            0usize,
            1,
            1023,
            (1 << 24) + 1,
            (1 << 53) + 1,
            usize::MAX >> 1,
        ] {
            assert_eq!(
                super::super::round::dim_f32(n).to_bits(),
                (n as f32).to_bits(),
                "{n}"
            );
        }
    }

    /// Normalised 1D Lanczos-3 weights (f64) of output texel `j` of a reduction n → m.
    fn weights(n: usize, m: usize, j: usize) -> Vec<(i64, f64)> {
        let s = n as f64 / m as f64;
        let c = (j as f64 + 0.5) * s;
        let l3 = |x: f64| {
            let x = x.abs();
            if x < 1e-9 {
                1.0
            } else if x >= 3.0 {
                0.0
            } else {
                let p = std::f64::consts::PI * x;
                3.0 * p.sin() * (p / 3.0).sin() / (p * p)
            }
        };
        let lo = (c - 3.0 * s).floor() as i64;
        let hi = (c + 3.0 * s).ceil() as i64;
        let w: Vec<(i64, f64)> = (lo..hi)
            .map(|i| (i, l3((i as f64 + 0.5 - c) / s)))
            .collect();
        let sum: f64 = w.iter().map(|x| x.1).sum();
        w.into_iter().map(|(i, x)| (i, x / sum)).collect()
    }

    /// Level k of the mipmap (and ripmap level (k, k)) is the 2D Lanczos-3 reduction of level 0
    /// by its size ratio, computed here independently in f64 as one 2D sum.
    #[test]
    fn every_level_is_a_direct_lanczos3_reduction_of_level_0() {
        let (w, h) = (40usize, 24usize);
        let mut img = Image::filled(w, h, Vec4::ONE);
        let mut state = 12345u32;
        for t in &mut img.texels {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            *t = Vec4::new((state >> 8) as f32 / 16_777_216.0, 0.5, 0.25, 1.0);
        }
        let wrap = Wrap::default();
        let m = MipMap::build(&img, wrap);
        let r = RipMap::build(&img, wrap);
        let mut worst = 0.0f64;
        for (k, level) in m.levels.iter().enumerate().skip(1) {
            for y in 0..level.height {
                let wy = weights(h, level.height, y);
                for x in 0..level.width {
                    let wx = weights(w, level.width, x);
                    let mut want = 0.0f64;
                    for &(j, b) in &wy {
                        for &(i, a) in &wx {
                            let t = img.texel(wrap.u.apply(i, w), wrap.v.apply(j, h));
                            want += a * b * t.x as f64;
                        }
                    }
                    let got = level.texel(x, y).x as f64;
                    worst = worst.max((got - want).abs());
                    let rip = r.level(k, k).texel(x, y).x as f64;
                    assert!((rip - want).abs() < 1e-5, "ripmap ({k}, {k}) at ({x}, {y})");
                }
            }
        }
        assert!(worst < 1e-5, "largest difference {worst}");
    }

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
