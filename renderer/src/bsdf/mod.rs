//! Scattering at a surface, in the local shading frame (normal = +z, `wi` points away from
//! the surface towards where the light goes). One file per BSDF behind [`Bsdf`].

pub mod btf;
pub mod dielectric;
pub mod diffuse;
pub mod metal_rough;
pub mod microfacet;
pub mod mirror;
pub mod rough_conductor;
pub mod rough_plastic;

pub use btf::BtfBsdf;
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use metal_rough::MetalRough;
pub use mirror::Mirror;
pub use rough_conductor::RoughConductor;
pub use rough_plastic::{CoatingLut, RoughPlastic};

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

/// The kinds of lobe a BSDF has (pbrt-v4's `BxDFFlags`, Mitsuba's `BSDFFlags`): which side
/// it scatters to, and whether a lobe is diffuse, glossy or a delta (specular) one. The path
/// tracer consults them: next-event estimation and MIS need a lobe that is not a delta, and a
/// light below the surface can only be reached by a transmitting one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Lobes(u8);

impl Lobes {
    /// Scatters to the side `wi` is on.
    pub const REFLECTION: Lobes = Lobes(1);
    /// Scatters through the surface.
    pub const TRANSMISSION: Lobes = Lobes(2);
    /// A lobe spreading over the whole hemisphere (Lambertian-like).
    pub const DIFFUSE: Lobes = Lobes(4);
    /// A lobe of finite width (rough microfacets, measured data).
    pub const GLOSSY: Lobes = Lobes(8);
    /// A lobe of zero width: one direction (perfect mirrors, smooth glass).
    pub const DELTA: Lobes = Lobes(16);

    /// Both sets of flags.
    pub const fn union(self, o: Lobes) -> Lobes {
        Lobes(self.0 | o.0)
    }
    /// Whether every flag of `o` is set.
    pub const fn contains(self, o: Lobes) -> bool {
        self.0 & o.0 == o.0
    }
    /// Whether some lobe can be evaluated for a pair of directions (diffuse or glossy): next-event
    /// estimation and MIS apply.
    pub const fn has_smooth(self) -> bool {
        self.0 & (Self::DIFFUSE.0 | Self::GLOSSY.0) != 0
    }
}

impl std::ops::BitOr for Lobes {
    type Output = Lobes;
    fn bitor(self, o: Lobes) -> Lobes {
        self.union(o)
    }
}

/// A BSDF instantiated at a surface point.
pub trait Bsdf {
    /// The lobes this BSDF has.
    fn lobes(&self) -> Lobes;
    /// BSDF × |cos θo| for the pair, over the non-delta lobes (zero for purely specular BSDFs).
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3;
    /// Solid-angle density of [`Bsdf::sample`] producing `wo` through a non-delta lobe.
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32;
    /// Samples an outgoing direction from a 1D and a 2D uniform sample.
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample>;
    /// True when the BSDF has only specular (delta) lobes.
    fn is_delta(&self) -> bool {
        !self.lobes().has_smooth()
    }
}

/// One of the BSDFs, ready to evaluate (enum dispatch keeps the integrator's loop inlined);
/// it may borrow tables from its material (`'a`).
#[derive(Clone, Copy, Debug)]
pub enum SurfaceBsdf<'a> {
    /// Lambertian.
    Diffuse(Diffuse),
    /// Perfect mirror.
    Mirror(Mirror),
    /// Smooth dielectric.
    Dielectric(Dielectric),
    /// GGX rough conductor.
    RoughConductor(RoughConductor),
    /// GGX-coated diffuse base.
    RoughPlastic(RoughPlastic<'a>),
    /// glTF's per-texel metal/dielectric mixture.
    MetalRough(MetalRough<'a>),
    /// A bidirectional texture function.
    Btf(BtfBsdf<'a>),
}

impl SurfaceBsdf<'_> {
    fn inner(&self) -> &dyn Bsdf {
        match self {
            SurfaceBsdf::Diffuse(b) => b,
            SurfaceBsdf::Mirror(b) => b,
            SurfaceBsdf::Dielectric(b) => b,
            SurfaceBsdf::RoughConductor(b) => b,
            SurfaceBsdf::RoughPlastic(b) => b,
            SurfaceBsdf::MetalRough(b) => b,
            SurfaceBsdf::Btf(b) => b,
        }
    }
}

impl Bsdf for SurfaceBsdf<'_> {
    fn lobes(&self) -> Lobes {
        self.inner().lobes()
    }
    fn eval(&self, wi: Vec3, wo: Vec3) -> Vec3 {
        self.inner().eval(wi, wo)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        self.inner().pdf(wi, wo)
    }
    fn sample(&self, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        self.inner().sample(wi, u1, u2)
    }
}
#[cfg(test)]
mod edge_tests;
