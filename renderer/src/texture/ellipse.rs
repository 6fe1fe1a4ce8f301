//! The footprint ellipse of a lookup: the image of a unit circle under the screen-to-texel
//! Jacobian (Heckbert 1989), with its eccentricity clamped for bounded cost.

use super::round::dim_f32;
use super::UvFootprint;
use glam::{Vec2, Vec4};

/// A texel-space ellipse: centre and the two semi-axis vectors (major first).
#[derive(Clone, Copy, Debug)]
pub struct Ellipse {
    /// Centre, in level-0 texel coordinates (y down, as image rows).
    pub center: Vec2,
    /// Major semi-axis vector, level-0 texels.
    pub major: Vec2,
    /// Minor semi-axis vector, level-0 texels.
    pub minor: Vec2,
    /// True when the minor axis was lengthened to respect the anisotropy cap.
    pub clamped: bool,
}

/// The screen-to-texel Jacobian J = [a b] of a footprint (texel space, y down its rows) and
/// the eigen-decomposition of J·Jᵀ: the major axis's direction and both eigenvalues (the
/// squared semi-axis lengths).
struct Singular {
    a: Vec2,
    b: Vec2,
    dir: Vec2,
    l1: f32,
    l2: f32,
}

impl Singular {
    #[inline]
    fn of(fp: &UvFootprint, w: usize, h: usize) -> Self {
        let (wf, hf) = (dim_f32(w), dim_f32(h));
        // Texel space has y pointing down the rows, so v derivatives change sign.
        let a = Vec2::new(fp.duv_dx.x * wf, -fp.duv_dx.y * hf);
        let b = Vec2::new(fp.duv_dy.x * wf, -fp.duv_dy.y * hf);
        // Semi-axes are the singular vectors of J = [a b]: eigenvectors of J·Jᵀ.
        let m00 = a.x * a.x + b.x * b.x;
        let m01 = a.x * a.y + b.x * b.y;
        let m11 = a.y * a.y + b.y * b.y;
        let tr = m00 + m11;
        let disc = ((m00 - m11) * (m00 - m11) + 4.0 * m01 * m01).sqrt();
        let l1 = (0.5 * (tr + disc)).max(0.0);
        let l2 = (0.5 * (tr - disc)).max(0.0);
        let dir = if m01.abs() > 1e-20 {
            Vec2::new(l1 - m11, m01).normalize()
        } else if m00 >= m11 {
            Vec2::X
        } else {
            Vec2::Y
        };
        Singular { a, b, dir, l1, l2 }
    }
}

impl Ellipse {
    /// Exactly `from_footprint(fp, w, h, f32::INFINITY).major_len()`, without the minor axis
    /// (trilinear filtering needs only the major). The minor's length is finite whenever the
    /// major's is (`min` drops a NaN quotient, and an infinite one yields the major), so the
    /// major is zeroed under the same condition, and an infinite cap clamps nothing.
    #[inline]
    pub fn major_len_of(fp: &UvFootprint, w: usize, h: usize) -> f32 {
        let s = Singular::of(fp, w, h);
        let la = s.l1.sqrt();
        let la = if la.is_finite() { la } else { 0.0 };
        (s.dir * la).length()
    }

    /// [`Ellipse::major_len_of`] of four footprints at once, one per SIMD lane (batched
    /// trilinear lookups). Each lane performs the scalar version's operations in its order,
    /// branches turned into selects under the same conditions, so every lane is bit-identical
    /// to it (a test checks degenerate, infinite and NaN footprints too).
    #[inline]
    pub fn major_len_of4(fps: [&UvFootprint; 4], w: usize, h: usize) -> Vec4 {
        use super::round::sqrt4;
        let (wf, hf) = (Vec4::splat(dim_f32(w)), Vec4::splat(dim_f32(h)));
        let lane = |f: fn(&UvFootprint) -> f32| Vec4::from_array(fps.map(f));
        let ax = lane(|f| f.duv_dx.x) * wf;
        let ay = lane(|f| -f.duv_dx.y) * hf;
        let bx = lane(|f| f.duv_dy.x) * wf;
        let by = lane(|f| -f.duv_dy.y) * hf;
        let m00 = ax * ax + bx * bx;
        let m01 = ax * ay + bx * by;
        let m11 = ay * ay + by * by;
        let tr = m00 + m11;
        let d = m00 - m11;
        let disc = sqrt4(d * d + Vec4::splat(4.0) * m01 * m01);
        // `_mm_max_ps` returns its second operand when the first is NaN, as `f32::max` does.
        let l1 = (Vec4::splat(0.5) * (tr + disc)).max(Vec4::ZERO);
        let (vx, vy) = (l1 - m11, m01);
        let r = Vec4::ONE / sqrt4(vx * vx + vy * vy);
        let skewed = m01.abs().cmpgt(Vec4::splat(1e-20));
        let wide = m00.cmpge(m11);
        let dx = Vec4::select(skewed, vx * r, Vec4::select(wide, Vec4::ONE, Vec4::ZERO));
        let dy = Vec4::select(skewed, vy * r, Vec4::select(wide, Vec4::ZERO, Vec4::ONE));
        let la = sqrt4(l1);
        let la = Vec4::select(la.is_finite_mask(), la, Vec4::ZERO);
        let (x, y) = (dx * la, dy * la);
        sqrt4(x * x + y * y)
    }

    /// The ellipse of `fp` on a `w` × `h` image, eccentricity capped at `max_aniso`.
    pub fn from_footprint(fp: &UvFootprint, w: usize, h: usize, max_aniso: f32) -> Self {
        let (wf, hf) = (dim_f32(w), dim_f32(h));
        let center = Vec2::new(fp.uv.x * wf, (1.0 - fp.uv.y) * hf);
        let Singular { a, b, dir, l1, l2 } = Singular::of(fp, w, h);
        // σ₂ = |det J| / σ₁: the eigenvalue difference (tr − disc) / 2 cancels catastrophically
        // in f32 for eccentric footprints.
        let det = (a.x * b.y - a.y * b.x).abs();
        let la = l1.sqrt();
        let lb = if la > 0.0 {
            (det / la).min(la)
        } else {
            l2.sqrt()
        };
        let (mut la, mut lb) = (la, lb);
        if !(la.is_finite() && lb.is_finite()) {
            la = 0.0;
            lb = 0.0;
        }
        let mut clamped = false;
        if lb * max_aniso < la {
            lb = la / max_aniso;
            clamped = true;
        }
        let perp = Vec2::new(-dir.y, dir.x);
        Ellipse {
            center,
            major: dir * la,
            minor: perp * lb,
            clamped,
        }
    }

    /// Length of the major semi-axis.
    pub fn major_len(&self) -> f32 {
        self.major.length()
    }

    /// Length of the minor semi-axis.
    pub fn minor_len(&self) -> f32 {
        self.minor.length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_of_an_axis_aligned_footprint() {
        let fp = UvFootprint {
            uv: Vec2::splat(0.5),
            duv_dx: Vec2::new(0.0, 0.1),
            duv_dy: Vec2::new(0.02, 0.0),
        };
        let e = Ellipse::from_footprint(&fp, 100, 100, 16.0);
        assert!((e.major_len() - 10.0).abs() < 1e-4 && (e.minor_len() - 2.0).abs() < 1e-4);
        assert!(e.major.x.abs() < 1e-4 && !e.clamped);
        let e = Ellipse::from_footprint(&fp, 100, 100, 4.0);
        assert!(e.clamped && (e.minor_len() - 2.5).abs() < 1e-4);
    }
}
