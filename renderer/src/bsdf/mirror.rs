//! Perfect specular reflection.

use super::{Bsdf, BsdfSample, Lobes};
use glam::{Vec2, Vec3};

/// Mirror with RGB `reflectance`.
#[derive(Clone, Copy, Debug)]
pub struct Mirror {
    /// Fraction of light reflected.
    pub reflectance: Vec3,
}

impl Bsdf for Mirror {
    fn eval(&self, _wi: Vec3, _wo: Vec3) -> Vec3 {
        Vec3::ZERO
    }
    fn pdf(&self, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }
    fn sample(&self, wi: Vec3, _u1: f32, _u2: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wo: Vec3::new(-wi.x, -wi.y, wi.z),
            weight: self.reflectance,
            pdf: 1.0,
            delta: true,
            eta: 1.0,
        })
    }
    fn lobes(&self) -> Lobes {
        Lobes::REFLECTION.union(Lobes::DELTA)
    }
}
