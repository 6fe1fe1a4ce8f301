//! `floor` and `ceil` for f32 without a libm call. The x86-64 baseline has no rounding
//! instruction (SSE4.1's `roundss`), so `f32::floor` is a call into libm, which cost 10% of a
//! trilinear lookup (BENCHMARKS.md). These give exactly `f32::floor` / `f32::ceil` for every
//! input (±0, NaN, infinities and values past 2²³, which are already integers, are returned
//! as they are), so lookups through them are bit-identical. Hand-written: no crate offers it.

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
        }
    }
}
