//! The texture footprints of a scene's camera rays at pixel centres: what a texture system
//! is asked to filter when a renderer looks each pixel up once (the `center` sampler, one-pixel
//! differentials). `weft footprints` writes them so that other texture systems (OpenImageIO's
//! TextureSystem in `renderer/benches/compare_oiio.py`) filter exactly weft's lookups.

use crate::accel::Accel;
use crate::geometry::Ray;
use crate::scene::{Material, Scene, Spectrum};
use crate::texture::UvFootprint;
use glam::Vec2;

/// One pixel's first-hit image-texture lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CentreLookup {
    /// Pixel column.
    pub x: u32,
    /// Pixel row (top first).
    pub y: u32,
    /// Index of the texture in the scene's textures.
    pub texture: usize,
    /// The footprint the albedo lookup uses.
    pub footprint: UvFootprint,
    /// Whether the rays through the pixel's four corners hit the same shape as its centre:
    /// a pixel an edge crosses has a coverage error no texture filter can remove.
    pub covered: bool,
}

/// The image-texture index a material's albedo (or reflectance) reads, if any.
fn albedo_texture(m: &Material) -> Option<usize> {
    let s = match m {
        Material::Diffuse { albedo } => *albedo,
        Material::RoughPlastic {
            diffuse_reflectance,
            ..
        } => *diffuse_reflectance,
        Material::MetalRough { base, .. } => *base,
        Material::RoughConductor {
            specular_reflectance,
            ..
        } => *specular_reflectance,
        Material::Mirror { .. } | Material::Dielectric { .. } | Material::Btf { .. } => {
            return None
        }
    };
    match s {
        Spectrum::Texture(i) => Some(i),
        _ => None,
    }
}

/// Every pixel whose camera ray through its centre first hits a surface with an image-texture
/// albedo, with that lookup's footprint (one-pixel differentials), in row order.
pub fn centre_footprints(scene: &Scene, accel: &Accel) -> Vec<CentreLookup> {
    let mut out = Vec::new();
    for y in 0..scene.film.height {
        for x in 0..scene.film.width {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let (ray, diff): (Ray, _) = scene.camera.generate_ray(p);
            let Some(si) = accel.intersect_surface(scene, &ray) else {
                continue;
            };
            let Some(texture) = albedo_texture(&scene.materials[si.material]) else {
                continue;
            };
            let covered = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .into_iter()
                .all(|(dx, dy)| {
                    let (r, _) = scene
                        .camera
                        .generate_ray(Vec2::new(x as f32 + dx, y as f32 + dy));
                    accel
                        .intersect_surface(scene, &r)
                        .is_some_and(|h| h.shape == si.shape)
                });
            out.push(CentreLookup {
                x,
                y,
                texture,
                footprint: si.footprint(Some(&diff)),
                covered,
            });
        }
    }
    out
}
