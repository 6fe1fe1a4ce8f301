//! Directional light at infinity; `irradiance` is per unit area perpendicular to the light.

use super::{Emitter, EmitterHit, EmitterSample};
use glam::{Vec2, Vec3};

/// Light arriving from direction `-direction`, with irradiance `irradiance` (W/m²).
#[derive(Clone, Debug)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3,
    /// Irradiance on a surface perpendicular to the light.
    pub irradiance: Vec3,
}

impl Emitter for DirectionalLight {
    fn sample(&self, _p: Vec3, _u: Vec2) -> Option<EmitterSample> {
        Some(EmitterSample {
            wi: -self.direction,
            dist: f32::INFINITY,
            weight: self.irradiance,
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
