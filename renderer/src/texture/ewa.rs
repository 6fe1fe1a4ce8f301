//! Elliptical weighted average (Greene & Heckbert 1986; Heckbert 1989): a Gaussian over the
//! footprint ellipse, evaluated on the two mipmap levels around the minor axis's level and
//! blended. Eccentricity is clamped at `max_anisotropy` (the minor axis grows), which bounds
//! the texels read; weights come from a lookup table indexed by r². Magnified footprints
//! (smaller than a texel in every direction) are reconstructed bilinearly.
//!
//! The kernel is pbrt-v4's exp(−α r²) − exp(−α): it falls to zero at the ellipse's edge
//! (r = 1) instead of jumping from e^(−α) to 0 there. α is the texture's `ewa_alpha`.

use super::ellipse::Ellipse;
use super::pyramid::{blend_weights, level_of, MipMap};
use super::round::{ceil_to_int, floor};
use super::{FilterStats, Image, ImageTexture, TextureFilter, UvFootprint, Wrap};
use glam::{Vec2, Vec4};
use std::sync::OnceLock;

/// Default falloff of the Gaussian (pbrt-v4's and Heckbert's α = 2): weight
/// exp(−α r²) − exp(−α) for r² < 1 (r = 1 on the ellipse).
pub const DEFAULT_ALPHA: f32 = 2.0;
const LUT_SIZE: usize = 256;

/// The kernel's weight at squared radius `r2` (< 1) for falloff `alpha`.
#[inline]
pub fn ewa_weight(r2: f32, alpha: f32) -> f32 {
    (-alpha * r2).exp() - (-alpha).exp()
}

/// The default kernel tabulated over r² (other α values evaluate the exponential).
fn weight_lut() -> &'static [f32; LUT_SIZE] {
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
        img.width as f32 / base.width as f32,
        img.height as f32 / base.height as f32,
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

/// Rows an ellipse's texels are gathered in at a time: each batch's spans are all found (and
/// their texels prefetched) before any is summed. Found one row at a time, each row's chain of
/// square root, two divisions and roundings waited behind the previous row's summation and a
/// mispredicted loop exit; cache-resident lookups at anisotropy 16 spent 40 cycles per texel.
const ROW_BATCH: usize = 64;

/// A texel span of one row of an ellipse on a level: row `y` (unwrapped), columns `x0..=x1`.
#[derive(Clone, Copy, Default)]
struct Span {
    y: i64,
    x0: i64,
    x1: i64,
}

/// The footprint ellipse on one level in implicit form, a dx² + b dx dy + cc dy² < 1 around
/// centre `c` (texel units of the level), with the rows it covers.
pub struct Conic {
    c: Vec2,
    a: f32,
    b: f32,
    cc: f32,
    y0: i64,
    y1: i64,
}

impl Conic {
    /// The ellipse with centre `c` and semi-axis vectors `major`, `minor`: M = Σ axis axisᵀ /
    /// |axis|⁴.
    pub fn new(c: Vec2, major: Vec2, minor: Vec2) -> Self {
        let (la2, lb2) = (major.length_squared(), minor.length_squared());
        let a = major.x * major.x / (la2 * la2) + minor.x * minor.x / (lb2 * lb2);
        let b = 2.0 * (major.x * major.y / (la2 * la2) + minor.x * minor.y / (lb2 * lb2));
        let cc = major.y * major.y / (la2 * la2) + minor.y * minor.y / (lb2 * lb2);
        let ey = (major.y * major.y + minor.y * minor.y).sqrt();
        Conic {
            c,
            a,
            b,
            cc,
            y0: ceil_to_int(c.y - ey - 0.5) as i64,
            y1: floor(c.y + ey - 0.5) as i64,
        }
    }

    /// Fills `out` with the non-empty spans of rows `from..` (at most [`ROW_BATCH`]),
    /// prefetching their texels on `img`; returns the count and the next row to do.
    fn spans(
        &self,
        img: &Image,
        wrap: Wrap,
        from: i64,
        out: &mut [Span; ROW_BATCH],
    ) -> (usize, i64) {
        let mut n = 0;
        let mut y = from;
        while y <= self.y1 && n < ROW_BATCH {
            let dy = y as f32 + 0.5 - self.c.y;
            // Row span: a dx² + b dy dx + cc dy² − 1 < 0.
            let (qb, qc) = (self.b * dy, self.cc * dy * dy - 1.0);
            let disc = qb * qb - 4.0 * self.a * qc;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                let (dx0, dx1) = ((-qb - sq) / (2.0 * self.a), (-qb + sq) / (2.0 * self.a));
                let x0 = ceil_to_int(self.c.x + dx0 - 0.5) as i64;
                let x1 = floor(self.c.x + dx1 - 0.5) as i64;
                if x0 <= x1 {
                    prefetch_span(img, wrap, y, x0, x1);
                    out[n] = Span { y, x0, x1 };
                    n += 1;
                }
            }
            y += 1;
        }
        (n, y)
    }
}

/// Asks for the cache lines of row `y`'s texels `x0..=x1` (ends wrapped; a wrapped span
/// prefetches only its ends). Texels are 16 bytes, so every fourth is on a new line.
#[inline]
fn prefetch_span(img: &Image, wrap: Wrap, y: i64, x0: i64, x1: i64) {
    let row = wrap.v.apply(y, img.height) * img.width;
    if x0 >= 0 && x1 < img.width as i64 {
        let mut x = x0;
        while x < x1 {
            prefetch(&img.texels[row + x as usize]);
            x += 4;
        }
        prefetch(&img.texels[row + x1 as usize]);
    } else {
        prefetch(&img.texels[row + wrap.u.apply(x0, img.width)]);
        prefetch(&img.texels[row + wrap.u.apply(x1, img.width)]);
    }
}

/// A hint to bring `t`'s cache line into L1; no effect on results.
#[inline(always)]
fn prefetch(t: &Vec4) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and writes nothing; `t` is a live reference anyway.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((t as *const Vec4).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = t;
}

/// A running Gaussian-weighted sum over one level.
struct Sum {
    acc: Vec4,
    wsum: f32,
    n: u64,
}

impl Sum {
    /// Adds the texels of `spans` whose centres fall inside `q`, row by row, left to right.
    fn add(&mut self, img: &Image, wrap: Wrap, q: &Conic, spans: &[Span], alpha: f32) {
        let use_lut = alpha == DEFAULT_ALPHA;
        let lut = weight_lut();
        for s in spans {
            let dy = s.y as f32 + 0.5 - q.c.y;
            let yy = wrap.v.apply(s.y, img.height);
            let row = &img.texels[yy * img.width..(yy + 1) * img.width];
            // A row span inside the image (the common case) indexes the row directly.
            let inside = s.x0 >= 0 && s.x1 < img.width as i64;
            let ccdy2 = q.cc * dy * dy;
            for x in s.x0..=s.x1 {
                let dx = x as f32 + 0.5 - q.c.x;
                let r2 = q.a * dx * dx + q.b * dx * dy + ccdy2;
                if r2 >= 1.0 {
                    continue;
                }
                let w = if use_lut {
                    lut[((r2 * LUT_SIZE as f32) as usize).min(LUT_SIZE - 1)]
                } else {
                    ewa_weight(r2, alpha)
                };
                let t = if inside {
                    row[x as usize]
                } else {
                    row[wrap.u.apply(x, img.width)]
                };
                self.acc += t * w;
                self.wsum += w;
                self.n += 1;
            }
        }
    }
}

/// One level's share of an EWA lookup: its conic, running sum, the first batch of spans
/// (found, and prefetched, before either level is summed) and where the next batch starts.
struct LevelWork<'a> {
    img: &'a Image,
    q: Conic,
    sum: Sum,
    spans: [Span; ROW_BATCH],
    n: usize,
    next: i64,
}

impl<'a> LevelWork<'a> {
    fn start(img: &'a Image, wrap: Wrap, c: Vec2, major: Vec2, minor: Vec2) -> Self {
        let q = Conic::new(c, major, minor);
        let mut spans = [Span::default(); ROW_BATCH];
        let (n, next) = q.spans(img, wrap, q.y0, &mut spans);
        LevelWork {
            img,
            q,
            sum: Sum {
                acc: Vec4::ZERO,
                wsum: 0.0,
                n: 0,
            },
            spans,
            n,
            next,
        }
    }

    /// Sums every batch; returns (value, texels read).
    fn finish(mut self, wrap: Wrap, alpha: f32) -> (Vec4, u64) {
        loop {
            self.sum
                .add(self.img, wrap, &self.q, &self.spans[..self.n], alpha);
            if self.next > self.q.y1 {
                break;
            }
            (self.n, self.next) = self.q.spans(self.img, wrap, self.next, &mut self.spans);
        }
        let Sum { acc, wsum, n } = self.sum;
        if wsum > 0.0 {
            (acc / wsum, n)
        } else {
            let c = self.q.c;
            (super::bilinear::bilinear_at(self.img, wrap, c.x, c.y), 4)
        }
    }
}

/// Gaussian-weighted sum over the texels whose centres fall inside the ellipse on `img`.
/// Returns (value, texels read).
pub fn ewa_level(
    img: &Image,
    wrap: Wrap,
    c: Vec2,
    major: Vec2,
    minor: Vec2,
    alpha: f32,
) -> (Vec4, u64) {
    LevelWork::start(img, wrap, c, major, minor).finish(wrap, alpha)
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
        e.minor_len() * (LEVEL_BIAS + lod_bias).exp2(),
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
        let work = |l: usize| {
            let img = &mip.levels[l];
            let (c, ma, mi) = ellipse_at_level(&e, &tex.image, img, 1.0);
            LevelWork::start(img, tex.wrap, c, ma, mi)
        };
        // Both levels' first rows are found and prefetched before either is summed.
        let fine = work(l0);
        let coarse = two.then(|| work(l0 + 1));
        let (v, mut total) = fine.finish(tex.wrap, tex.ewa_alpha);
        let (v, levels) = match coarse {
            Some(w) => {
                let (vc, n) = w.finish(tex.wrap, tex.ewa_alpha);
                total += n;
                (v * (1.0 - f) + vc * f, 2)
            }
            None => (v, 1),
        };
        stats.record(total, levels, e.clamped);
        v
    }
}
