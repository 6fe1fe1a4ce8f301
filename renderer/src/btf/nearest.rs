//! Nearest-direction lookup: the stored view nearest to the query's view and the stored light
//! nearest to its light (which is also the nearest pair in the 6D pair space).

use super::angular::{nearest_k, AngularInterpolation, PairWeights};
use super::dome::Dome;
use glam::Vec3;

/// Nearest stored view × nearest stored light.
#[derive(Clone, Debug)]
pub struct Nearest {
    views: Vec<Vec3>,
    lights: Vec<Vec3>,
}

impl Nearest {
    /// The method over these domes.
    pub fn new(views: &Dome, lights: &Dome) -> Self {
        Nearest {
            views: views.vectors(),
            lights: lights.vectors(),
        }
    }
}

impl AngularInterpolation for Nearest {
    fn weights(&self, view: Vec3, light: Vec3) -> PairWeights {
        let mut out = PairWeights::default();
        if view.z <= 0.0 || light.z <= 0.0 {
            return out;
        }
        let [(v, _)] = nearest_k::<1>(&self.views, view);
        let [(l, _)] = nearest_k::<1>(&self.lights, light);
        out.push(v, l, 1.0);
        out
    }
}
