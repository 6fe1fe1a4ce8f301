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

/// Where a ray from a reference point reached an emitter: the emitter's surface, or (for
/// lights at infinity) the direction it escaped in.
#[derive(Clone, Copy, Debug)]
pub struct EmitterHit {
    /// Unit direction from the reference point towards the emitter.
    pub d: Vec3,
    /// Distance travelled (infinite for an escaping ray).
    pub dist: f32,
    /// Geometric normal of the emitter's surface there (zero at infinity).
    pub n: Vec3,
    /// Surface uv there, for emission textures (zero at infinity).
    pub uv: glam::Vec2,
}

/// An emitter: sampled by next-event estimation, evaluated and weighed (its density) when a
/// BSDF-sampled ray finds it, so the two strategies combine by MIS without knowing its type.
pub trait Emitter: Send + Sync {
    /// Samples a direction towards the emitter from `p`; `None` when it contributes nothing.
    fn sample(&self, p: Vec3, u: Vec2) -> Option<EmitterSample>;
    /// Radiance arriving at the reference point along `hit` (zero for delta lights, which no
    /// ray can hit, and for the back of one-sided emitters).
    fn eval(&self, hit: &EmitterHit) -> Vec3;
    /// Solid-angle density with which [`Emitter::sample`], called at the reference point,
    /// produces `hit` (zero for delta lights).
    fn pdf(&self, hit: &EmitterHit) -> f32;
    /// True for point and directional lights: BSDF sampling can never reach them.
    fn is_delta(&self) -> bool {
        false
    }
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
}

/// Asserts that `light` sampled from `p` at every point of
/// [`crate::sampling::unit_square_edges`] refuses or gives a finite sample: a unit direction,
/// a positive density, a distance that is not NaN.
#[cfg(test)]
pub(crate) fn assert_finite_at_unit_edges(light: &dyn Emitter, p: Vec3) {
    for u in crate::sampling::unit_square_edges() {
        let Some(s) = light.sample(p, u) else {
            continue;
        };
        let ok = s.wi.is_finite()
            && (s.wi.length() - 1.0).abs() < 1e-4
            && s.weight.is_finite()
            && s.pdf.is_finite()
            && s.pdf > 0.0
            && !s.dist.is_nan();
        assert!(ok, "p {p} u {u}: {s:?}");
    }
}
