//! Materials as the scene describes them; the integrator turns one into a BSDF at a hit.

use glam::Vec3;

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

/// One of the scene's materials.
#[derive(Clone, Copy, Debug, PartialEq)]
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
        /// Factor on the reflectance.
        specular_reflectance: Vec3,
    },
}

impl Default for Material {
    fn default() -> Self {
        Material::Diffuse {
            albedo: Spectrum::Constant(Vec3::splat(0.5)),
        }
    }
}
