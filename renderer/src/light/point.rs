//! Isotropic point light; `intensity` is radiant intensity in W/sr.

use super::{Emitter, EmitterHit, EmitterSample};
use glam::{Vec2, Vec3};

/// A point light at `position` with intensity `intensity` (W/sr).
#[derive(Clone, Debug)]
pub struct PointLight {
    /// World position.
    pub position: Vec3,
    /// Radiant intensity, W/sr.
    pub intensity: Vec3,
}

impl Emitter for PointLight {
    fn sample(&self, p: Vec3, _u: Vec2) -> Option<EmitterSample> {
        let to = self.position - p;
        let d2 = to.length_squared();
        if d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        Some(EmitterSample {
            wi: to / dist,
            dist,
            weight: self.intensity / d2,
            pdf: 1.0,
            delta: true,
        })
    }
    fn eval(&self, _hit: &EmitterHit) -> Vec3 {
        Vec3::ZERO
    }
    fn pdf(&self, _hit: &EmitterHit) -> f32 {
        0.0
    }
    fn is_delta(&self) -> bool {
        true
    }
}
