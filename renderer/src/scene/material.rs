//! Materials as the scene describes them; the integrator turns one into a BSDF at a hit.

use crate::bsdf::CoatingLut;
use glam::Vec3;
use std::sync::Arc;

/// A reflectance that is either constant or read from a texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spectrum {
    /// Constant linear RGB.
    Constant(Vec3),
    /// Index into the scene's textures.
    Texture(usize),
    /// Index into the scene's solid (3D procedural) textures, evaluated at the hit point.
    Solid(usize),
}

impl Spectrum {
    /// The mean over channels (and over a texture's texels) of this reflectance; `None` for a
    /// solid texture, whose mean is not known at load.
    pub fn mean(&self, textures: &[crate::texture::ImageTexture]) -> Option<f32> {
        match self {
            Spectrum::Constant(c) => Some(c.element_sum() / 3.0),
            Spectrum::Texture(i) => Some(textures[*i].mean_rgb().element_sum() / 3.0),
            Spectrum::Solid(_) => None,
        }
    }
}

/// One of the scene's materials.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian reflector (two-sided).
    Diffuse {
        /// Reflectance.
        albedo: Spectrum,
    },
    /// Perfect specular mirror.
    Mirror {
        /// Reflectance, default 1.
        reflectance: Vec3,
    },
    /// Smooth dielectric interface between vacuum (outside) and `ior` (inside).
    Dielectric {
        /// Index of refraction of the inside, default 1.5.
        ior: f32,
    },
    /// GGX rough conductor (Mitsuba's `roughconductor`, `distribution = "ggx"`).
    RoughConductor {
        /// GGX roughness.
        alpha: f32,
        /// Real part of the complex index of refraction, per channel.
        eta: Vec3,
        /// Imaginary part, per channel.
        k: Vec3,
        /// Factor on the reflectance (a constant or an image texture).
        specular_reflectance: Spectrum,
    },
    /// A diffuse base under a GGX dielectric coating (Mitsuba's `roughplastic`, ggx).
    RoughPlastic {
        /// The base's albedo (a constant or an image texture).
        diffuse_reflectance: Spectrum,
        /// GGX roughness of the coating.
        alpha: f32,
        /// Index of refraction inside the coating.
        int_ior: f32,
        /// Index of refraction outside.
        ext_ior: f32,
        /// Factor on the coating's reflection.
        specular_reflectance: Vec3,
        /// Internal reflection tinted by the base albedo.
        nonlinear: bool,
        /// Probability weight of the coating's lobe, s̄ / (s̄ + ρ̄) of the mean reflectances.
        specular_weight: f32,
        /// The coating's transmittance and internal reflectance tables.
        lut: Arc<CoatingLut>,
    },
    /// glTF's metallic-roughness model read per texel: a mixture of a rough conductor and a
    /// rough plastic (index 1.5) weighted by the texel's metallic value, at α = roughness².
    MetalRough {
        /// Base colour (a constant or an image texture).
        base: Spectrum,
        /// Metallic factor (× the texture's blue channel).
        metallic: f32,
        /// Roughness factor (× the texture's green channel).
        roughness: f32,
        /// The metallic-roughness texture (linear values), if any.
        texture: Option<usize>,
        /// Probability weight of the plastic's coating lobe, s̄ / (s̄ + ρ̄).
        specular_weight: f32,
        /// Coating tables at roughness k / (n − 1), k = 0…n − 1.
        luts: Arc<Vec<CoatingLut>>,
    },
    /// A bidirectional texture function read from a BTF file, tiled over the surface's uvs.
    Btf {
        /// The factored BTF with its filterable maps.
        texture: BtfRef,
        /// Tiles per unit of surface uv, per axis.
        uv_scale: glam::Vec2,
        /// Rotation of the tile in the surface, radians (counter-clockwise from +u).
        rotation: f32,
        /// Texture filter for the geometry maps.
        filter: crate::texture::FilterKind,
    },
}

impl Material {
    /// Whether a hit on this material reads a texture through its footprint (an image or
    /// solid texture, a metal-rough map, a BTF): only then does a path need the hit's
    /// footprint and its texture-lookup dimensions.
    pub fn reads_footprint(&self) -> bool {
        let textured = |s: &Spectrum| !matches!(s, Spectrum::Constant(_));
        match self {
            Material::Diffuse { albedo } => textured(albedo),
            Material::Mirror { .. } | Material::Dielectric { .. } => false,
            Material::RoughConductor {
                specular_reflectance,
                ..
            } => textured(specular_reflectance),
            Material::RoughPlastic {
                diffuse_reflectance,
                ..
            } => textured(diffuse_reflectance),
            Material::MetalRough { base, texture, .. } => textured(base) || texture.is_some(),
            Material::Btf { .. } => true,
        }
    }
}

/// A shared BTF texture, compared by identity (two loads of one file are two materials).
#[derive(Clone)]
pub struct BtfRef(pub Arc<crate::btf::BtfTexture>);

impl PartialEq for BtfRef {
    fn eq(&self, o: &Self) -> bool {
        Arc::ptr_eq(&self.0, &o.0)
    }
}

impl std::fmt::Debug for BtfRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::Diffuse {
            albedo: Spectrum::Constant(Vec3::splat(0.5)),
        }
    }
}
