//! Scattering at a surface, in the local shading frame (normal = +z, `wi` points away from
//! the surface towards where the light goes). One file per BSDF behind [`Bsdf`].

pub mod dielectric;
pub mod diffuse;
pub mod mirror;

pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use mirror::Mirror;

use glam::{Vec2, Vec3};

/// A sampled outgoing direction with its weight.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// Sampled direction (local frame), towards where the path continues.
    pub wo: Vec3,
    /// BSDF × |cos θo| / pdf, including radiance scaling at refraction.
    pub weight: Vec3,
    /// Density in solid angle (the discrete probability when `delta`).
    pub pdf: f32,
    /// True for specular events, which next-event estimation cannot produce.
    pub delta: bool,
    /// Relative index of refraction crossed (1 unless refracted), for Russian roulette.
    pub eta: f32,
}

/// A BSDF instantiated at a surface point.
pub trait Bsdf {
    /// BSDF × |cos θo| for the pair (zero for specular BSDFs).
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3;
    /// Solid-angle density of [`Bsdf::sample`] producing `wo` (zero for specular BSDFs).
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32;
    /// Samples an outgoing direction from a 1D and a 2D uniform sample.
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample>;
    /// True when the BSDF has only specular (delta) lobes.
    fn is_delta(&self) -> bool;
}

/// One of the BSDFs, ready to evaluate (enum dispatch keeps the integrator's loop inlined).
#[derive(Clone, Copy, Debug)]
pub enum SurfaceBsdf {
    /// Lambertian.
    Diffuse(Diffuse),
    /// Perfect mirror.
    Mirror(Mirror),
    /// Smooth dielectric.
    Dielectric(Dielectric),
}

impl SurfaceBsdf {
    fn inner(&self) -> &dyn Bsdf {
        match self {
            SurfaceBsdf::Diffuse(b) => b,
            SurfaceBsdf::Mirror(b) => b,
            SurfaceBsdf::Dielectric(b) => b,
        }
    }
}

impl Bsdf for SurfaceBsdf {
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        self.inner().eval(wi, wo)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        self.inner().pdf(wi, wo)
    }
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        self.inner().sample(wi, u1, u2)
    }
    fn is_delta(&self) -> bool {
        self.inner().is_delta()
    }
}
