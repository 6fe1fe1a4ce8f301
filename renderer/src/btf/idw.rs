//! Inverse distance weighting in the 6D pair space, the baseline of public BTF plugins: the 4
//! stored (view, light) pairs nearest to the query, |Δview|² + |Δlight|² apart, weighted 1/d⁴.
//!
//! The 4 nearest pairs are always among the 4 nearest views × the 4 nearest lights (a pair
//! whose view is not in the 4 nearest has 4 closer pairs with the same light), so 16
//! candidates are exact.

use super::angular::{nearest_k, AngularInterpolation, PairWeights};
use super::dome::Dome;
use glam::Vec3;

/// Pairs weighed per lookup.
const NEIGHBOURS: usize = 4;

/// IDW over the views × lights pairs.
#[derive(Clone, Debug)]
pub struct InverseDistance {
    views: Vec<Vec3>,
    lights: Vec<Vec3>,
}

impl InverseDistance {
    /// The method over these domes.
    pub fn new(views: &Dome, lights: &Dome) -> Self {
        InverseDistance {
            views: views.vectors(),
            lights: lights.vectors(),
        }
    }
}

impl AngularInterpolation for InverseDistance {
    fn weights(&self, view: Vec3, light: Vec3) -> PairWeights {
        let mut out = PairWeights::default();
        if view.z <= 0.0 || light.z <= 0.0 {
            return out;
        }
        let nv = nearest_k::<NEIGHBOURS>(&self.views, view);
        let nl = nearest_k::<NEIGHBOURS>(&self.lights, light);
        let mut cand: Vec<(u32, u32, f32)> = Vec::with_capacity(16);
        for &(v, dv) in &nv {
            for &(l, dl) in &nl {
                cand.push((v, l, dv * dv + dl * dl));
            }
        }
        cand.sort_by(|a, b| a.2.total_cmp(&b.2));
        if cand[0].2 < 1e-12 {
            out.push(cand[0].0, cand[0].1, 1.0);
            return out;
        }
        let w: Vec<f32> = cand[..NEIGHBOURS]
            .iter()
            .map(|c| 1.0 / (c.2 * c.2))
            .collect();
        let s: f32 = w.iter().sum();
        for (c, w) in cand[..NEIGHBOURS].iter().zip(w) {
            out.push(c.0, c.1, w / s);
        }
        out
    }
}
