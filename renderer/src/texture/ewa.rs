//! Elliptical weighted average (Greene & Heckbert 1986; Heckbert 1989): a Gaussian over the
//! footprint ellipse, evaluated on the two mipmap levels around the minor axis's level and
//! blended. Eccentricity is clamped at `max_anisotropy` (the minor axis grows), which bounds
//! the texels read; weights come from a lookup table indexed by r². Magnified footprints
//! (smaller than a texel in every direction) are reconstructed bilinearly.
//!
//! The kernel is pbrt-v4's exp(−α r²) − exp(−α): it falls to zero at the ellipse's edge
//! (r = 1) instead of jumping from e^(−α) to 0 there. α is the texture's `ewa_alpha`.

use super::ellipse::Ellipse;
use super::ewa_sum::{span_buf, Conic, LevelWork};
use super::pyramid::{blend_weights, level_of, MipMap};
use super::round::{dim_f32, exp2};
use super::{FilterStats, Image, ImageTexture, TextureFilter, UvFootprint, Wrap};
use glam::{Vec2, Vec4};
use std::sync::OnceLock;

/// Default falloff of the Gaussian (pbrt-v4's and Heckbert's α = 2): weight
/// exp(−α r²) − exp(−α) for r² < 1 (r = 1 on the ellipse).
pub const DEFAULT_ALPHA: f32 = 2.0;
/// Entries of the default kernel's table over r² ∈ [0, 1).
pub const LUT_SIZE: usize = 256;

/// The kernel's weight at squared radius `r2` (< 1) for falloff `alpha`.
#[inline]
pub fn ewa_weight(r2: f32, alpha: f32) -> f32 {
    (-alpha * r2).exp() - (-alpha).exp()
}

/// The default kernel tabulated over r² (other α values evaluate the exponential).
pub fn weight_lut() -> &'static [f32; LUT_SIZE] {
    static LUT: OnceLock<[f32; LUT_SIZE]> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut t = [0.0; LUT_SIZE];
        for (i, w) in t.iter_mut().enumerate() {
            let r2 = (i as f32 + 0.5) / LUT_SIZE as f32;
            *w = ewa_weight(r2, DEFAULT_ALPHA);
        }
        t
    })
}

/// EWA filter.
pub struct Ewa;

/// The ellipse on level image `img`: centre and semi-axes in that level's texels, each at
/// least `min_axis` long (EWA needs 1: a narrower ellipse could fall between texel centres),
/// the minor at most 2.
pub fn ellipse_at_level(
    e: &Ellipse,
    base: &Image,
    img: &Image,
    min_axis: f32,
) -> (Vec2, Vec2, Vec2) {
    let s = Vec2::new(
        dim_f32(img.width) / dim_f32(base.width),
        dim_f32(img.height) / dim_f32(base.height),
    );
    let grow = |v: Vec2, fallback: Vec2| {
        let v = v * s;
        let l = v.length();
        if l >= min_axis {
            v
        } else if l > 0.0 {
            v * (min_axis / l)
        } else {
            fallback * min_axis
        }
    };
    let mut major = grow(e.major, Vec2::X);
    let mut minor = grow(e.minor, Vec2::new(-major.y, major.x).normalize());
    // Past the coarsest level the ellipse can stay large; its average is that level's, so
    // shrink it (keeping its shape) rather than summing thousands of wrapped texels.
    let lb = minor.length();
    if lb > 2.0 {
        major *= 2.0 / lb;
        minor *= 2.0 / lb;
    }
    (e.center * s, major, minor)
}

/// Levels coarser than the one where the minor semi-axis spans one texel (Heckbert's and
/// pbrt-v4's choice) that EWA reads by default: −1, the level where it spans two (a texture's
/// `lod_bias` adds to it).
///
/// Each level is already Lanczos-filtered at its own scale, so the Gaussian over a coarse level
/// blurs twice; one level finer the pyramid's share of the blur shrinks. Measured at pixel
/// centres against the box-filtered ground truths (`weft render --sampler center --spp 1
/// --filter ewa --lod-bias B`), RMSE at offsets 0 / −0.5 / −1: grazing 0.0188 / 0.0186 /
/// 0.0191 (35 / 49 / 55 texels), zone plate 0.0322 / 0.0216 / 0.0212 (19 / 20 / 17), mirror
/// 0.0394 / 0.0362 / 0.0291 (37 / 60 / 79). −1 is the only offset at which EWA beats Feline's
/// probes (`aniso`) on all three.
pub const LEVEL_BIAS: f32 = -1.0;

/// The continuous level EWA uses for ellipse `e` on `mip`, `lod_bias` levels coarser than
/// the minor axis's.
pub fn ewa_level_of(e: &Ellipse, mip: &MipMap, lod_bias: f32) -> f32 {
    level_of(
        e.minor_len() * exp2(LEVEL_BIAS + lod_bias),
        mip.levels.len(),
    )
}

impl TextureFilter for Ewa {
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4 {
        lookup_with(tex, fp, u, stats, rows8_available())
    }
}

/// [`Ewa`]'s lookup, on the eight-lane path where `rows8` is set and it applies (`rows8`
/// must only be set where the CPU has AVX2): the same bits either way, which the fast-path
/// tests check by calling both.
pub(super) fn lookup_with(
    tex: &ImageTexture,
    fp: &UvFootprint,
    u: Vec4,
    stats: &mut FilterStats,
    rows8: bool,
) -> Vec4 {
    let Some(mip) = &tex.mip else {
        return super::bilinear::Bilinear.lookup(tex, fp, u, stats);
    };
    let e = Ellipse::from_footprint(fp, tex.image.width, tex.image.height, tex.max_anisotropy);
    // Magnification (the whole ellipse within a texel): only reconstruction is left to do,
    // and a Gaussian at least a texel wide would just blur.
    if e.major_len() < 1.0 {
        return super::bilinear::Bilinear.lookup(tex, fp, u, stats);
    }
    let level = ewa_level_of(&e, mip, tex.lod_bias);
    let (l0, f, two) = blend_weights(level, mip.levels.len());
    let at = |l: usize| ellipse_at_level(&e, &tex.image, &mip.levels[l], 1.0);
    let (v, total) = sum_levels(tex, (l0, f, two), at, rows8);
    stats.record(total, 1 + u64::from(two), e.clamped);
    v
}

/// Whether lookups take the eight-lane path (`ewa_rows8`): where the CPU has AVX2.
pub(super) fn rows8_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    return super::ewa_rows8::available();
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// EWA on level `l0` of `tex`'s pyramid, blended with weight `f` with level `l0 + 1` when
/// `two`, `at` giving each level's ellipse. Both levels' first rows are found and prefetched
/// before either is summed. `rows8` takes the eight-lane path where it applies (it must only
/// be set where the CPU has AVX2; it gives the same bits as the four-lane path). Returns the
/// value and the texels read.
fn sum_levels(
    tex: &ImageTexture,
    (l0, f, two): (usize, f32, bool),
    at: impl Fn(usize) -> (Vec2, Vec2, Vec2),
    rows8: bool,
) -> (Vec4, u64) {
    let mip = tex.mip.as_ref().expect("EWA sums a pyramid's levels");
    let (mut fine_buf, mut coarse_buf) = (span_buf(), span_buf());
    #[cfg(target_arch = "x86_64")]
    let (mut fine_groups, mut coarse_groups) =
        (super::ewa_rows8::group_buf(), super::ewa_rows8::group_buf());
    let (wrap, alpha) = (tex.wrap, tex.ewa_alpha);
    let start = |l: usize, spans, groups| {
        let img = &mip.levels[l];
        let (c, major, minor) = at(l);
        let q = Conic::new(img, wrap, c, major, minor);
        #[cfg(target_arch = "x86_64")]
        if rows8 && super::ewa_rows8::applies(&q, img, alpha) {
            // SAFETY: the caller sets `rows8` only where the CPU has AVX2.
            return Work::Rows8(unsafe { super::ewa_rows8::Level8::start(img, wrap, q, groups) });
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (rows8, groups);
        Work::Rows4(LevelWork::start(img, wrap, q, spans))
    };
    #[cfg(target_arch = "x86_64")]
    let (fine, coarse) = (&mut fine_groups, &mut coarse_groups);
    #[cfg(not(target_arch = "x86_64"))]
    let (fine, coarse) = ((), ());
    let fine = start(l0, &mut fine_buf, fine);
    let coarse = two.then(|| start(l0 + 1, &mut coarse_buf, coarse));
    let (v, mut total) = fine.finish(wrap, alpha);
    match coarse {
        Some(w) => {
            let (vc, n) = w.finish(wrap, alpha);
            total += n;
            (v * (1.0 - f) + vc * f, total)
        }
        None => (v, total),
    }
}

/// One level's work on either path.
enum Work<'a> {
    /// The eight-lane path (`ewa_rows8`).
    #[cfg(target_arch = "x86_64")]
    Rows8(super::ewa_rows8::Level8<'a>),
    /// The four-lane path (`ewa_sum`).
    Rows4(LevelWork<'a>),
}

impl Work<'_> {
    /// Sums the level: (value, texels read).
    fn finish(self, wrap: Wrap, alpha: f32) -> (Vec4, u64) {
        match self {
            // SAFETY: a `Level8` is only started where the CPU has AVX2.
            #[cfg(target_arch = "x86_64")]
            Work::Rows8(w) => unsafe { w.finish(wrap) },
            Work::Rows4(w) => w.finish(wrap, alpha),
        }
    }
}
