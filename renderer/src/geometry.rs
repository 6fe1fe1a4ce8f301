//! Rays with differentials, orthonormal frames and the offsets that keep secondary rays off
//! the surface they leave.

use glam::Vec3;

/// A ray `o + t·d`, `t` in `[0, tmax)`, with `d` of unit length.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin.
    pub o: Vec3,
    /// Unit direction.
    pub d: Vec3,
    /// Farthest distance considered.
    pub tmax: f32,
}

impl Ray {
    /// A ray with no far limit.
    pub fn new(o: Vec3, d: Vec3) -> Self {
        Ray {
            o,
            d,
            tmax: f32::INFINITY,
        }
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + self.d * t
    }
}

/// Offsets of a ray for a one-pixel step in x and in y (Igehy 1999): what texture filtering
/// turns into a footprint.
#[derive(Clone, Copy, Debug)]
pub struct RayDifferential {
    /// Origin of the ray one pixel to the right.
    pub rx_o: Vec3,
    /// Direction of the ray one pixel to the right.
    pub rx_d: Vec3,
    /// Origin of the ray one pixel down.
    pub ry_o: Vec3,
    /// Direction of the ray one pixel down.
    pub ry_d: Vec3,
}

impl RayDifferential {
    /// Zero offsets: the differentials of `ray` for an integrator that reads none.
    pub fn none(ray: &Ray) -> Self {
        RayDifferential {
            rx_o: ray.o,
            rx_d: ray.d,
            ry_o: ray.o,
            ry_d: ray.d,
        }
    }

    /// Scales the offsets about the main ray (pbrt-v4 scales by max(1/8, 1/√spp)).
    pub fn scaled(&self, ray: &Ray, s: f32) -> Self {
        RayDifferential {
            rx_o: ray.o + (self.rx_o - ray.o) * s,
            rx_d: ray.d + (self.rx_d - ray.d) * s,
            ry_o: ray.o + (self.ry_o - ray.o) * s,
            ry_d: ray.d + (self.ry_d - ray.d) * s,
        }
    }
}

/// An orthonormal frame whose `n` is the local +z axis.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Local x axis.
    pub s: Vec3,
    /// Local y axis.
    pub t: Vec3,
    /// Local z axis (the normal).
    pub n: Vec3,
}

impl Frame {
    /// A frame around unit normal `n` (Duff et al. 2017, branchless and continuous).
    pub fn from_normal(n: Vec3) -> Self {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }

    /// World to local.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }

    /// Local to world.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// γ(n) = nε / (1 − nε) with ε the unit roundoff: the relative error bound of n chained f32
/// operations (Higham; pbrt-v4's `gamma`).
#[inline]
pub fn gamma(n: u32) -> f32 {
    let e = n as f32 * (f32::EPSILON * 0.5);
    e / (1.0 - e)
}

/// Moves `p`, computed with absolute rounding error at most `p_error` per axis, off its surface
/// (geometric normal `ng`) to the side `d` points into: by the error bound projected on the
/// normal, then one float further on each axis that moved — so that a ray leaving it cannot
/// hit the surface it left, however far from the origin it is (pbrt-v4's `OffsetRayOrigin`).
/// pbrt-v4's intersector also rejects hits within its own error of t = 0; obvhs's does not,
/// so the bound here adds the error of that test (γ(4)·|p|, measured from the point, not from
/// the ray's origin) and is never zero (a point on an axis-aligned plane through the origin
/// has no error at all along its normal).
#[inline]
pub fn offset_origin(p: Vec3, p_error: Vec3, ng: Vec3, d: Vec3) -> Vec3 {
    let dist = ng
        .abs()
        .dot(p_error + gamma(4) * p.abs())
        .max(f32::MIN_POSITIVE);
    let off = if d.dot(ng) >= 0.0 {
        ng * dist
    } else {
        -ng * dist
    };
    let po = p + off;
    Vec3::new(
        step_along(po.x, off.x),
        step_along(po.y, off.y),
        step_along(po.z, off.z),
    )
}

/// `x.next_up()` where `off > 0`, `x.next_down()` where `off < 0`, else `x`, without a branch
/// on either sign: which components of an offset are positive, negative or zero changes from
/// hit to hit (every wall of a box has its own), and the branches of the plain form
/// mispredicted on it. Each case is std's: zeros step to the smallest subnormal of the
/// offset's sign, infinities and NaN stay put when there is nowhere further to go.
#[inline(always)]
fn step_along(x: f32, off: f32) -> f32 {
    let (b, o) = (x.to_bits(), off.to_bits());
    // NaN offsets compare false both ways, as in the plain form.
    let moving = off.abs() > 0.0;
    // Moving away from zero (x and the offset of one sign) adds one to the bits, towards it
    // takes one away.
    let away = (b ^ o) >> 31 == 0;
    let stays = x.is_nan() || (x.is_infinite() && away);
    let stepped = if b << 1 == 0 {
        // ±0: the smallest subnormal with the offset's sign.
        (o & 0x8000_0000) | 1
    } else if away {
        b.wrapping_add(1)
    } else {
        b.wrapping_sub(1)
    };
    f32::from_bits(if moving && !stays { stepped } else { b })
}

/// Mirror reflection of `wi` (pointing away from the surface) about `n`.
#[inline]
pub fn reflect(wi: Vec3, n: Vec3) -> Vec3 {
    2.0 * wi.dot(n) * n - wi
}

#[cfg(test)]
mod step_tests {
    use super::*;

    /// `step_along` is the branchy form bit for bit, on special values and random bits.
    #[test]
    fn step_along_is_next_up_or_down() {
        let plain = |x: f32, off: f32| {
            if off > 0.0 {
                x.next_up()
            } else if off < 0.0 {
                x.next_down()
            } else {
                x
            }
        };
        let special = [
            0.0f32,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MIN_POSITIVE,
            1.0,
            -1.0,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        let mut r = crate::sampling::Rng::new(7, 7);
        let random = (0..20_000).map(|_| {
            f32::from_bits((r.next_f32().to_bits() << 9) ^ r.next_f32().to_bits().rotate_left(13))
        });
        let xs: Vec<f32> = special.iter().copied().chain(random).collect();
        for &x in &xs {
            for &off in special.iter().chain(&[3e-7, -2.5e-12]) {
                assert_eq!(
                    step_along(x, off).to_bits(),
                    plain(x, off).to_bits(),
                    "x {x:e} ({:#x}) off {off:e}",
                    x.to_bits()
                );
            }
        }
    }
}
