//! The `type = "btf"` material of a TOML scene: a BTF file tiled over the surface's uvs.
//!
//! | key | default | meaning |
//! |---|---|---|
//! | `path` | (required) | a weft BTF EXR or a Bonn DFMF `.btf`, relative to the scene; factored, ≤ 128 terms |
//! | `atlas` | none | an indirection EXR from `weft btf synth SAMPLE --mesh MESH`: `path` is then the sample, read through it over the mesh's atlas uvs (baked to an atlas-sized map stack with its own pyramids, directions turned by each texel's azimuth; [`crate::btf::atlas`]); `uv_scale` and `rotation` do not apply |
//! | `uv_scale` | 1 | tiles per unit of surface uv: a number or `[su, sv]` |
//! | `rotation` | 0 | degrees, counter-clockwise from +u: turns the tile and its angular frame |
//! | `interpolation` | `barycentric` | between stored directions: `barycentric`, `idw` or `nearest` |
//! | `filter` | `bilinear` | texture filter for the geometry maps (any image-texture filter) |
//! | `max_anisotropy`, `lod_bias`, `ewa_alpha` | as image textures | the filter's tuning |

use super::params::Table;
use super::Material;
use crate::btf::{BtfTexture, InterpolationKind};
use crate::error::Result;
use crate::texture::FilterKind;
use glam::Vec2;
use std::sync::Arc;

/// `uv_scale`: a number or a pair.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum ScaleT {
    Both(f32),
    PerAxis([f32; 2]),
}

/// Reads a `btf` material table.
pub(super) fn btf_material(t: &mut Table) -> Result<Material> {
    let path: String = t.require("path")?;
    let path = t.resolve(&path);
    let uv_scale = match t.get::<ScaleT>("uv_scale")? {
        None => Vec2::ONE,
        Some(ScaleT::Both(s)) => Vec2::splat(s),
        Some(ScaleT::PerAxis([a, b])) => Vec2::new(a, b),
    };
    if !(uv_scale.is_finite() && uv_scale.x != 0.0 && uv_scale.y != 0.0) {
        return Err(t.err_at("uv_scale", "uv_scale must be finite and non-zero"));
    }
    let rotation: f32 = t.or("rotation", 0.0)?;
    let atlas = match t.get::<String>("atlas")? {
        Some(a) => {
            for key in ["uv_scale", "rotation"] {
                if t.has(key) {
                    return Err(t.err_at(key, format!("`{key}` does not apply with `atlas` (the atlas's uvs place every texel)")));
                }
            }
            Some(t.resolve(&a))
        }
        None => None,
    };
    let interpolation = match t.get::<String>("interpolation")? {
        None => InterpolationKind::default(),
        Some(s) => s
            .parse()
            .map_err(|e: String| t.err_at("interpolation", e))?,
    };
    let filter: FilterKind = t.or("filter", FilterKind::default())?;
    let (max_anisotropy, lod_bias, ewa_alpha) = super::toml_texture::lookup_tuning(t)?;
    let btf = crate::btf::file::read_any(&path)?;
    let texture = match &atlas {
        None => BtfTexture::new(&btf, filter, max_anisotropy, interpolation)
            .map_err(|e| crate::error::Error::file(&path, e))?,
        Some(a) => {
            let ind = crate::btf::atlas::Indirection::read(a)?;
            let baked = crate::btf::atlas::AtlasBtf::bake(&btf, &ind)
                .map_err(|e| crate::error::Error::file(a, e))?;
            BtfTexture::atlas(&baked, filter, max_anisotropy, interpolation)
                .map_err(|e| crate::error::Error::file(&path, e))?
        }
    }
    .tuned(lod_bias, ewa_alpha);
    Ok(Material::Btf {
        texture: super::material::BtfRef(Arc::new(texture)),
        uv_scale,
        rotation: rotation.to_radians(),
        filter,
    })
}
