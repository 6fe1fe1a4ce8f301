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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chi2::{test_sphere, SphereGrid, SIGNIFICANCE};

    #[test]
    fn samples_the_sphere_uniformly() {
        let l = ConstantLight {
            radiance: Vec3::ONE,
        };
        let hit = |d| EmitterHit {
            d,
            dist: f32::INFINITY,
            n: Vec3::ZERO,
            uv: glam::Vec2::ZERO,
        };
        let o = test_sphere(
            SphereGrid::default(),
            100_000,
            8,
            |_, u| l.sample(Vec3::ZERO, u).map(|s| s.wi),
            |d| l.pdf(&hit(d)) as f64,
        );
        assert!(o.p_value > SIGNIFICANCE, "p = {}", o.p_value);
        assert_eq!(l.eval(&hit(Vec3::X)), Vec3::ONE);
    }
}
