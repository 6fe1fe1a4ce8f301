//! Importance sampling of light directions from a BTF's own angular distribution: for every
//! stored view, a piecewise-constant table over the hemisphere of light directions (16 rings in
//! θ × 32 sectors in φ) built from the tile-mean BTF, interpolated at each cell's centre. A query
//! uses the table of the stored view nearest to its view, so sampling and density agree.

use super::angular::{nearest_k, AngularInterpolation};
use crate::sampling::Distribution1D;
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, TAU};

/// Rings in θ over [0, π/2].
const RINGS: usize = 16;
/// Sectors in φ.
const SECTORS: usize = 32;

/// Per-view tables of light-direction density.
#[derive(Clone, Debug)]
pub struct LightTable {
    views: Vec<Vec3>,
    tables: Vec<Distribution1D>,
}

/// cosθ at ring boundary `i` (0 = the pole).
fn ring_cos(i: usize) -> f32 {
    (FRAC_PI_2 * i as f32 / RINGS as f32).cos()
}

impl LightTable {
    /// Tables for `views` from `mean(view, light)`, the tile-mean B's luminance at any pair
    /// (interpolated by `interp`); a floor of 5% of each table's mean keeps every direction
    /// reachable.
    pub fn new(
        views: Vec<Vec3>,
        mean: impl Fn(u32, u32, f32) -> f32,
        interp: &dyn AngularInterpolation,
    ) -> Self {
        let tables = views
            .iter()
            .map(|&v| {
                let mut cells = vec![0.0f32; RINGS * SECTORS];
                for r in 0..RINGS {
                    let theta = FRAC_PI_2 * (r as f32 + 0.5) / RINGS as f32;
                    let solid = (ring_cos(r) - ring_cos(r + 1)) * TAU / SECTORS as f32;
                    for s in 0..SECTORS {
                        let phi = TAU * (s as f32 + 0.5) / SECTORS as f32;
                        let l = Vec3::new(
                            theta.sin() * phi.cos(),
                            theta.sin() * phi.sin(),
                            theta.cos(),
                        );
                        let w = interp.weights(v, l);
                        let b: f32 = w.as_slice().iter().map(|&(a, b, wt)| mean(a, b, wt)).sum();
                        // Probability mass of a cell ∝ B × its solid angle.
                        cells[r * SECTORS + s] = b.max(0.0) * solid;
                    }
                }
                let avg = cells.iter().sum::<f32>() / cells.len() as f32;
                let floor = 0.05 * avg.max(1e-12);
                cells.iter_mut().for_each(|c| *c = c.max(floor));
                Distribution1D::new(&cells)
            })
            .collect();
        LightTable { views, tables }
    }

    fn table(&self, view: Vec3) -> &Distribution1D {
        let [(i, _)] = nearest_k::<1>(&self.views, view);
        &self.tables[i as usize]
    }

    /// A light direction for `view` from two uniforms.
    pub fn sample(&self, view: Vec3, u: Vec2) -> Vec3 {
        let (cell, pos, _) = self.table(view).sample(u.x);
        let (r, s) = (cell / SECTORS, cell % SECTORS);
        // The bin's continuous position picks cosθ within the ring (uniform in solid angle).
        let frac = (pos * (RINGS * SECTORS) as f32 - cell as f32).clamp(0.0, 1.0);
        let cos_t = ring_cos(r) + (ring_cos(r + 1) - ring_cos(r)) * frac;
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = TAU * (s as f32 + u.y) / SECTORS as f32;
        Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
    }

    /// Solid-angle density of [`LightTable::sample`] producing `light` for `view`.
    pub fn pdf(&self, view: Vec3, light: Vec3) -> f32 {
        if light.z <= 0.0 {
            return 0.0;
        }
        let theta = light.z.min(1.0).acos();
        let r = ((theta / FRAC_PI_2 * RINGS as f32) as usize).min(RINGS - 1);
        let phi = light.y.atan2(light.x).rem_euclid(TAU);
        let s = ((phi / TAU * SECTORS as f32) as usize).min(SECTORS - 1);
        let n = (RINGS * SECTORS) as f32;
        let p_cell = self.table(view).pdf_bin(r * SECTORS + s) / n;
        let solid = (ring_cos(r) - ring_cos(r + 1)) * TAU / SECTORS as f32;
        p_cell / solid
    }
}
