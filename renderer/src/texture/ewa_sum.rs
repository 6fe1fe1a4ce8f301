//! EWA's weighted sum over one pyramid level: the footprint ellipse in implicit form, the
//! texel span of each row it covers, and the Gaussian-weighted sum over those texels.
//!
//! Rows are found in batches, four at a time in SIMD lanes, and each batch's texels are
//! prefetched before any is summed; texels are weighted four at a time too, and four short
//! spans in a row (at most four texels each, an eccentric ellipse's at most angles) are
//! weighted together, a lane per span, without a loop per span. Found and summed
//! one row and one texel at a time, each row's chain of square root, two divisions and
//! roundings waited behind the previous row's sum and a mispredicted loop exit: 40 cycles per
//! texel even with the texture in cache, and twice that when every row missed it. The sum
//! itself is unchanged, texel by texel in the same order, so results are bit-identical to the
//! one-at-a-time loop (`fast_path_tests.rs` holds it as the reference).
//!
//! Where the CPU has AVX2, `ewa_rows8.rs` takes most levels instead, with the same bits; this
//! file is the path for other CPUs and for the levels and rows that one leaves aside.

use super::ewa::{ewa_weight, weight_lut, DEFAULT_ALPHA, LUT_SIZE};
use super::round::{ceil4_to_int, ceil_to_int, dim_f32, floor, floor4, sqrt4, to_i64x4};
use super::{Image, Wrap, WrapMode};
use glam::{Vec2, Vec4};
use std::mem::MaybeUninit;

/// Rows in one batch: found and prefetched together, then summed.
const ROW_BATCH: usize = 64;

/// A texel span of one row of an ellipse on a level: row `y` (unwrapped), the index of its
/// wrapped row's first texel, columns `x0..=x1` (unwrapped), and `col`, the wrapped column of
/// `x0` when the whole span lies in one copy of the image (its texels contiguous in the row),
/// else −1.
#[derive(Clone, Copy)]
pub struct Span {
    pub(super) y: i64,
    pub(super) row: usize,
    pub(super) x0: i64,
    pub(super) x1: i64,
    pub(super) col: i64,
}

/// Whole periods of a repeating axis to take off its texel indices so that an ellipse's
/// centre falls in the first copy of the image. A lookup far out on a tiled floor then finds
/// its spans inside one copy without an `i64` division per row, and sums them with the
/// in-row loop instead of wrapping every texel (on `scenes/default.toml` the wrapping loop
/// had been 13% of the render). Other wrap modes take nothing off.
#[derive(Clone, Copy)]
pub(super) struct Tile {
    pub(super) shift: i64,
    pub(super) n: i64,
    pub(super) repeat: bool,
}

impl Tile {
    /// The periods of an axis of `n` texels in `mode` around centre `centre` (texel units).
    fn new(mode: WrapMode, centre: f32, n: usize) -> Self {
        let nf = dim_f32(n);
        let n = n as i64;
        let repeat = mode == WrapMode::Repeat;
        // The shift is only a guess, which `local` checks: a float division (no `i64` one),
        // and `as` saturates (NaN to 0).
        let shift = if repeat && !(0.0..nf).contains(&centre) {
            (floor(centre / nf) as i64).saturating_mul(n)
        } else {
            0
        };
        Tile { shift, n, repeat }
    }

    /// Index `i` wrapped into [0, n) when it lies in the centre's copy or a neighbour (for a
    /// repeating axis) or in the image (for the others): exactly [`WrapMode::apply`]'s value
    /// there. `None` elsewhere.
    #[inline(always)]
    pub(super) fn local(&self, i: i64) -> Option<i64> {
        let j = i.checked_sub(self.shift)?;
        let n = self.n;
        if (0..n).contains(&j) {
            Some(j)
        } else if !self.repeat {
            None
        } else if (-n..0).contains(&j) {
            Some(j + n)
        } else if (n..2 * n).contains(&j) {
            Some(j - n)
        } else {
            None
        }
    }
}

/// The footprint ellipse on one level in implicit form, a dx² + b dx dy + cc dy² < 1 around
/// centre `c` (the level's texel units), and the rows `y0..=y1` it covers.
pub(super) struct Conic {
    pub(super) c: Vec2,
    pub(super) a: f32,
    pub(super) b: f32,
    pub(super) cc: f32,
    pub(super) y0: i64,
    pub(super) y1: i64,
    /// The periods taken off columns and rows on this level.
    pub(super) tx: Tile,
    pub(super) ty: Tile,
}

impl Conic {
    /// The ellipse with centre `c` and semi-axis vectors `major`, `minor` on level `img`
    /// wrapped by `wrap`: M = Σ axis axisᵀ / |axis|⁴.
    pub(super) fn new(img: &Image, wrap: Wrap, c: Vec2, major: Vec2, minor: Vec2) -> Self {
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
            tx: Tile::new(wrap.u, c.x, img.width),
            ty: Tile::new(wrap.v, c.y, img.height),
        }
    }

    /// Fills `out` with the non-empty spans of rows `from..=last` (at most [`ROW_BATCH`]),
    /// prefetching their texels on `img`; returns the count and the next row to do. Four rows
    /// per step: every lane computes exactly what one row alone would (a dx² + b dy dx +
    /// cc dy² − 1 < 0 solved for dx, then rounded inwards to texel centres).
    fn spans(
        &self,
        img: &Image,
        wrap: Wrap,
        (from, last): (i64, i64),
        out: &mut SpanBuf,
    ) -> (usize, i64) {
        let last = last.min(self.y1);
        let (b, cc, a4, a2) = (
            Vec4::splat(self.b),
            Vec4::splat(self.cc),
            Vec4::splat(4.0 * self.a),
            Vec4::splat(2.0 * self.a),
        );
        let (cx, cy) = (Vec4::splat(self.c.x), Vec4::splat(self.c.y));
        let mut n = 0;
        let mut y = from;
        while y <= last && n + 4 <= ROW_BATCH {
            // Rows as f32 lanes: y + k is exact below 2²³, else each is converted alone.
            let ys = if y.unsigned_abs() < 1 << 23 {
                Vec4::splat(y as f32) + LANES
            } else {
                Vec4::new(y as f32, (y + 1) as f32, (y + 2) as f32, (y + 3) as f32)
            };
            let dy = ys + Vec4::splat(0.5) - cy;
            let (qb, qc) = (b * dy, cc * dy * dy - Vec4::ONE);
            let disc = qb * qb - a4 * qc;
            // Not `>= 0`: a NaN discriminant went on, as in the one-row-at-a-time loop.
            let real_lanes = !disc.cmplt(Vec4::ZERO);
            let real = real_lanes.bitmask();
            let sq = sqrt4(disc);
            let (dx0, dx1) = ((-qb - sq) / a2, (-qb + sq) / a2);
            // Rows without a real span are skipped below, and `as i64` takes NaN to 0: those
            // lanes are zeroed first, which keeps the rounding in integer lanes.
            let (lo, hi) = (cx + dx0 - Vec4::splat(0.5), cx + dx1 - Vec4::splat(0.5));
            let off = !real_lanes | lo.is_nan_mask() | hi.is_nan_mask();
            let (lo, hi) = (
                Vec4::select(off, Vec4::ZERO, lo),
                Vec4::select(off, Vec4::ZERO, hi),
            );
            let (x0, x1) = round_spans(lo, hi);
            for k in 0..4 {
                let yk = y + k as i64;
                if real & (1 << k) == 0 || yk > last {
                    continue;
                }
                let (x0, x1) = (x0[k], x1[k]);
                if x0 <= x1 {
                    let row = self
                        .ty
                        .local(yk)
                        .map_or_else(|| wrap.v.apply(yk, img.height), |r| r as usize)
                        * img.width;
                    let col = self
                        .tx
                        .local(x0)
                        .filter(|&c| x1.checked_sub(x0).is_some_and(|d| d < self.tx.n - c))
                        .unwrap_or(-1);
                    prefetch_span(img, wrap.u, row, (x0, x1), col);
                    out[n] = MaybeUninit::new(Span {
                        y: yk,
                        row,
                        x0,
                        x1,
                        col,
                    });
                    n += 1;
                }
            }
            y += 4;
        }
        (n, y)
    }
}

/// `ceil(lo)` and `floor(hi)` of four lanes as integers, exactly as [`ceil4_to_int`],
/// [`floor4`] and [`to_i64x4`] give them: in integer lanes when every bound is within ±2³¹
/// (truncated, then one added or taken where the truncation fell on the wrong side), lane by
/// lane otherwise. The float roundings cost a fifth of a lookup's instructions.
#[inline(always)]
fn round_spans(lo: Vec4, hi: Vec4) -> ([i64; 4], [i64; 4]) {
    #[cfg(target_arch = "x86_64")]
    {
        let bound = Vec4::splat(2_147_483_520.0);
        if (lo.abs().cmplt(bound) & hi.abs().cmplt(bound)).all() {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is part of the x86-64 baseline; every lane is within ±2³¹, where
            // truncation is exact, and the transmutes are between same-sized plain types.
            let (x0, x1): ([i32; 4], [i32; 4]) = unsafe {
                let (lo, hi): (__m128, __m128) = (lo.into(), hi.into());
                let (tl, th) = (_mm_cvttps_epi32(lo), _mm_cvttps_epi32(hi));
                // A true comparison is −1: ceil adds one where the truncation fell below,
                // floor takes one where it fell above.
                let up = _mm_castps_si128(_mm_cmplt_ps(_mm_cvtepi32_ps(tl), lo));
                let down = _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(th), hi));
                (
                    std::mem::transmute::<__m128i, [i32; 4]>(_mm_sub_epi32(tl, up)),
                    std::mem::transmute::<__m128i, [i32; 4]>(_mm_add_epi32(th, down)),
                )
            };
            return (x0.map(i64::from), x1.map(i64::from));
        }
    }
    (to_i64x4(ceil4_to_int(lo)), to_i64x4(floor4(hi)))
}

/// Asks for the cache lines at the ends and the middle of texels `x0..=x1` of the row whose
/// first texel is `row`, `x0` being column `col` when the span lies in one copy of the image
/// (the ends only, wrapped, for a span that wraps). A fixed count, not one per line: a loop of
/// varying length mispredicts its exit on every row, and the hardware's stream prefetcher
/// follows longer rows by itself.
#[inline(always)]
pub(super) fn prefetch_span(
    img: &Image,
    wrap_u: WrapMode,
    row: usize,
    (x0, x1): (i64, i64),
    col: i64,
) {
    if col >= 0 {
        let (at, len) = (row + col as usize, (x1 - x0) as usize);
        img.prefetch(at);
        img.prefetch(at + len / 2);
        img.prefetch(at + len);
    } else {
        img.prefetch(row + wrap_u.apply(x0, img.width));
        img.prefetch(row + wrap_u.apply(x1, img.width));
    }
}

/// A running Gaussian-weighted sum over one level.
struct Sum {
    acc: Vec4,
    wsum: f32,
    n: u64,
}

impl Sum {
    /// Adds the texels of `spans` whose centres fall inside `q` (r² < 1, or NaN as the
    /// one-at-a-time loop had it), row by row, left to right. Weights are found four texels at
    /// a time; a texel outside gets weight 0, and since texels are finite and the running sums
    /// never −0, adding its zero product changes no bit.
    #[inline(always)]
    fn add(&mut self, img: &Image, wrap: Wrap, q: &Conic, spans: &[Span], alpha: f32) {
        let use_lut = alpha == DEFAULT_ALPHA;
        let lut = weight_lut();
        let (a, b, cx) = (Vec4::splat(q.a), Vec4::splat(q.b), Vec4::splat(q.c.x));
        // Locals, not fields: a field would be stored back before every bounds check.
        let (mut acc, mut wsum, mut n) = (self.acc, self.wsum, self.n);
        let width = img.width as i64;
        let short = |s: &Span| s.col >= 0 && s.x1 - s.x0 < 4 && s.col + 4 <= width && exact(s);
        let mut rest = spans;
        while let Some((s, tail)) = rest.split_first() {
            // Four short spans in a row, each with its four-texel window inside its row:
            // weighted together (texel j of every span in one set of lanes, the same
            // arithmetic per lane as the chunk loop below), then summed span by span, left
            // to right. Window texels past a span's end get weight 0. At anisotropy 16 this
            // took 4–12% off a lookup (BENCHMARKS.md); a one-span version of the same test
            // mispredicted too often to gain.
            if let Some(quad) = rest.first_chunk::<4>().filter(|_| use_lut) {
                if quad.iter().all(short) {
                    let ys = Vec4::from_array(quad.map(|s| s.y as f32));
                    let dy = ys + Vec4::splat(0.5) - Vec4::splat(q.c.y);
                    let ccdy2 = Vec4::splat(q.cc) * dy * dy;
                    let x0 = Vec4::from_array(quad.map(|s| s.x0 as f32));
                    let last = Vec4::from_array(quad.map(|s| (s.x1 - s.x0) as f32));
                    let mut w = [Vec4::ZERO; 4];
                    for (j, w) in w.iter_mut().enumerate() {
                        let jf = Vec4::splat(j as f32);
                        let dx = (x0 + jf) + Vec4::splat(0.5) - cx;
                        let r2 = a * dx * dx + b * dx * dy + ccdy2;
                        let mask = !r2.cmpge(Vec4::ONE) & jf.cmple(last);
                        let i = lut_index4(r2);
                        let v = Vec4::new(lut[i[0]], lut[i[1]], lut[i[2]], lut[i[3]]);
                        *w = Vec4::select(mask, v, Vec4::ZERO);
                        n += u64::from(mask.bitmask().count_ones());
                    }
                    for (k, s) in quad.iter().enumerate() {
                        let at = s.row + s.col as usize;
                        let t: &[Vec4; 4] = img.texels[at..at + 4].try_into().unwrap();
                        for j in 0..4 {
                            acc += t[j] * w[j][k];
                            wsum += w[j][k];
                        }
                    }
                    rest = &rest[4..];
                    continue;
                }
            }
            rest = tail;
            (acc, wsum, n) = add_span(img, wrap, q, s, alpha, (acc, wsum, n));
        }
        (self.acc, self.wsum, self.n) = (acc, wsum, n);
    }
}

/// Adds span `s`'s texels to the running sums `(acc, wsum, n)`, left to right. A span in one
/// copy of the image with the default kernel (the common case) has its texels indexed
/// directly, columns stepped by 4 in f32 lanes (exact below 2²³); others take
/// [`add_span_slow`].
#[inline(always)]
pub(super) fn add_span(
    img: &Image,
    wrap: Wrap,
    q: &Conic,
    s: &Span,
    alpha: f32,
    (mut acc, mut wsum, mut n): Sums,
) -> Sums {
    if !(alpha == DEFAULT_ALPHA && s.col >= 0 && exact(s)) {
        return add_span_slow(img, wrap, q, s, alpha, (acc, wsum, n));
    }
    let lut = weight_lut();
    let (a, b, cx) = (Vec4::splat(q.a), Vec4::splat(q.b), Vec4::splat(q.c.x));
    let dy = s.y as f32 + 0.5 - q.c.y;
    let seg = &img.texels[s.row + s.col as usize..][..=(s.x1 - s.x0) as usize];
    let (dyv, ccdy2) = (Vec4::splat(dy), Vec4::splat(q.cc * dy * dy));
    let mut xs = Vec4::splat(s.x0 as f32) + LANES;
    let mut x = s.x0;
    while x <= s.x1 {
        let dx = xs + Vec4::splat(0.5) - cx;
        let r2 = a * dx * dx + b * dx * dyv + ccdy2;
        let live = LANES.cmple(Vec4::splat((s.x1 - x).min(4) as f32));
        let mask = !r2.cmpge(Vec4::ONE) & live;
        let i = lut_index4(r2);
        let w = Vec4::new(lut[i[0]], lut[i[1]], lut[i[2]], lut[i[3]]);
        let w = Vec4::select(mask, w, Vec4::ZERO);
        n += u64::from(mask.bitmask().count_ones());
        for k in 0..4 {
            acc += seg[((x + k as i64).min(s.x1) - s.x0) as usize] * w[k];
            wsum += w[k];
        }
        x += 4;
        xs += Vec4::splat(4.0);
    }
    (acc, wsum, n)
}

/// Running sums of one level: Σ weight·texel, Σ weight, and the texels inside.
pub(super) type Sums = (Vec4, f32, u64);

/// Whether span `s`'s columns lie inside (−2²³, 2²³), where f32 holds them and their steps
/// exactly.
#[inline(always)]
fn exact(s: &Span) -> bool {
    s.x0 > -EXACT_COLUMNS && s.x1 < EXACT_COLUMNS
}

/// Adds rows `from..=last` of level `img`'s ellipse `q` (at most [`ROW_BATCH`]) to `sums`, as
/// [`LevelWork`] would: for callers that find most rows another way and leave these aside.
pub(super) fn add_rows(
    img: &Image,
    wrap: Wrap,
    q: &Conic,
    (from, last): (i64, i64),
    alpha: f32,
    sums: Sums,
) -> Sums {
    let mut buf = span_buf();
    let (n, _) = q.spans(img, wrap, (from, last), &mut buf);
    // SAFETY: `spans` filled entries 0..n.
    let spans = unsafe { std::slice::from_raw_parts(buf.as_ptr().cast::<Span>(), n) };
    let mut sum = Sum {
        acc: sums.0,
        wsum: sums.1,
        n: sums.2,
    };
    sum.add(img, wrap, q, spans, alpha);
    (sum.acc, sum.wsum, sum.n)
}

/// [`Sum::add`]'s loop for one span that wraps, has columns past 2²³ or a falloff other
/// than the tabulated one: the same arithmetic, with each texel's column wrapped and each
/// weight evaluated. Kept out of line so that the common loop stays small.
#[cold]
#[inline(never)]
fn add_span_slow(
    img: &Image,
    wrap: Wrap,
    q: &Conic,
    s: &Span,
    alpha: f32,
    (mut acc, mut wsum, mut n): Sums,
) -> Sums {
    let use_lut = alpha == DEFAULT_ALPHA;
    let lut = weight_lut();
    let (a, b, cx) = (Vec4::splat(q.a), Vec4::splat(q.b), Vec4::splat(q.c.x));
    let dy = s.y as f32 + 0.5 - q.c.y;
    let row = &img.texels[s.row..s.row + img.width];
    let (dyv, ccdy2) = (Vec4::splat(dy), Vec4::splat(q.cc * dy * dy));
    let mut x = s.x0;
    while x <= s.x1 {
        // Each column converted alone: stepping by 4 in f32 is exact only below 2²³.
        let xs = Vec4::new(x as f32, (x + 1) as f32, (x + 2) as f32, (x + 3) as f32);
        let dx = xs + Vec4::splat(0.5) - cx;
        let r2 = a * dx * dx + b * dx * dyv + ccdy2;
        let live = LANES.cmple(Vec4::splat((s.x1 - x).min(4) as f32));
        let mask = !r2.cmpge(Vec4::ONE) & live;
        let w = if use_lut {
            let i = lut_index4(r2);
            Vec4::new(lut[i[0]], lut[i[1]], lut[i[2]], lut[i[3]])
        } else {
            Vec4::new(
                ewa_weight(r2.x, alpha),
                ewa_weight(r2.y, alpha),
                ewa_weight(r2.z, alpha),
                ewa_weight(r2.w, alpha),
            )
        };
        let w = Vec4::select(mask, w, Vec4::ZERO);
        n += u64::from(mask.bitmask().count_ones());
        for k in 0..4 {
            acc += row[wrap.u.apply((x + k as i64).min(s.x1), img.width)] * w[k];
            wsum += w[k];
        }
        x += 4;
    }
    (acc, wsum, n)
}

/// Lane offsets 0, 1, 2, 3 of four consecutive rows, or of a chunk of four columns.
const LANES: Vec4 = Vec4::new(0.0, 1.0, 2.0, 3.0);

/// Columns below this magnitude are exact in f32 even after stepping a chunk past the span.
const EXACT_COLUMNS: i64 = 1 << 23;

/// Weight-table indices of four r² values: exactly `((r2 * 256) as usize).min(255)` per lane
/// (negative and NaN give 0: `max` returns its second operand for NaN), without a saturating
/// conversion's branches per lane.
#[inline(always)]
pub(super) fn lut_index4(r2: Vec4) -> [usize; 4] {
    let x = (r2 * Vec4::splat(LUT_SIZE as f32))
        .max(Vec4::ZERO)
        .min(Vec4::splat((LUT_SIZE - 1) as f32));
    #[cfg(target_arch = "x86_64")]
    let i: [i32; 4] = {
        // SAFETY: SSE2 is part of the x86-64 baseline; the lanes are in [0, 255], where
        // truncation is exact.
        let v = unsafe { std::arch::x86_64::_mm_cvttps_epi32(x.into()) };
        // SAFETY: __m128i and [i32; 4] have the same size, and every bit pattern is valid.
        unsafe { std::mem::transmute::<std::arch::x86_64::__m128i, [i32; 4]>(v) }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let i = [x.x as i32, x.y as i32, x.z as i32, x.w as i32];
    [i[0] as usize, i[1] as usize, i[2] as usize, i[3] as usize]
}

/// Room for one batch of spans, left uninitialised: zeroing it per lookup and level cost a
/// fifth of a small lookup. Only the first `n` entries a batch wrote are ever read.
pub type SpanBuf = [MaybeUninit<Span>; ROW_BATCH];

/// A fresh, uninitialised [`SpanBuf`].
pub fn span_buf() -> SpanBuf {
    [const { MaybeUninit::uninit() }; ROW_BATCH]
}

/// One level's share of an EWA lookup: its conic, running sum, the current batch of spans in
/// a caller's buffer (the first found, and prefetched, before either level is summed) and
/// where the next batch starts.
pub struct LevelWork<'a> {
    img: &'a Image,
    q: Conic,
    sum: Sum,
    spans: &'a mut SpanBuf,
    n: usize,
    next: i64,
}

impl<'a> LevelWork<'a> {
    /// Takes the ellipse `q` on level `img` (its conic) and finds (and prefetches) its first
    /// batch of rows into `spans`.
    pub(super) fn start(img: &'a Image, wrap: Wrap, q: Conic, spans: &'a mut SpanBuf) -> Self {
        let (n, next) = q.spans(img, wrap, (q.y0, i64::MAX), spans);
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

    /// Sums every batch; returns (value, texels read). With no texel inside, the level is
    /// reconstructed bilinearly at the centre.
    pub fn finish(mut self, wrap: Wrap, alpha: f32) -> (Vec4, u64) {
        loop {
            // SAFETY: `spans` filled entries 0..n of this batch.
            let batch =
                unsafe { std::slice::from_raw_parts(self.spans.as_ptr().cast::<Span>(), self.n) };
            self.sum.add(self.img, wrap, &self.q, batch, alpha);
            if self.next > self.q.y1 {
                break;
            }
            (self.n, self.next) = self
                .q
                .spans(self.img, wrap, (self.next, i64::MAX), self.spans);
        }
        let Sum { acc, wsum, n } = self.sum;
        level_value(self.img, wrap, &self.q, (acc, wsum, n))
    }
}

/// A level's value and texels read from its finished `sums`: the weighted mean, or with no
/// texel inside, the level reconstructed bilinearly at the ellipse's centre.
pub(super) fn level_value(img: &Image, wrap: Wrap, q: &Conic, (acc, wsum, n): Sums) -> (Vec4, u64) {
    if wsum > 0.0 {
        (acc / wsum, n)
    } else {
        (super::bilinear::bilinear_at(img, wrap, q.c.x, q.c.y), 4)
    }
}
