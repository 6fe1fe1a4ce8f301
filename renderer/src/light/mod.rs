//! Emitters: point, directional, area (emissive shapes), constant environment and
//! importance-sampled equirectangular environment maps, all behind [`Emitter`].

pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod point;

pub use area::AreaLight;
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::EnvMapLight;
pub use point::PointLight;

use glam::{Vec2, Vec3};

/// A sampled direction towards an emitter, as seen from a reference point.
#[derive(Clone, Copy, Debug)]
pub struct EmitterSample {
    /// Unit direction from the reference point to the emitter.
    pub wi: Vec3,
    /// Distance to the sampled point (infinite for lights at infinity).
    pub dist: f32,
    /// Incident radiance divided by the sampling density (solid angle), before visibility.
    pub weight: Vec3,
    /// Density in solid angle (meaningless when `delta`).
    pub pdf: f32,
    /// True for point and directional lights, which BSDF sampling can never hit.
    pub delta: bool,
}

/// An emitter that next-event estimation can sample.
pub trait Emitter: Send + Sync {
    /// Samples a direction towards the emitter from `p`; `None` when it contributes nothing.
    fn sample(&self, p: Vec3, u: Vec2) -> Option<EmitterSample>;
}

/// Any of the scene's lights.
#[derive(Debug)]
pub enum Light {
    /// Point light.
    Point(PointLight),
    /// Directional light.
    Directional(DirectionalLight),
    /// Emissive shape.
    Area(AreaLight),
    /// Constant environment.
    Constant(ConstantLight),
    /// Environment map.
    EnvMap(EnvMapLight),
}

impl Light {
    /// The light as a sampleable emitter.
    pub fn emitter(&self) -> &dyn Emitter {
        match self {
            Light::Point(l) => l,
            Light::Directional(l) => l,
            Light::Area(l) => l,
            Light::Constant(l) => l,
            Light::EnvMap(l) => l,
        }
    }

    /// Radiance arriving along a ray that escapes the scene in direction `d` (environments only).
    pub fn environment_radiance(&self, d: Vec3) -> Option<Vec3> {
        match self {
            Light::Constant(l) => Some(l.radiance),
            Light::EnvMap(l) => Some(l.eval(d)),
            _ => None,
        }
    }

    /// Solid-angle density with which [`Emitter::sample`] picks escaping direction `d`.
    pub fn environment_pdf(&self, d: Vec3) -> f32 {
        match self {
            Light::Constant(_) => crate::sampling::UNIFORM_SPHERE_PDF,
            Light::EnvMap(l) => l.pdf(d),
            _ => 0.0,
        }
    }
}
