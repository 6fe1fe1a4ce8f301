//! `floor` and `ceil` for f32 without a libm call. The x86-64 baseline has no rounding
//! instruction (SSE4.1's `roundss`), so `f32::floor` is a call into libm, which cost 10% of a
//! trilinear lookup (BENCHMARKS.md). These give exactly `f32::floor` / `f32::ceil` for every
//! input (±0, NaN, infinities and values past 2²³, which are already integers, are returned
//! as they are), so lookups through them are bit-identical. Hand-written: no crate offers it.
//! Beside them: four-lane versions and an exact four-lane `as i64` (SIMD lookups), and `exp2`
//! without the libm call for the integer level biases lookups usually carry.

/// Values at least this large in magnitude are integers in f32.
const EXACT: f32 = 8_388_608.0; // 2²³

/// Exactly `x.floor()`.
#[inline(always)]
pub fn floor(x: f32) -> f32 {
    if x == 0.0 || x.is_nan() || x.abs() >= EXACT {
        return x;
    }
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// Exactly `x.ceil()`, except that a result of −0 (for x in (−1, 0)) comes back as +0: only
/// for callers that convert the result to an integer.
#[inline(always)]
pub fn ceil_to_int(x: f32) -> f32 {
    if x == 0.0 || x.is_nan() || x.abs() >= EXACT {
        return x;
    }
    let t = x as i32 as f32;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// [`floor`] in four lanes at once: exactly `f32::floor` per lane, ±0, NaN and large values
/// included (glam's `trunc` returns values past 2²³ and NaN unchanged, but −0 as +0).
#[inline(always)]
pub fn floor4(x: glam::Vec4) -> glam::Vec4 {
    let t = x.trunc();
    let f = glam::Vec4::select(t.cmpgt(x), t - glam::Vec4::ONE, t);
    glam::Vec4::select(x.cmpeq(glam::Vec4::ZERO), x, f)
}

/// [`ceil_to_int`] in four lanes at once: the same value per lane up to the sign of zero, so
/// the same integer.
#[inline(always)]
pub fn ceil4_to_int(x: glam::Vec4) -> glam::Vec4 {
    let t = x.trunc();
    glam::Vec4::select(t.cmplt(x), t + glam::Vec4::ONE, t)
}

/// Exactly `[v.x as i64, v.y as i64, v.z as i64, v.w as i64]`: one SIMD conversion when every
/// lane is within ±2³¹ (and not NaN), where it truncates as `as` does; lane by lane, with
/// `as`'s saturation and NaN-to-0, otherwise. Four saturating conversions cost two dozen
/// instructions, a fifth of a trilinear lookup's.
#[inline(always)]
pub fn to_i64x4(v: glam::Vec4) -> [i64; 4] {
    #[cfg(target_arch = "x86_64")]
    if v.abs().cmplt(glam::Vec4::splat(2_147_483_520.0)).all() {
        // SAFETY: SSE2 is part of the x86-64 baseline; the transmute is between types of the
        // same size for which every bit pattern is valid.
        let i: [i32; 4] =
            unsafe { std::mem::transmute(std::arch::x86_64::_mm_cvttps_epi32(v.into())) };
        return i.map(i64::from);
    }
    [v.x as i64, v.y as i64, v.z as i64, v.w as i64]
}

/// Square roots of four lanes in one instruction (`sqrtps`, SSE2), correctly rounded as
/// `f32::sqrt` is; glam's `Vec4::sqrt` takes them one lane at a time.
#[inline(always)]
pub fn sqrt4(v: glam::Vec4) -> glam::Vec4 {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86-64 baseline.
    return unsafe { std::arch::x86_64::_mm_sqrt_ps(v.into()) }.into();
    #[cfg(not(target_arch = "x86_64"))]
    v.sqrt()
}

/// `n as f32` in one instruction: a size is below 2⁶³, where the signed conversion rounds
/// the same, while `usize`'s unsigned one takes a branch and half a dozen instructions.
#[inline(always)]
pub fn dim_f32(n: usize) -> f32 {
    n as i64 as f32
}

/// Exactly `x.exp2()`, without the libm call when x is an integer in [−126, 127] (a level bias
/// usually is): there the result is the power of two itself, built from its exponent bits, as
/// libm returns it (a test checks every such x).
#[inline]
pub fn exp2(x: f32) -> f32 {
    let i = x as i32;
    if i as f32 == x && (-126..=127).contains(&i) {
        f32::from_bits(((i + 127) as u32) << 23)
    } else {
        x.exp2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_is_libms_bit_for_bit() {
        let mut specials = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            -1.5,
            2.5,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            EXACT,
            -EXACT,
            EXACT - 0.5,
            -(EXACT - 0.5),
            1e30,
            -1e30,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1e-45,
            -1e-45,
        ];
        // And a sweep over bit patterns: every 4099th f32.
        specials.extend((0..u32::MAX / 4099).map(|k| f32::from_bits(k * 4099)));
        for x in specials {
            let (a, b) = (floor(x), x.floor());
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "floor({x:e})"
            );
            let (c, d) = (ceil_to_int(x), x.ceil());
            assert!(
                c == d || (c.is_nan() && d.is_nan()),
                "ceil({x:e}): {c} against {d}"
            );
            if !c.is_nan() {
                assert_eq!(c as i64, d as i64);
            }
            let v = glam::Vec4::new(x, -x, x * 0.5, x + 0.25);
            let ints = to_i64x4(v);
            for k in 0..4 {
                assert_eq!(ints[k], v[k] as i64, "to_i64x4({:e})", v[k]);
            }
            let small = v * 1e-30 + glam::Vec4::new(0.0, 3.5, -7.25, 1e9);
            assert_eq!(to_i64x4(small), small.to_array().map(|x| x as i64));
            let s4 = sqrt4(v);
            for k in 0..4 {
                let s = v[k].sqrt();
                assert!(
                    s4[k].to_bits() == s.to_bits() || (s.is_nan() && s4[k].is_nan()),
                    "sqrt4({:e})",
                    v[k]
                );
            }
            let (f4, c4) = (floor4(v), ceil4_to_int(v));
            for k in 0..4 {
                let (f, c) = (floor(v[k]), ceil_to_int(v[k]));
                assert!(
                    f4[k].to_bits() == f.to_bits() || (f.is_nan() && f4[k].is_nan()),
                    "floor4({:e}): {} against {f}",
                    v[k],
                    f4[k]
                );
                assert!(
                    c4[k] == c || (c.is_nan() && c4[k].is_nan()),
                    "ceil4({})",
                    v[k]
                );
            }
        }
    }

    #[test]
    fn exp2_is_libms_bit_for_bit() {
        let ints = (-130..=130).map(|i| i as f32);
        let others = [
            -0.0,
            0.5,
            -1.5,
            0.7,
            1e-8,
            f32::NAN,
            f32::INFINITY,
            -f32::INFINITY,
        ];
        for x in ints.chain(others) {
            let (a, b) = (
                exp2(std::hint::black_box(x)),
                std::hint::black_box(x).exp2(),
            );
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "exp2({x})"
            );
        }
    }
}
