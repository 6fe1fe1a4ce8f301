//! Four triangles in structure-of-arrays form, tested against one ray at once in the four
//! lanes of a glam `Vec4` (SSE2 on every x86-64, NEON on aarch64, scalar elsewhere).
//!
//! The test is Möller–Trumbore in the layout obvhs's `RtTriangle` uses (e1 = v0 − v1,
//! e2 = v2 − v0, ng = e1 × e2), with every product and sum in the same order as its scalar
//! test, so a lane returns bit for bit the distance obvhs returns for that triangle (tested
//! below). Hand-written: obvhs tests one triangle at a time and no crate offers a packed test
//! with that guarantee.

use glam::{BVec4A, Vec3A, Vec4};

/// One ray, broadcast to four lanes for [`Triangle4::intersect`] and the 4-wide box test.
#[derive(Clone, Copy, Debug)]
pub struct Ray4 {
    /// Origin, one splat per axis.
    pub o: [Vec4; 3],
    /// Direction (no −0.0 components), one splat per axis.
    pub d: [Vec4; 3],
    /// 1 / direction, one splat per axis.
    pub inv_d: [Vec4; 3],
    /// Per axis, the index (0, 2 or 4, plus 1 when the direction is negative) of the bound a
    /// box is entered through in a wide node's bound rows ([`super::wide_node`]); the exit bound is
    /// `near ^ 1`.
    pub near: [usize; 3],
    /// Nearest distance accepted.
    pub tmin: f32,
}

impl Ray4 {
    /// Broadcasts a ray with origin `o`, direction `d` (−0.0 components already made +0.0)
    /// and nearest accepted distance `tmin`.
    #[inline(always)]
    pub fn new(o: Vec3A, d: Vec3A, tmin: f32) -> Ray4 {
        let inv = Vec3A::ONE / d;
        Ray4 {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            d: [Vec4::splat(d.x), Vec4::splat(d.y), Vec4::splat(d.z)],
            inv_d: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            near: [
                usize::from(inv.x < 0.0),
                2 + usize::from(inv.y < 0.0),
                4 + usize::from(inv.z < 0.0),
            ],
            tmin,
        }
    }
}

/// Four triangles, one per lane; unused lanes hold NaN and never report a hit.
///
/// The normal e1 × e2 is not stored but recomputed per test: 144 bytes a pack instead of 192,
/// the same bits as a stored one, and no slower (measured; BENCHMARKS.md).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub struct Triangle4 {
    v0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
}

impl Triangle4 {
    /// Packs up to four triangles given by their vertices; missing lanes are left empty.
    pub fn new(tris: &[[Vec3A; 3]]) -> Triangle4 {
        assert!(tris.len() <= 4, "a pack holds four triangles");
        let mut lanes = [[[f32::NAN; 4]; 3]; 3]; // [field][axis][lane]
        for (l, &[a, b, c]) in tris.iter().enumerate() {
            let e1 = a - b;
            let e2 = c - a;
            for (f, v) in [a, e1, e2].into_iter().enumerate() {
                for axis in 0..3 {
                    lanes[f][axis][l] = v[axis];
                }
            }
        }
        let field = |f: usize| lanes[f].map(Vec4::from_array);
        Triangle4 {
            v0: field(0),
            e1: field(1),
            e2: field(2),
        }
    }

    /// The nearest lane whose triangle `r` meets at a distance in [tmin, tmax], as
    /// (distance, lane); the lowest lane wins a tie.
    #[inline(always)]
    pub fn intersect(&self, r: &Ray4, tmax: f32) -> Option<(f32, usize)> {
        let (t, hit) = self.distances(r, tmax);
        let mask = hit.bitmask();
        if mask == 0 {
            return None;
        }
        let t = Vec4::select(hit, t, Vec4::INFINITY);
        let nearest = t.min_element();
        let lane = (t.cmpeq(Vec4::splat(nearest)) & hit)
            .bitmask()
            .trailing_zeros();
        Some((nearest, lane as usize))
    }

    /// Whether `r` meets any of the triangles at a distance in [tmin, tmax].
    #[inline(always)]
    pub fn any(&self, r: &Ray4, tmax: f32) -> bool {
        self.distances(r, tmax).1.any()
    }

    /// Each lane's hit distance and whether it is a hit in [tmin, tmax].
    #[inline(always)]
    fn distances(&self, r: &Ray4, tmax: f32) -> (Vec4, BVec4A) {
        let [dx, dy, dz] = r.d;
        let cx = self.v0[0] - r.o[0];
        let cy = self.v0[1] - r.o[1];
        let cz = self.v0[2] - r.o[2];
        // r = d × c, component by component as glam's cross.
        let rx = dy * cz - dz * cy;
        let ry = dz * cx - dx * cz;
        let rz = dx * cy - dy * cx;
        // ng = e1 × e2, as glam's cross (and obvhs's stored normal).
        let ([e1x, e1y, e1z], [e2x, e2y, e2z]) = (self.e1, self.e2);
        let ngx = e1y * e2z - e1z * e2y;
        let ngy = e1z * e2x - e1x * e2z;
        let ngz = e1x * e2y - e1y * e2x;
        let inv_det = Vec4::ONE / (ngx * dx + ngy * dy + ngz * dz);
        let u = (rx * e2x + ry * e2y + rz * e2z) * inv_det;
        let v = (rx * e1x + ry * e1y + rz * e1z) * inv_det;
        let w = Vec4::ONE - u - v;
        let t = (ngx * cx + ngy * cy + ngz * cz) * inv_det;
        // A set sign bit in u, v or w (−0.0 included) is a miss, as in obvhs's test.
        let negative = u.is_negative_bitmask() | v.is_negative_bitmask() | w.is_negative_bitmask();
        let inside = BVec4A::from_array([
            negative & 1 == 0,
            negative & 2 == 0,
            negative & 4 == 0,
            negative & 8 == 0,
        ]);
        let hit = inside
            & inv_det.cmpne(Vec4::ZERO)
            & t.cmpge(Vec4::splat(r.tmin))
            & t.cmple(Vec4::splat(tmax));
        (t, hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;
    use obvhs::ray::Ray as BRay;
    use obvhs::rt_triangle::RtTriangle;

    fn point(rng: &mut Rng) -> Vec3A {
        let [a, b] = rng.next_2d().to_array();
        Vec3A::new(a * 2.0 - 1.0, b * 2.0 - 1.0, rng.next_f32() * 2.0 - 1.0)
    }

    /// Every lane agrees bit for bit with obvhs's scalar test, hits and misses, over random
    /// triangles and rays aimed near them; empty lanes never hit.
    #[test]
    fn lanes_match_obvhs_bit_for_bit() {
        let mut rng = Rng::new(7, 11);
        let (mut hits, mut compared) = (0, 0);
        for _ in 0..20_000 {
            let n = 1 + (rng.next_f32() * 4.0) as usize % 4;
            let tris: Vec<[Vec3A; 3]> = (0..n)
                .map(|_| [point(&mut rng), point(&mut rng), point(&mut rng)])
                .collect();
            let pack = Triangle4::new(&tris);
            let o = point(&mut rng) * 4.0;
            let d = (point(&mut rng) * 0.5 - o).normalize() + Vec3A::ZERO;
            let tmax = if rng.next_f32() < 0.5 {
                f32::INFINITY
            } else {
                4.0
            };
            let r = Ray4::new(o, d, 0.0);
            let (t, hit) = pack.distances(&r, tmax);
            let (t, hit) = (t.to_array(), hit.bitmask());
            for (lane, &tl) in t.iter().enumerate() {
                let scalar = tris.get(lane).map_or(f32::INFINITY, |&[a, b, c]| {
                    RtTriangle::new(a, b, c).intersect(&BRay::new(o, d, 0.0, tmax))
                });
                let packed = if hit & (1 << lane) != 0 {
                    tl
                } else {
                    f32::INFINITY
                };
                assert_eq!(scalar.to_bits(), packed.to_bits(), "lane {lane} of {n}");
                compared += 1;
                hits += usize::from(scalar.is_finite());
            }
            let nearest = (0..n)
                .map(|l| (t[l], l))
                .filter(|&(_, l)| hit & (1 << l) != 0)
                .fold(None, |m: Option<(f32, usize)>, x| match m {
                    Some(m) if m.0 <= x.0 => Some(m),
                    _ => Some(x),
                });
            assert_eq!(pack.intersect(&r, tmax), nearest);
            assert_eq!(pack.any(&r, tmax), nearest.is_some());
        }
        assert!(hits > compared / 20, "{hits} hits of {compared}");
    }
}
