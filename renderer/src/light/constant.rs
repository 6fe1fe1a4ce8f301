//! Constant environment: the same radiance from every direction, sampled uniformly.

use super::{Emitter, EmitterHit, EmitterSample};
use crate::sampling::{square_to_uniform_sphere, UNIFORM_SPHERE_PDF};
use glam::{Vec2, Vec3};

/// Uniform radiance from the whole sphere of directions.
#[derive(Clone, Debug)]
pub struct ConstantLight {
    /// Radiance, W/(m²·sr).
    pub radiance: Vec3,
}

impl Emitter for ConstantLight {
    fn sample(&self, _p: Vec3, u: Vec2) -> Option<EmitterSample> {
        Some(EmitterSample {
            wi: square_to_uniform_sphere(u),
            dist: f32::INFINITY,
            weight: self.radiance / UNIFORM_SPHERE_PDF,
            pdf: UNIFORM_SPHERE_PDF,
            delta: false,
        })
    }
    fn eval(&self, _hit: &EmitterHit) -> Vec3 {
        self.radiance
    }
    fn pdf(&self, _hit: &EmitterHit) -> f32 {
        UNIFORM_SPHERE_PDF
    }
}
