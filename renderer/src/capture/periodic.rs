//! Ray queries in a periodic tile: the geometry of one period (plus its eight neighbours, for
//! overhangs) is traced inside the column x, y ∈ [0, 1); a ray leaving the column through a side
//! re-enters through the opposite side, so shadows, masking and interreflection across tile
//! borders see the infinitely repeated surface.

use crate::accel::{Accel, SurfaceInteraction};
use crate::geometry::Ray;
use crate::scene::Scene;
use glam::Vec3;

/// Column crossings after which a ray is given up (a ray parallel to the surface inside a
/// slab of geometry would otherwise cross forever).
const MAX_CROSSINGS: usize = 4096;
/// Margin beyond the geometry's z range where a ray counts as having left the slab.
const Z_MARGIN: f32 = 1e-3;

/// The tile's geometry as an infinite periodic surface.
pub struct Periodic<'a> {
    /// The 3 × 3 periods of geometry.
    pub scene: &'a Scene,
    /// Their BVH.
    pub accel: &'a Accel,
    /// Lowest z of the geometry.
    pub z_lo: f32,
    /// Highest z of the geometry.
    pub z_hi: f32,
}

/// `p` moved by whole periods into x, y ∈ [0, 1).
pub fn wrap(p: Vec3) -> Vec3 {
    let w = |x: f32| {
        let f = x - x.floor();
        if f >= 1.0 {
            0.0
        } else {
            f
        }
    };
    Vec3::new(w(p.x), w(p.y), p.z)
}

/// The point where a ray along `d` leaves the column at `p`, moved to where it re-enters:
/// an axis at its far side in `d`'s direction jumps by one period (so a point exactly on the
/// boundary it is heading out of never stalls the walk).
fn reenter(p: Vec3, d: Vec3) -> Vec3 {
    let axis = |x: f32, dx: f32| {
        let x = if dx < 0.0 && x <= 0.0 {
            x + 1.0
        } else if dx > 0.0 && x >= 1.0 {
            x - 1.0
        } else {
            x
        };
        x.clamp(0.0, 1.0)
    };
    Vec3::new(axis(p.x, d.x), axis(p.y, d.y), p.z)
}

impl Periodic<'_> {
    /// Distances along `d` from `o` (inside the column) to the column's side and to the slab's
    /// top or bottom.
    fn exits(&self, o: Vec3, d: Vec3) -> (f32, f32) {
        let side = |o: f32, d: f32| {
            if d > 0.0 {
                (1.0 - o) / d
            } else if d < 0.0 {
                -o / d
            } else {
                f32::INFINITY
            }
        };
        let t_side = side(o.x, d.x).min(side(o.y, d.y)).max(0.0);
        let t_z = if d.z > 0.0 {
            (self.z_hi + Z_MARGIN - o.z) / d.z
        } else if d.z < 0.0 {
            (self.z_lo - Z_MARGIN - o.z) / d.z
        } else {
            f32::INFINITY
        };
        (t_side, t_z.max(0.0))
    }

    /// The height a ray starts from to see everything: just above the geometry.
    pub fn top(&self) -> f32 {
        self.z_hi + 0.5 * Z_MARGIN
    }

    /// Closest hit of the ray from `o` along unit `d` on the periodic surface; `rays` counts
    /// the BVH queries.
    pub fn intersect(&self, o: Vec3, d: Vec3, rays: &mut u64) -> Option<SurfaceInteraction> {
        let mut o = wrap(o);
        for _ in 0..MAX_CROSSINGS {
            let (t_side, t_z) = self.exits(o, d);
            let t = t_side.min(t_z);
            let ray = Ray {
                o,
                d,
                tmax: t * (1.0 + 1e-5) + 1e-6,
            };
            *rays += 1;
            if let Some(si) = self.accel.intersect_surface(self.scene, &ray) {
                return Some(si);
            }
            if t_z <= t_side {
                return None;
            }
            o = reenter(o + d * t_side, d);
        }
        None
    }

    /// Whether the ray from `o` along unit `d` hits the periodic surface at all (towards a
    /// directional light: until it leaves the slab).
    pub fn occluded(&self, o: Vec3, d: Vec3, rays: &mut u64) -> bool {
        let mut o = wrap(o);
        for _ in 0..MAX_CROSSINGS {
            let (t_side, t_z) = self.exits(o, d);
            let t = t_side.min(t_z);
            *rays += 1;
            if self.accel.occluded(o, d, t * (1.0 + 1e-5) + 1e-6) {
                return true;
            }
            if t_z <= t_side {
                return false;
            }
            o = reenter(o + d * t_side, d);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reentering_never_stalls_on_a_boundary() {
        let d = Vec3::new(-0.6, 0.8, 0.0);
        let p = reenter(Vec3::new(0.0, 0.3, 0.1), d);
        assert_eq!(p.x, 1.0);
        let p = reenter(Vec3::new(0.2, 1.0, 0.1), d);
        assert_eq!(p.y, 0.0);
    }

    #[test]
    fn wrap_lands_in_the_unit_column() {
        for x in [-2.5f32, -1.0, -1e-9, 0.0, 0.3, 0.99999994, 1.0, 7.25] {
            let w = wrap(Vec3::new(x, -x, 1.0));
            assert!(
                (0.0..1.0).contains(&w.x) && (0.0..1.0).contains(&w.y),
                "{x}: {w}"
            );
            assert_eq!(w.z, 1.0);
        }
    }
}
