//! The pixel-area filter: the exact integral of a mip level's bilinear reconstruction over the
//! footprint parallelogram J·[−½, ½]² of the camera's box pixel, J holding the two
//! texture-space differentials — the quantity a box-filtered render converges to, rather than
//! a Gaussian stand-in for it.
//!
//! The bilinear reconstruction is bilinear on each cell between four texel centres, and the
//! parallelogram is convex, so the integral is exact: the parallelogram is clipped to each
//! cell it overlaps (Sutherland–Hodgman, first to the cell's row, then to the cell), the
//! clipped polygon's moments ∫1, ∫s, ∫t, ∫st come from Green's theorem, and they weight the
//! cell's four texels ("tent-weighted": each texel's weight is the tent convolved with the
//! parallelogram). Weights are normalised by their sum, the parallelogram's area, so a
//! constant comes out exactly and a linear ramp exactly (its bilinear reconstruction is
//! itself).
//!
//! As EWA: eccentricity is clamped at `max_anisotropy` by lengthening the minor singular
//! value (J' = J + (σ₂' − σ₂)·u₂v₂ᵀ, so the parallelogram keeps its orientation), the level is
//! log2 of the minor singular value plus [`LEVEL_OFFSET`] plus `lod_bias` — where the
//! parallelogram is √2 texels across its narrow direction — and the two levels around it are
//! blended. Footprints after a
//! diffuse bounce are ray cones whose two offsets are the cone's width across and along the
//! surface: `area` integrates over that rectangle, the box of the cone's width, which is the
//! pixel box the cone stands for.

use super::ellipse::Ellipse;
use super::pyramid::{blend_levels, level_of};
use super::round::{dim_f32, exp2};
use super::{FilterStats, Image, ImageTexture, TextureFilter, UvFootprint, Wrap};
use glam::{Vec2, Vec4};

/// The pixel-area (box footprint) filter.
pub struct Area;

/// Levels added to log2 of the minor singular value: −½, where the parallelogram is √2 texels
/// across. The integral is exact on any level, so a finer level only removes the pyramid's own
/// Lanczos blur, at four times the texels per level. Measured at pixel centres against the
/// box-filtered ground truths (`weft render --sampler center --spp 1 --filter area --lod-bias
/// B`), RMSE at offsets 0 / −0.5 / −1: grazing 0.0119 / 0.0121 / 0.0162 (38 / 47 / 50 texels;
/// at −1 the horizon, where the first-order footprint is smallest against the pixel's true
/// one, loses its blur), zone plate 0.0314 / 0.0117 / 0.0111 (28 / 25 / 21), mirror 0.0373 /
/// 0.0266 / 0.0269 (44 / 61 / 74).
pub const LEVEL_OFFSET: f32 = -0.5;

/// Most vertices a clipped parallelogram can have (4 + one per clipping line).
const MAX_VERTS: usize = 8;

/// A small convex polygon held on the stack.
#[derive(Clone, Copy)]
struct Poly {
    v: [Vec2; MAX_VERTS],
    n: usize,
}

impl Poly {
    fn new(v: &[Vec2]) -> Self {
        let mut p = Poly {
            v: [Vec2::ZERO; MAX_VERTS],
            n: v.len(),
        };
        p.v[..v.len()].copy_from_slice(v);
        p
    }

    fn verts(&self) -> &[Vec2] {
        &self.v[..self.n]
    }

    /// The part with coordinate `axis` ≥ `bound` (`keep_above`) or ≤ `bound`.
    fn clip(&self, axis: usize, bound: f32, keep_above: bool) -> Poly {
        let inside = |p: Vec2| {
            let x = if axis == 0 { p.x } else { p.y };
            if keep_above {
                x >= bound
            } else {
                x <= bound
            }
        };
        let mut out = Poly {
            v: [Vec2::ZERO; MAX_VERTS],
            n: 0,
        };
        let vs = self.verts();
        for k in 0..vs.len() {
            let (p, q) = (vs[k], vs[(k + 1) % vs.len()]);
            let (ip, iq) = (inside(p), inside(q));
            if ip && out.n < MAX_VERTS {
                out.v[out.n] = p;
                out.n += 1;
            }
            if ip != iq && out.n < MAX_VERTS {
                let (a, b) = if axis == 0 { (p.x, q.x) } else { (p.y, q.y) };
                let t = (bound - a) / (b - a);
                let mut x = p + (q - p) * t;
                if axis == 0 {
                    x.x = bound;
                } else {
                    x.y = bound;
                }
                out.v[out.n] = x;
                out.n += 1;
            }
        }
        out
    }

    /// (min, max) of coordinate `axis`.
    fn range(&self, axis: usize) -> (f32, f32) {
        self.verts()
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                let x = if axis == 0 { p.x } else { p.y };
                (lo.min(x), hi.max(x))
            })
    }

    /// ∫1, ∫x, ∫y, ∫xy over the polygon relative to `origin` (Green's theorem), orientation
    /// made positive.
    fn moments(&self, origin: Vec2) -> [f32; 4] {
        let vs = self.verts();
        let mut m = [0.0f32; 4];
        for k in 0..vs.len() {
            let (p, q) = (vs[k] - origin, vs[(k + 1) % vs.len()] - origin);
            let c = p.x * q.y - q.x * p.y;
            m[0] += c;
            m[1] += (p.x + q.x) * c;
            m[2] += (p.y + q.y) * c;
            m[3] += (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y) * c;
        }
        let s = if m[0] < 0.0 { -1.0 } else { 1.0 };
        [
            m[0] * 0.5 * s,
            m[1] / 6.0 * s,
            m[2] / 6.0 * s,
            m[3] / 24.0 * s,
        ]
    }
}

/// Length of the union of two column intervals (inclusive; `None` is empty).
fn union_len(a: Option<(i64, i64)>, b: Option<(i64, i64)>) -> u64 {
    match (a, b) {
        (None, None) => 0,
        (Some((l, h)), None) | (None, Some((l, h))) => (h - l + 1) as u64,
        (Some((l0, h0)), Some((l1, h1))) => {
            if l1 > h0 + 1 || l0 > h1 + 1 {
                (h0 - l0 + 1 + h1 - l1 + 1) as u64
            } else {
                (h0.max(h1) - l0.min(l1) + 1) as u64
            }
        }
    }
}

/// The integral of `img`'s bilinear reconstruction over the parallelogram with centre `c` and
/// sides `a`, `b` (in `img`'s texels, y down), divided by its area. Returns (value, distinct
/// texels read); `None` when the parallelogram has no area.
pub fn area_level(img: &Image, wrap: Wrap, c: Vec2, a: Vec2, b: Vec2) -> Option<(Vec4, u64)> {
    let (ha, hb) = (a * 0.5, b * 0.5);
    let p = Poly::new(&[c - ha - hb, c + ha - hb, c + ha + hb, c - ha + hb]);
    let (y_lo, y_hi) = p.range(1);
    // Cell row j spans y in [j + ½, j + 1½] between texel rows j and j + 1.
    let j0 = super::round::floor(y_lo - 0.5) as i64;
    let j1 = super::round::floor(y_hi - 0.5) as i64;
    let mut acc = Vec4::ZERO;
    let mut wsum = 0.0f32;
    let mut texels = 0u64;
    let mut prev: Option<(i64, i64)> = None;
    let tex = |x: i64, y: i64| img.texel(wrap.u.apply(x, img.width), wrap.v.apply(y, img.height));
    for j in j0..=j1 {
        let (cy0, cy1) = (j as f32 + 0.5, j as f32 + 1.5);
        let row = p.clip(1, cy0, true).clip(1, cy1, false);
        let mut span: Option<(i64, i64)> = None;
        if row.n >= 3 {
            let (x_lo, x_hi) = row.range(0);
            let i0 = super::round::floor(x_lo - 0.5) as i64;
            let i1 = super::round::floor(x_hi - 0.5) as i64;
            for i in i0..=i1 {
                let (cx0, cx1) = (i as f32 + 0.5, i as f32 + 1.5);
                let cell = row.clip(0, cx0, true).clip(0, cx1, false);
                if cell.n < 3 {
                    continue;
                }
                let [m, ms, mt, mst] = cell.moments(Vec2::new(cx0, cy0));
                if m <= 0.0 {
                    continue;
                }
                let w00 = m - ms - mt + mst;
                let w10 = ms - mst;
                let w01 = mt - mst;
                acc += tex(i, j) * w00
                    + tex(i + 1, j) * w10
                    + tex(i, j + 1) * w01
                    + tex(i + 1, j + 1) * mst;
                wsum += m;
                span = Some(span.map_or((i, i + 1), |(l, _)| (l, i + 1)));
            }
        }
        // Texel row j is shared by cell rows j − 1 and j.
        texels += union_len(prev, span);
        prev = span;
    }
    texels += union_len(prev, None);
    (wsum > 0.0).then(|| (acc / wsum, texels))
}

/// The footprint's texel-space Jacobian columns (y down), with the minor singular value grown
/// to at least 1/`max_aniso` of the major. Returns (a, b, minor singular value, clamped).
pub fn clamped_jacobian(
    fp: &UvFootprint,
    w: usize,
    h: usize,
    max_aniso: f32,
) -> (Vec2, Vec2, f32, bool) {
    let (wf, hf) = (dim_f32(w), dim_f32(h));
    let a = Vec2::new(fp.duv_dx.x * wf, -fp.duv_dx.y * hf);
    let b = Vec2::new(fp.duv_dy.x * wf, -fp.duv_dy.y * hf);
    let e = Ellipse::from_footprint(fp, w, h, f32::INFINITY);
    let s1 = e.major_len();
    // σ₂ = |det J| / σ₁, accurate where the eigenvalue form cancels.
    let s2 = if s1 > 0.0 {
        ((a.x * b.y - a.y * b.x).abs() / s1).min(s1)
    } else {
        0.0
    };
    let target = s1 / max_aniso.max(1.0);
    if s2 >= target || s1 <= 0.0 {
        return (a, b, s2, false);
    }
    let u1 = e.major / s1;
    let u2 = Vec2::new(-u1.y, u1.x);
    // v₂ with J·v₂ = σ₂·u₂: Jᵀu₂/σ₂, or perpendicular to v₁ = Jᵀu₁/σ₁ when σ₂ vanishes.
    let v2 = if s2 > 1e-6 * s1 {
        Vec2::new(a.dot(u2), b.dot(u2)) / s2
    } else {
        let v1 = Vec2::new(a.dot(u1), b.dot(u1)) / s1;
        Vec2::new(-v1.y, v1.x)
    };
    let grow = target - s2;
    (a + u2 * (grow * v2.x), b + u2 * (grow * v2.y), target, true)
}

impl TextureFilter for Area {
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
        let (w, h) = (tex.image.width, tex.image.height);
        let (a, b, minor, clamped) = clamped_jacobian(fp, w, h, tex.max_anisotropy);
        if !(minor > 0.0 && minor.is_finite()) {
            return super::bilinear::Bilinear.lookup(tex, fp, u, stats);
        }
        let level = level_of(minor * exp2(LEVEL_OFFSET + tex.lod_bias), mip.levels.len());
        let c = Vec2::new(fp.uv.x * dim_f32(w), (1.0 - fp.uv.y) * dim_f32(h));
        let mut total = 0;
        let (v, levels) = blend_levels(level, mip.levels.len(), |l| {
            let img = &mip.levels[l];
            let s = Vec2::new(
                dim_f32(img.width) / dim_f32(w),
                dim_f32(img.height) / dim_f32(h),
            );
            let (mut al, mut bl) = (a * s, b * s);
            // Past the coarsest level the parallelogram can stay large; its integral is about
            // that level's mean, so shrink it (keeping its shape) to two texels across.
            let across = minor * s.min_element();
            if across > 2.0 {
                al *= 2.0 / across;
                bl *= 2.0 / across;
            }
            match area_level(img, tex.wrap, c * s, al, bl) {
                Some((v, n)) => {
                    total += n;
                    v
                }
                None => {
                    total += 4;
                    super::bilinear::bilinear_at(img, tex.wrap, c.x * s.x, c.y * s.y)
                }
            }
        });
        stats.record(total, levels, clamped);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> Image {
        let mut img = Image::filled(w, h, Vec4::ONE);
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
                img.texels[y * w + x] = Vec4::new(0.25 * cx + 0.5 * cy, 3.0, cx * 0.1, 1.0);
            }
        }
        img
    }

    #[test]
    fn a_constant_integrates_to_itself_and_a_ramp_to_its_centre() {
        let img = ramp(64, 64);
        let wrap = Wrap {
            u: super::super::WrapMode::Clamp,
            v: super::super::WrapMode::Clamp,
        };
        // Rotated, sheared parallelograms well inside the image: the ramp is linear there.
        for (c, a, b) in [
            (
                Vec2::new(20.3, 31.7),
                Vec2::new(7.0, 2.0),
                Vec2::new(-1.0, 3.5),
            ),
            (
                Vec2::new(32.0, 32.0),
                Vec2::new(0.3, 0.1),
                Vec2::new(0.05, 0.4),
            ),
            (
                Vec2::new(40.1, 17.9),
                Vec2::new(12.0, -9.0),
                Vec2::new(0.5, 0.7),
            ),
        ] {
            let (v, n) = area_level(&img, wrap, c, a, b).unwrap();
            let want = 0.25 * c.x + 0.5 * c.y;
            assert!((v.x - want).abs() < 1e-4 * want, "{v} vs {want}");
            assert!((v.y - 3.0).abs() < 1e-5, "constant: {}", v.y);
            assert!((v.z - 0.1 * c.x).abs() < 1e-4, "{}", v.z);
            assert!(n >= 4);
        }
    }

    #[test]
    fn texels_counted_are_those_with_weight() {
        let img = ramp(16, 16);
        // The square [7, 9]²: texels whose tent (one texel either side of its centre) overlaps
        // it have centres 6.5 to 9.5, a 4 × 4 block.
        let (_, n) = area_level(
            &img,
            Wrap::default(),
            Vec2::new(8.0, 8.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, 2.0),
        )
        .unwrap();
        assert_eq!(n, 16);
    }

    #[test]
    fn the_clamped_jacobian_keeps_the_major_axis_and_caps_eccentricity() {
        let fp = UvFootprint {
            uv: Vec2::splat(0.5),
            duv_dx: Vec2::new(0.32, 0.0),
            duv_dy: Vec2::new(0.0, 0.001),
        };
        let (a, b, minor, clamped) = clamped_jacobian(&fp, 100, 100, 8.0);
        assert!(clamped && (minor - 4.0).abs() < 1e-4, "{minor}");
        assert!((a - Vec2::new(32.0, 0.0)).length() < 1e-3, "{a}");
        assert!((b.length() - 4.0).abs() < 1e-3, "{b}");
    }
}
