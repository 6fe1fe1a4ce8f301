//! glTF materials as weft's: base colour, metallic-roughness, emission, and the textures they
//! read with their samplers' wrap modes and filters.
//!
//! Decisions: the base colour factor is multiplied into a copy of its texture. A sampler's
//! `minFilter` picks the texture filter: NEAREST → point, LINEAR → bilinear, and any mipmapped
//! one, or none, → the scene's default filter (trilinear unless `weft render --default-filter`
//! says otherwise; weft has no nearest-level mip filter). Without a `minFilter`, a NEAREST
//! `magFilter` → point.

use super::description::Description;
use super::{Material, Spectrum};
use crate::bsdf::CoatingLut;
use crate::color::srgb_to_linear;
use crate::error::{Error, Result};
use crate::texture::{FilterKind, Image, ImageTexture, Wrap, WrapMode};
use glam::{Vec3, Vec4};
use std::path::Path;
use std::sync::Arc;

fn wrap_mode(w: gltf::texture::WrappingMode) -> WrapMode {
    match w {
        gltf::texture::WrappingMode::ClampToEdge => WrapMode::Clamp,
        gltf::texture::WrappingMode::MirroredRepeat => WrapMode::Mirror,
        gltf::texture::WrappingMode::Repeat => WrapMode::Repeat,
    }
}

fn to_image(data: &gltf::image::Data, factor: Vec4, srgb: bool, path: &Path) -> Result<Image> {
    use gltf::image::Format::*;
    let (w, h) = (data.width as usize, data.height as usize);
    let px = &data.pixels;
    let ch = match data.format {
        R8 => 1,
        R8G8 => 2,
        R8G8B8 => 3,
        R8G8B8A8 => 4,
        other => {
            return Err(Error::file(
                path,
                format!("unsupported glTF image format {other:?}"),
            ))
        }
    };
    if px.len() != w * h * ch || w == 0 || h == 0 {
        return Err(Error::file(
            path,
            "glTF image has the wrong number of bytes",
        ));
    }
    let texels = px
        .chunks_exact(ch)
        .map(|c| {
            let g = |i: usize| {
                let v = c[i.min(ch - 1)] as f32 / 255.0;
                if srgb {
                    srgb_to_linear(v)
                } else {
                    v
                }
            };
            let rgb = if ch <= 2 {
                Vec3::splat(g(0))
            } else {
                Vec3::new(g(0), g(1), g(2))
            };
            let a = if ch == 4 {
                c[3] as f32 / 255.0
            } else if ch == 2 {
                c[1] as f32 / 255.0
            } else {
                1.0
            };
            Vec4::new(rgb.x, rgb.y, rgb.z, a) * factor
        })
        .collect();
    Ok(Image {
        width: w,
        height: h,
        channels: ch,
        texels,
    })
}

/// Whether `sampler` leaves the filter to the scene's default (mipmapped or no `minFilter`).
fn uses_default(sampler: &gltf::texture::Sampler) -> bool {
    use gltf::texture::{MagFilter, MinFilter};
    match sampler.min_filter() {
        Some(MinFilter::Nearest) | Some(MinFilter::Linear) => false,
        Some(_) => true,
        None => sampler.mag_filter() != Some(MagFilter::Nearest),
    }
}

/// The texture filter `sampler` asks for (the module's table).
fn sampler_filter(sampler: &gltf::texture::Sampler, d: &Description) -> FilterKind {
    use gltf::texture::{MagFilter, MinFilter};
    if uses_default(sampler) {
        return d.default_filter;
    }
    match (sampler.min_filter(), sampler.mag_filter()) {
        (Some(MinFilter::Nearest), _) | (None, Some(MagFilter::Nearest)) => FilterKind::Point,
        _ => FilterKind::Bilinear,
    }
}

/// Adds glTF texture `tex` (its image × `factor`, sRGB-decoded when `srgb`, with its
/// sampler's wrap modes and filter) to `d`; returns its index.
fn push_texture(
    tex: &gltf::Texture,
    images: &[gltf::image::Data],
    factor: Vec4,
    srgb: bool,
    d: &mut Description,
    path: &Path,
) -> Result<usize> {
    let data = images
        .get(tex.source().index())
        .ok_or_else(|| Error::file(path, "glTF texture refers to a missing image"))?;
    let sampler = tex.sampler();
    if uses_default(&sampler) {
        d.defaulted_filters.push(d.textures.len());
    }
    d.textures.push(ImageTexture {
        image: Arc::new(to_image(data, factor, srgb, path)?),
        wrap: Wrap {
            u: wrap_mode(sampler.wrap_s()),
            v: wrap_mode(sampler.wrap_t()),
        },
        filter: sampler_filter(&sampler, d),
        max_anisotropy: 16.0,
        lod_bias: 0.0,
        ewa_alpha: crate::texture::ewa::DEFAULT_ALPHA,
        mip: None,
        rip: None,
    });
    Ok(d.textures.len() - 1)
}

/// A converted glTF material: (material index, KHR_texture_transform as
/// [offset x, offset y, rotation, scale x, scale y, unused], emission, emission texture,
/// normal map and its scale).
pub(super) type GltfMaterial = (
    usize,
    Option<[f32; 6]>,
    Option<Vec3>,
    Option<usize>,
    Option<(usize, f32)>,
);

/// The weft material for a glTF material: (index, KHR_texture_transform, emission).
pub(super) fn gltf_material(
    mat: &gltf::Material,
    images: &[gltf::image::Data],
    d: &mut Description,
    path: &Path,
) -> Result<GltfMaterial> {
    let pbr = mat.pbr_metallic_roughness();
    let factor = Vec4::from(pbr.base_color_factor());
    let mut uv_xf = None;
    let albedo = match pbr.base_color_texture() {
        Some(info) => {
            let index = push_texture(&info.texture(), images, factor, true, d, path)?;
            if let Some(t) = info.texture_transform() {
                let (o, s) = (t.offset(), t.scale());
                uv_xf = Some([o[0], o[1], t.rotation(), s[0], s[1], 0.0]);
            }
            Spectrum::Texture(index)
        }
        None => Spectrum::Constant(factor.truncate()),
    };
    let emissive = Vec3::from(mat.emissive_factor()) * mat.emissive_strength().unwrap_or(1.0);
    // glTF's emission is factor × texture (sRGB): the texture is read through the base
    // colour's uvs (the texture-coordinate set and transform of `baseColorTexture`).
    let emissive_texture = match mat.emissive_texture() {
        Some(info) if emissive.max_element() > 0.0 => Some(push_texture(
            &info.texture(),
            images,
            Vec4::ONE,
            true,
            d,
            path,
        )?),
        _ => None,
    };
    // The normal map: linear, through the base colour's uvs like the emission.
    let normal_map = match mat.normal_texture() {
        Some(n) => {
            let tex = n.texture();
            Some((
                push_texture(&tex, images, Vec4::ONE, false, d, path)?,
                n.scale(),
            ))
        }
        None => None,
    };
    let material = metallic_roughness(&pbr, albedo, images, d, path)?;
    d.materials.push(material);
    Ok((
        d.materials.len() - 1,
        uv_xf,
        (emissive.max_element() > 0.0).then_some(emissive),
        emissive_texture,
        normal_map,
    ))
}

/// Roughness values at which a per-texel material's coating tables are precomputed.
const ROUGHNESS_STEPS: usize = 17;

/// The glTF metallic-roughness model as a weft material: α = roughness² (the glTF BRDF's
/// convention). With constant factors, a dielectric (metallic 0) is a `roughplastic` whose base
/// is the base colour under a coating of index 1.5 (glTF's F0 = 0.04), a metal (metallic 1) a
/// `roughconductor` with F = 1 tinted by the base colour (glTF's F0 = base colour). With a
/// `metallicRoughnessTexture` (metal in blue, roughness in green, linear) or a metallic factor
/// in between, a `MetalRough` mixture read per texel.
fn metallic_roughness(
    pbr: &gltf::material::PbrMetallicRoughness,
    base: Spectrum,
    images: &[gltf::image::Data],
    d: &mut Description,
    path: &Path,
) -> Result<Material> {
    let (metallic, roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
    // glTF's base colour is a constant or an image, never a solid.
    let specular_weight =
        crate::bsdf::rough_plastic::specular_weight(1.0, base.mean(&d.textures).unwrap_or(0.5));
    let texture = match pbr.metallic_roughness_texture() {
        Some(info) => Some(push_texture(
            &info.texture(),
            images,
            Vec4::ONE,
            false,
            d,
            path,
        )?),
        None => None,
    };
    if texture.is_some() || (metallic > 0.0 && metallic < 1.0) {
        // The same tables for every such material: computed once per process.
        static LUTS: std::sync::OnceLock<Arc<Vec<CoatingLut>>> = std::sync::OnceLock::new();
        let luts = LUTS
            .get_or_init(|| {
                Arc::new(
                    (0..ROUGHNESS_STEPS)
                        .map(|k| {
                            let r = k as f32 / (ROUGHNESS_STEPS - 1) as f32;
                            CoatingLut::new((r * r).max(1e-3), 1.5)
                        })
                        .collect(),
                )
            })
            .clone();
        return Ok(Material::MetalRough {
            base,
            metallic,
            roughness,
            texture,
            specular_weight,
            luts,
        });
    }
    let alpha = (roughness * roughness).clamp(1e-3, 1.0);
    Ok(if metallic >= 1.0 {
        Material::RoughConductor {
            alpha,
            eta: Vec3::ZERO,
            k: Vec3::ONE,
            specular_reflectance: base,
        }
    } else {
        Material::RoughPlastic {
            diffuse_reflectance: base,
            alpha,
            int_ior: 1.5,
            ext_ior: 1.0,
            specular_reflectance: Vec3::ONE,
            nonlinear: false,
            specular_weight,
            lut: CoatingLut::shared(alpha, 1.5),
        }
    })
}
