//! Barycentric angular interpolation: each dome is triangulated (Delaunay, by the `spade`
//! crate) in the parabolic projection (x/(1+z), y/(1+z)), which maps the hemisphere to the unit
//! disk with no seam at φ = 0/360°; a direction's weights are its barycentric coordinates in the
//! triangle holding its projection. Past the dome's outermost ring (outside the convex hull),
//! the direction is projected onto the nearest hull edge and weighs that edge's two ends, so
//! grazing directions keep the outer ring's values instead of fading to black.

use super::angular::{AngularInterpolation, PairWeights};
use super::dome::Dome;
use glam::{Vec2, Vec3};
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// Cells per side of the point-location grid over [−1, 1]².
const GRID: usize = 16;

/// The parabolic projection of an upper-hemisphere unit vector into the unit disk.
pub fn parabolic(v: Vec3) -> Vec2 {
    Vec2::new(v.x, v.y) / (1.0 + v.z.max(0.0))
}

/// One dome's triangulation with a grid for point location and its hull edges.
#[derive(Clone, Debug)]
pub struct DomeTriangulation {
    points: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
    /// Triangles whose bounding box meets each grid cell, row-major.
    cells: Vec<Vec<u32>>,
    /// Convex-hull edges (vertex pairs).
    hull: Vec<[u32; 2]>,
}

impl DomeTriangulation {
    /// Triangulates `dome` (a validated one: at least three distinct directions).
    pub fn new(dome: &Dome) -> Self {
        let points: Vec<Vec2> = dome.vectors().into_iter().map(parabolic).collect();
        let verts: Vec<Point2<f64>> = points
            .iter()
            .map(|p| Point2::new(p.x as f64, p.y as f64))
            .collect();
        let tri = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(verts)
            .expect("validated domes have distinct, finite directions");
        let triangles: Vec<[u32; 3]> = tri
            .inner_faces()
            .map(|f| f.vertices().map(|v| v.fix().index() as u32))
            .collect();
        let hull: Vec<[u32; 2]> = tri
            .convex_hull()
            .map(|e| e.vertices().map(|v| v.fix().index() as u32))
            .collect();
        let mut cells = vec![Vec::new(); GRID * GRID];
        let cell_of = |x: f32| {
            (((x + 1.0) * 0.5 * GRID as f32) as isize).clamp(0, GRID as isize - 1) as usize
        };
        for (t, idx) in triangles.iter().enumerate() {
            let p = idx.map(|i| points[i as usize]);
            let lo = p[0].min(p[1]).min(p[2]);
            let hi = p[0].max(p[1]).max(p[2]);
            for cy in cell_of(lo.y)..=cell_of(hi.y) {
                for cx in cell_of(lo.x)..=cell_of(hi.x) {
                    cells[cy * GRID + cx].push(t as u32);
                }
            }
        }
        DomeTriangulation {
            points,
            triangles,
            cells,
            hull,
        }
    }

    /// The triangle count (for reports and tests).
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Up to three (direction index, weight) pairs for an upper-hemisphere unit vector; the
    /// weights are non-negative and sum to 1.
    pub fn weights(&self, v: Vec3) -> [(u32, f32); 3] {
        let q = parabolic(v);
        let cx = (((q.x + 1.0) * 0.5 * GRID as f32) as isize).clamp(0, GRID as isize - 1) as usize;
        let cy = (((q.y + 1.0) * 0.5 * GRID as f32) as isize).clamp(0, GRID as isize - 1) as usize;
        for &t in &self.cells[cy * GRID + cx] {
            let idx = self.triangles[t as usize];
            let [a, b, c] = idx.map(|i| self.points[i as usize]);
            let det = (b - a).perp_dot(c - a);
            if det.abs() < 1e-12 {
                continue;
            }
            // Barycentric weights of b and c: ratios of signed areas.
            let wb = (q - a).perp_dot(c - a) / det;
            let wc = (b - a).perp_dot(q - a) / det;
            let wa = 1.0 - wb - wc;
            const EPS: f32 = -1e-5;
            if wa >= EPS && wb >= EPS && wc >= EPS {
                let (wa, wb, wc) = (wa.max(0.0), wb.max(0.0), wc.max(0.0));
                let s = wa + wb + wc;
                return [(idx[0], wa / s), (idx[1], wb / s), (idx[2], wc / s)];
            }
        }
        self.nearest_on_hull(q)
    }

    /// Weights of the point of the hull nearest to `q` (outside the triangulation).
    fn nearest_on_hull(&self, q: Vec2) -> [(u32, f32); 3] {
        let mut best = (f32::INFINITY, [(0u32, 1.0f32), (0, 0.0), (0, 0.0)]);
        for &[i, j] in &self.hull {
            let (a, b) = (self.points[i as usize], self.points[j as usize]);
            let ab = b - a;
            let t = ((q - a).dot(ab) / ab.length_squared().max(1e-20)).clamp(0.0, 1.0);
            let d = (a + ab * t).distance_squared(q);
            if d < best.0 {
                best = (d, [(i, 1.0 - t), (j, t), (j, 0.0)]);
            }
        }
        best.1
    }
}

/// Barycentric interpolation for light and view separately: 3 × 3 weighted pairs.
#[derive(Clone, Debug)]
pub struct Barycentric {
    views: DomeTriangulation,
    lights: DomeTriangulation,
}

impl Barycentric {
    /// Triangulates both domes.
    pub fn new(views: &Dome, lights: &Dome) -> Self {
        Barycentric {
            views: DomeTriangulation::new(views),
            lights: DomeTriangulation::new(lights),
        }
    }
}

impl AngularInterpolation for Barycentric {
    fn weights(&self, view: Vec3, light: Vec3) -> PairWeights {
        let mut out = PairWeights::default();
        if view.z <= 0.0 || light.z <= 0.0 {
            return out;
        }
        let wv = self.views.weights(view);
        let wl = self.lights.weights(light);
        for &(v, a) in &wv {
            for &(l, b) in &wl {
                if a * b > 0.0 {
                    out.push(v, l, a * b);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangulation_covers_the_dome_and_interpolates_linearly_in_the_projection() {
        let d = Dome::ubo2014();
        let t = DomeTriangulation::new(&d);
        // 151 points, hull of 24 (the outer ring): 2n − 2 − h triangles.
        assert_eq!(t.triangle_count(), 2 * 151 - 2 - 24);
        // A linear function of the projected position is reproduced inside the hull.
        let f = |p: Vec2| 0.3 + 2.0 * p.x - 0.7 * p.y;
        let pts: Vec<Vec2> = d.vectors().into_iter().map(parabolic).collect();
        let mut rng = crate::sampling::Rng::new(1, 2);
        for _ in 0..1000 {
            let v = crate::sampling::square_to_cosine_hemisphere(rng.next_2d());
            if v.z < 75f32.to_radians().cos() + 0.01 {
                continue;
            }
            let w = t.weights(v);
            let got: f32 = w.iter().map(|&(i, a)| a * f(pts[i as usize])).sum();
            assert!((got - f(parabolic(v))).abs() < 1e-4, "{v}: {got}");
        }
    }

    #[test]
    fn grazing_directions_keep_the_outer_ring() {
        let d = Dome::ubo2014();
        let t = DomeTriangulation::new(&d);
        // θ = 85°: beyond the last ring (75°); all weight on outer-ring directions.
        let v = super::super::dome::Direction::degrees(85.0, 3.0).vector();
        let w = t.weights(v);
        let s: f32 = w.iter().map(|p| p.1).sum();
        assert!((s - 1.0).abs() < 1e-6);
        for &(i, a) in &w {
            if a > 0.0 {
                assert!(i >= 127, "direction {i} is not on the outer ring");
            }
        }
        // Continuous across φ = 0: directions at ±0.1° agree.
        let a = t.weights(super::super::dome::Direction::degrees(40.0, 0.1).vector());
        let b = t.weights(super::super::dome::Direction::degrees(40.0, 359.9).vector());
        let mass =
            |w: &[(u32, f32); 3], k: u32| w.iter().filter(|p| p.0 == k).map(|p| p.1).sum::<f32>();
        for k in 0..151 {
            assert!((mass(&a, k) - mass(&b, k)).abs() < 0.02);
        }
    }
}
