//! EWA's sum over one pyramid level with eight rows at a time in AVX2 lanes, from the
//! quadratic that bounds each row to the weights of its texels.
//!
//! [`super::ewa_sum`] finds rows four at a time, then handles each row alone: it stores a
//! span record, loads it again, converts its ends to floats, tests it and weighs it. That
//! per-row work, about 260 instructions a row against 10 a texel, was what held a lookup at
//! anisotropy 16 (BENCHMARKS.md, "EWA: what holds a lookup"). Here a group of eight
//! consecutive rows stays in lanes: their span ends, columns, texel counts and the weights of
//! a window of four texels from each span's start (eight for spans of five to eight). Only the
//! sum itself goes row by row. A row whose span is longer than eight texels, or leaves its
//! copy of the image, is summed by `ewa_sum`'s loop for one span; a group with an end past
//! ±2²² is found and summed by `ewa_sum` whole. Levels of fewer than eight rows stay on
//! `ewa_sum`'s path ([`applies`]).
//!
//! Every lane does exactly the arithmetic `ewa_sum` does (no fused multiply-adds), and
//! texels are added row by row, left to right, so results are bit-identical to it
//! (`fast_path_tests.rs` checks both against the one-row-at-a-time reference). Used only
//! where the CPU has AVX2 ([`available`]); the binary still runs on any x86-64.

use super::ewa::{weight_lut, DEFAULT_ALPHA, LUT_SIZE};
use super::ewa_sum::{add_rows, add_span, level_value, prefetch_span, Conic, Span, Sums};
use super::{Image, Wrap};
use glam::Vec4;
use std::arch::x86_64::*;
use std::mem::MaybeUninit;

/// Groups of eight rows in one batch: found and prefetched together, then summed.
const GROUPS: usize = 8;

/// Ends, rows and columns below this magnitude keep every step of the lanes' arithmetic
/// exact in f32 and inside i32 (2²²).
const BOUND: f32 = 4_194_304.0;

/// Whether this CPU can take the eight-lane path (every AVX2 CPU also counts bits in one
/// instruction, which the texel counts use).
pub fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("popcnt")
}

/// Whether the eight-lane path applies to ellipse `q` on level `img` with falloff `alpha`, and
/// gains there: the tabulated falloff, at least eight rows, rows within ±2²², periods taken
/// off columns below 2³⁰ on an axis below 2²⁹ texels (so columns fit in 32-bit lanes), and a
/// level below 2³¹ texels. With fewer rows the idle lanes cost more than the four-lane path:
/// at anisotropy 1 (about five rows a level) this path was 15% slower.
#[inline(always)]
pub fn applies(q: &Conic, img: &Image, alpha: f32) -> bool {
    let small_rows = |y: i64| y.unsigned_abs() < BOUND as u64;
    alpha == DEFAULT_ALPHA
        && q.y1 - q.y0 >= 7
        && small_rows(q.y0)
        && small_rows(q.y1)
        && q.tx.shift.unsigned_abs() < 1 << 30
        && q.tx.n < 1 << 29
        && img.texels.len() < 1 << 31
}

/// Eight consecutive rows of an ellipse on a level, found: rows `y..y + 8`, their span ends
/// (unwrapped columns), the index of each wrapped row's first texel, each span's column in
/// its copy of the image (−1 when the span leaves it), which rows have a span, and which of
/// those are summed from the window of four (`window`) or of eight (`wide`). `rows_apart` marks a group that `ewa_sum` finds
/// and sums instead (an end past [`BOUND`]).
#[derive(Clone, Copy)]
pub struct Group {
    y: i64,
    x0: [i32; 8],
    x1: [i32; 8],
    row: [usize; 8],
    col: [i32; 8],
    live: u32,
    window: u32,
    wide: u32,
    rows_apart: bool,
}

/// Room for one batch of groups, left uninitialised (only the groups a batch wrote are read).
pub type GroupBuf = [MaybeUninit<Group>; GROUPS];

/// A fresh, uninitialised [`GroupBuf`].
pub fn group_buf() -> GroupBuf {
    [const { MaybeUninit::uninit() }; GROUPS]
}

/// One level's share of an EWA lookup on the eight-lane path, like `ewa_sum::LevelWork`: its
/// conic, running sums, the current batch of groups (found and prefetched at the start) and
/// where the next batch starts.
pub struct Level8<'a> {
    img: &'a Image,
    q: Conic,
    groups: &'a mut GroupBuf,
    n: usize,
    next: i64,
    sums: Sums,
}

impl<'a> Level8<'a> {
    /// Takes the ellipse `q` on level `img` and finds (and prefetches) its first batch of rows
    /// into `groups`. Only for ellipses where [`applies`].
    ///
    /// # Safety
    /// The CPU must have AVX2 ([`available`]).
    #[target_feature(enable = "avx2,popcnt")]
    pub unsafe fn start(img: &'a Image, wrap: Wrap, q: Conic, groups: &'a mut GroupBuf) -> Self {
        let (n, next) = find(img, wrap, &q, q.y0, groups);
        Level8 {
            img,
            q,
            groups,
            n,
            next,
            sums: (Vec4::ZERO, 0.0, 0),
        }
    }

    /// Sums every batch; returns (value, texels read), as `ewa_sum::LevelWork::finish`.
    ///
    /// # Safety
    /// The CPU must have AVX2 ([`available`]).
    #[target_feature(enable = "avx2,popcnt")]
    pub unsafe fn finish(mut self, wrap: Wrap) -> (Vec4, u64) {
        loop {
            for g in &self.groups[..self.n] {
                // SAFETY: `find` wrote groups 0..n of this batch.
                let g = unsafe { g.assume_init_ref() };
                self.sums = sum(self.img, wrap, &self.q, g, self.sums);
            }
            if self.next > self.q.y1 {
                break;
            }
            (self.n, self.next) = find(self.img, wrap, &self.q, self.next, self.groups);
        }
        level_value(self.img, wrap, &self.q, self.sums)
    }
}

/// Lane offsets 0..8 of eight consecutive rows.
#[inline(always)]
fn lanes8() -> __m256 {
    // SAFETY: plain register construction, no memory access.
    unsafe { _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0) }
}

/// Fills `out` with the groups of rows `from..` (at most [`GROUPS`]), prefetching their
/// texels; returns the count and the next row to do. Each lane computes what
/// `ewa_sum::Conic::spans` computes for its row: a dx² + b dy dx + cc dy² − 1 < 0 solved for
/// dx and rounded inwards to texel centres.
#[target_feature(enable = "avx2,popcnt")]
fn find(img: &Image, wrap: Wrap, q: &Conic, from: i64, out: &mut GroupBuf) -> (usize, i64) {
    let set = _mm256_set1_ps;
    let (b, cc, a4, a2) = (set(q.b), set(q.cc), set(4.0 * q.a), set(2.0 * q.a));
    let (cx, cy, half, one) = (set(q.c.x), set(q.c.y), set(0.5), set(1.0));
    let zero = _mm256_setzero_ps();
    let sign = set(-0.0);
    let mut n = 0;
    let mut y = from;
    while y <= q.y1 && n < GROUPS {
        // |y| < 2²² (checked by `applies`), so y + k is exact in f32.
        let ys = _mm256_add_ps(set(y as f32), lanes8());
        let dy = _mm256_sub_ps(_mm256_add_ps(ys, half), cy);
        let qb = _mm256_mul_ps(b, dy);
        let qc = _mm256_sub_ps(_mm256_mul_ps(_mm256_mul_ps(cc, dy), dy), one);
        let disc = _mm256_sub_ps(_mm256_mul_ps(qb, qb), _mm256_mul_ps(a4, qc));
        // Not `>= 0`: a NaN discriminant goes on, as in `ewa_sum`.
        let below = _mm256_cmp_ps::<_CMP_LT_OQ>(disc, zero);
        let real = !(_mm256_movemask_ps(below) as u32) & 0xff;
        let sq = _mm256_sqrt_ps(disc);
        let neg_qb = _mm256_xor_ps(qb, sign);
        let dx0 = _mm256_div_ps(_mm256_sub_ps(neg_qb, sq), a2);
        let dx1 = _mm256_div_ps(_mm256_add_ps(neg_qb, sq), a2);
        let lo = _mm256_sub_ps(_mm256_add_ps(cx, dx0), half);
        let hi = _mm256_sub_ps(_mm256_add_ps(cx, dx1), half);
        // Rows without a real span, and NaN ends, become 0 (as `ewa_sum` has them).
        let off = _mm256_or_ps(
            below,
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_UNORD_Q>(lo, lo),
                _mm256_cmp_ps::<_CMP_UNORD_Q>(hi, hi),
            ),
        );
        let (lo, hi) = (_mm256_andnot_ps(off, lo), _mm256_andnot_ps(off, hi));
        let abs = |v: __m256| _mm256_andnot_ps(sign, v);
        let inside = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_LT_OQ>(abs(lo), set(BOUND)),
            _mm256_cmp_ps::<_CMP_LT_OQ>(abs(hi), set(BOUND)),
        );
        let rows_left = (1u32 << ((q.y1 - y).min(7) as u32 + 1)) - 1;
        let g = if _mm256_movemask_ps(inside) == 0xff {
            found(img, wrap, q, y, (lo, hi), real & rows_left)
        } else {
            Group {
                y,
                x0: [0; 8],
                x1: [0; 8],
                row: [0; 8],
                col: [0; 8],
                live: 0,
                window: 0,
                wide: 0,
                rows_apart: true,
            }
        };
        out[n] = MaybeUninit::new(g);
        n += 1;
        y += 8;
    }
    (n, y)
}

/// The group of rows `y..y + 8` with span bounds `lo`, `hi` (within ±2²²) and `real` the
/// rows with a span to round: ends rounded inwards, rows and columns found, texels
/// prefetched.
#[target_feature(enable = "avx2,popcnt")]
fn found(
    img: &Image,
    wrap: Wrap,
    q: &Conic,
    y: i64,
    (lo, hi): (__m256, __m256),
    real: u32,
) -> Group {
    // ceil(lo) and floor(hi): truncated, then one added or taken where the truncation fell
    // on the wrong side (a true comparison is −1).
    let (tl, th) = (_mm256_cvttps_epi32(lo), _mm256_cvttps_epi32(hi));
    let up = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_cvtepi32_ps(tl), lo));
    let down = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(_mm256_cvtepi32_ps(th), hi));
    let (x0, x1) = (_mm256_sub_epi32(tl, up), _mm256_add_epi32(th, down));
    let empty = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(x0, x1))) as u32;
    let live = real & !empty;
    let (col, window, wide) = columns(q, img.width, x0, x1);
    let mut g = Group {
        y,
        // SAFETY (both): __m256i and [i32; 8] have the same size, every bit pattern valid.
        x0: unsafe { std::mem::transmute::<__m256i, [i32; 8]>(x0) },
        x1: unsafe { std::mem::transmute::<__m256i, [i32; 8]>(x1) },
        row: [0; 8],
        col,
        live,
        window: window & live,
        wide: wide & !window & live,
        rows_apart: false,
    };
    // The rows' first texels: consecutive rows of the image when the first and the last
    // fall in the same copy, else each found alone.
    let first =
        q.ty.local(y)
            .filter(|&r0| q.ty.local(y + 7).is_some_and(|r7| r7 - r0 == 7));
    for k in 0..8 {
        if live & (1 << k) == 0 {
            continue;
        }
        let yk = y + k as i64;
        let row = match first {
            Some(r0) => r0 as usize + k,
            None => {
                q.ty.local(yk)
                    .map_or_else(|| wrap.v.apply(yk, img.height), |r| r as usize)
            }
        } * img.width;
        g.row[k] = row;
        let ends = (i64::from(g.x0[k]), i64::from(g.x1[k]));
        prefetch_span(img, wrap.u, row, ends, i64::from(g.col[k]));
    }
    g
}

/// Each span's column in its copy of the image (−1 where the span leaves it), exactly as
/// `ewa_sum::Tile::local` and its fit test give it, and as bits the spans of at most four
/// texels whose window of four lies inside the row, and those of at most eight whose window
/// of eight does. Ends within ±2²², periods taken off
/// below 2³⁰ and axes below 2²⁹ texels keep every lane inside i32.
#[target_feature(enable = "avx2,popcnt")]
fn columns(q: &Conic, width: usize, x0: __m256i, x1: __m256i) -> ([i32; 8], u32, u32) {
    let t = &q.tx;
    let zero = _mm256_setzero_si256();
    let n = _mm256_set1_epi32(t.n as i32);
    let j = _mm256_sub_epi32(x0, _mm256_set1_epi32(t.shift as i32));
    let neg = _mm256_cmpgt_epi32(zero, j);
    // 0 ≤ j < n: in the centre's copy; for a repeating axis also its two neighbours.
    let here = _mm256_andnot_si256(neg, _mm256_cmpgt_epi32(n, j));
    let (left, right) = if t.repeat {
        (
            _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_sub_epi32(zero, n), j), neg),
            _mm256_andnot_si256(
                _mm256_cmpgt_epi32(n, j),
                _mm256_cmpgt_epi32(_mm256_add_epi32(n, n), j),
            ),
        )
    } else {
        (zero, zero)
    };
    let c = _mm256_sub_epi32(
        _mm256_add_epi32(j, _mm256_and_si256(left, n)),
        _mm256_and_si256(right, n),
    );
    let found = _mm256_or_si256(here, _mm256_or_si256(left, right));
    let len = _mm256_sub_epi32(x1, x0);
    // The span stays in its copy when x1 − x0 < n − c.
    let keep = _mm256_and_si256(found, _mm256_cmpgt_epi32(_mm256_sub_epi32(n, c), len));
    let col = _mm256_or_si256(
        _mm256_and_si256(keep, c),
        _mm256_andnot_si256(keep, _mm256_set1_epi32(-1)),
    );
    // At most k texels (x1 − x0 < k), and a window of k inside the row: c + k ≤ width.
    let fits = |k: i32| {
        let short = _mm256_and_si256(
            _mm256_cmpgt_epi32(_mm256_set1_epi32(k), len),
            _mm256_cmpgt_epi32(_mm256_set1_epi32(width.min(1 << 29) as i32 - (k - 1)), c),
        );
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(keep, short))) as u32
    };
    // SAFETY: __m256i and [i32; 8] have the same size, every bit pattern valid.
    let col = unsafe { std::mem::transmute::<__m256i, [i32; 8]>(col) };
    (col, fits(4), fits(8))
}

/// Adds group `g`'s texels to `sums`, row by row, left to right. The window rows' weights are
/// found first, eight rows to a set of lanes and one set per window column, with the
/// arithmetic of `ewa_sum`'s loops; a window texel past its span's end gets weight 0, which
/// changes no bit of the sums (texels are finite, and the sums are never −0).
#[target_feature(enable = "avx2,popcnt")]
fn sum(img: &Image, wrap: Wrap, q: &Conic, g: &Group, mut sums: Sums) -> Sums {
    if g.rows_apart {
        return add_rows(img, wrap, q, (g.y, g.y + 7), DEFAULT_ALPHA, sums);
    }
    let set = _mm256_set1_ps;
    // Weights of window column j for each row (lane): columns 0..4 for a group with window
    // rows, 0..8 when it has wide rows, and only those are read (left unwritten otherwise:
    // zeroing all eight cost as much as weighing four).
    let mut w = [MaybeUninit::<[f32; 8]>::uninit(); 8];
    if g.window | g.wide != 0 {
        let lut = weight_lut();
        // SAFETY (both): [i32; 8] and __m256i have the same size.
        let x0 = unsafe { std::mem::transmute::<[i32; 8], __m256i>(g.x0) };
        let x1 = unsafe { std::mem::transmute::<[i32; 8], __m256i>(g.x1) };
        let ys = _mm256_add_ps(set(g.y as f32), lanes8());
        let dy = _mm256_sub_ps(_mm256_add_ps(ys, set(0.5)), set(q.c.y));
        let ccdy2 = _mm256_mul_ps(_mm256_mul_ps(set(q.cc), dy), dy);
        let x0f = _mm256_cvtepi32_ps(x0);
        let last = _mm256_cvtepi32_ps(_mm256_sub_epi32(x1, x0));
        let (narrow, wide) = (window_mask(g.window | g.wide), window_mask(g.wide));
        let (a, b, cx) = (set(q.a), set(q.b), set(q.c.x));
        let columns = if g.wide != 0 { 8 } else { 4 };
        for (j, w) in w.iter_mut().enumerate().take(columns) {
            let rows = if j < 4 { narrow } else { wide };
            let jf = set(j as f32);
            let dx = _mm256_sub_ps(_mm256_add_ps(_mm256_add_ps(x0f, jf), set(0.5)), cx);
            let r2 = _mm256_add_ps(
                _mm256_add_ps(
                    _mm256_mul_ps(_mm256_mul_ps(a, dx), dx),
                    _mm256_mul_ps(_mm256_mul_ps(b, dx), dy),
                ),
                ccdy2,
            );
            let outside = _mm256_cmp_ps::<_CMP_GE_OQ>(r2, set(1.0));
            let mask = _mm256_and_ps(
                _mm256_andnot_ps(outside, _mm256_cmp_ps::<_CMP_LE_OQ>(jf, last)),
                rows,
            );
            // The table index as `ewa_sum::lut_index4` finds it: NaN and negatives to 0.
            let x = _mm256_min_ps(
                _mm256_max_ps(_mm256_mul_ps(r2, set(LUT_SIZE as f32)), _mm256_setzero_ps()),
                set((LUT_SIZE - 1) as f32),
            );
            // SAFETY: every index is in [0, LUT_SIZE), inside the table.
            let v = unsafe { _mm256_i32gather_ps::<4>(lut.as_ptr(), _mm256_cvttps_epi32(x)) };
            // SAFETY: __m256 and [f32; 8] have the same size.
            w.write(unsafe { std::mem::transmute::<__m256, [f32; 8]>(_mm256_and_ps(mask, v)) });
            sums.2 += u64::from((_mm256_movemask_ps(mask) as u32).count_ones());
        }
    }
    let (mut acc, mut wsum, mut n) = sums;
    // `k` is a row's lane in the group's arrays and in every window column's weights.
    #[allow(clippy::needless_range_loop)]
    for k in 0..8 {
        if g.live & (1 << k) == 0 {
            continue;
        }
        let at = g.row[k] + g.col[k] as usize;
        // SAFETY (both): a window row's group wrote columns 0..4, a wide row's 0..8.
        let weight = |j: usize| unsafe { w[j].assume_init_ref()[k] };
        if g.window & (1 << k) != 0 {
            let t: &[Vec4; 4] = img.texels[at..at + 4].try_into().unwrap();
            for (j, t) in t.iter().enumerate() {
                acc += *t * weight(j);
                wsum += weight(j);
            }
        } else if g.wide & (1 << k) != 0 {
            let t: &[Vec4; 8] = img.texels[at..at + 8].try_into().unwrap();
            for (j, t) in t.iter().enumerate() {
                acc += *t * weight(j);
                wsum += weight(j);
            }
        } else {
            let s = Span {
                y: g.y + k as i64,
                row: g.row[k],
                x0: i64::from(g.x0[k]),
                x1: i64::from(g.x1[k]),
                col: i64::from(g.col[k]),
            };
            (acc, wsum, n) = add_span(img, wrap, q, &s, DEFAULT_ALPHA, (acc, wsum, n));
        }
    }
    (acc, wsum, n)
}

/// All-ones lanes for the rows whose bit is set in `bits`.
#[target_feature(enable = "avx2,popcnt")]
fn window_mask(bits: u32) -> __m256 {
    let lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let b = _mm256_set1_epi32(bits as i32);
    _mm256_castsi256_ps(_mm256_cmpeq_epi32(
        _mm256_and_si256(b, lane_bits),
        lane_bits,
    ))
}

#[cfg(test)]
mod tests {
    use super::super::ewa_sum::{span_buf, LevelWork};
    use super::super::WrapMode;
    use super::*;
    use crate::sampling::Rng;
    use glam::Vec2;

    /// On ordinary ellipses the eight-lane path applies, and its value and texel count are
    /// those of the four-lane path bit for bit, for every wrap mode, with spans short, long
    /// and across the image's edges.
    #[test]
    fn eight_lanes_give_the_four_lane_sums_bit_for_bit() {
        if !available() {
            return;
        }
        let mut img = Image::filled(61, 47, Vec4::ONE);
        let mut r = Rng::new(11, 12);
        for t in &mut img.texels {
            *t = Vec4::new(r.next_f32(), r.next_f32() - 0.5, 4.0 * r.next_f32(), 1.0);
        }
        let (mut compared, mut short, mut windowed) = (0, 0, 0u64);
        for mode in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            let wrap = Wrap { u: mode, v: mode };
            for _ in 0..3000 {
                let (s, c) = (r.next_f32() * std::f32::consts::TAU).sin_cos();
                let minor = 1.0 + 3.0 * r.next_f32();
                let major = minor * (1.0 + 15.0 * r.next_f32());
                let centre = Vec2::new(r.next_f32() * 90.0 - 15.0, r.next_f32() * 70.0 - 12.0);
                let ell = (centre, Vec2::new(c, s) * major, Vec2::new(-s, c) * minor);
                let mut groups = group_buf();
                // SAFETY: checked above that the CPU has AVX2.
                let q = Conic::new(&img, wrap, ell.0, ell.1, ell.2);
                if !applies(&q, &img, DEFAULT_ALPHA) {
                    // Fewer than eight rows: the four-lane path's.
                    short += 1;
                    continue;
                }
                // SAFETY: checked above that the CPU has AVX2.
                let eight = unsafe { Level8::start(&img, wrap, q, &mut groups) };
                // SAFETY: as above.
                let g0 = unsafe { eight.groups[0].assume_init_ref() };
                windowed += u64::from((g0.window | g0.wide).count_ones());
                // SAFETY: as above.
                let (v8, n8) = unsafe { eight.finish(wrap) };
                let mut spans = span_buf();
                let (v4, n4) = LevelWork::start(
                    &img,
                    wrap,
                    Conic::new(&img, wrap, ell.0, ell.1, ell.2),
                    &mut spans,
                )
                .finish(wrap, DEFAULT_ALPHA);
                assert_eq!(n8, n4, "{mode:?} {ell:?}");
                assert_eq!(
                    v8.to_array().map(f32::to_bits),
                    v4.to_array().map(f32::to_bits),
                    "{mode:?} {ell:?}"
                );
                compared += 1;
            }
        }
        assert_eq!(compared + short, 9000);
        assert!(
            compared > 7000,
            "{compared} ellipses on the eight-lane path"
        );
        // Most first groups had rows summed from their windows, not by the span loop.
        assert!(
            windowed > 8 * compared as u64 / 2,
            "{windowed} windowed rows"
        );
    }
}
