//! The `[materials.NAME]` tables of a TOML scene. Each type reads its own keys with their
//! defaults where it builds its material (the defaults are Mitsuba 3's, so that exported
//! scenes mean the same); whatever no part read is an error at its line and column.
//!
//! | type | keys (default) |
//! |---|---|
//! | `diffuse` | `albedo` (0.5): a number, `[r, g, b]` or a texture's name |
//! | `mirror` | `reflectance` ([1, 1, 1]) |
//! | `dielectric` | `ior` (1.5) |
//! | `roughconductor` | `alpha` (0.1), `eta` ([0, 0, 0]), `k` ([1, 1, 1]), `specular_reflectance` ([1, 1, 1], or a texture) |
//! | `btf` | `path`, `uv_scale` (1), `rotation` (0°), `interpolation` (barycentric), `filter`, `max_anisotropy`, `lod_bias`, `ewa_alpha` (see `toml_btf.rs`) |
//! | `roughplastic` | `diffuse_reflectance` (0.5, or a texture), `alpha` (0.1), `int_ior` (1.49), `ext_ior` (1.000277), `specular_reflectance` ([1, 1, 1]), `nonlinear` (false) |

use super::params::{RawTable, Table};
use super::toml::Ctx;
use super::{Material, Spectrum};
use crate::bsdf::CoatingLut;
use crate::error::Result;
use crate::texture::ImageTexture;
use glam::Vec3;
use std::collections::BTreeMap;
use toml::Spanned;

/// A colour key: a number (grey), `[r, g, b]`, or (where textures are allowed) a name.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum SpectrumT {
    Name(String),
    Rgb([f32; 3]),
    Gray(f32),
}

/// `key` as a finite RGB colour (a number or `[r, g, b]`), `default` when absent.
fn rgb(t: &mut Table, key: &str, default: Vec3) -> Result<Vec3> {
    let v = match t.get::<SpectrumT>(key)? {
        None => return Ok(default),
        Some(SpectrumT::Rgb(c)) => Vec3::from(c),
        Some(SpectrumT::Gray(g)) => Vec3::splat(g),
        Some(SpectrumT::Name(n)) => {
            return Err(t.err_at(
                key,
                format!("`{key}` must be a number or [r, g, b], not `{n}`"),
            ))
        }
    };
    if !v.is_finite() {
        return Err(t.err_at(key, format!("{key} must be finite, got {v}")));
    }
    Ok(v)
}

/// A positive finite number, `default` when absent.
fn positive(t: &mut Table, key: &str, default: f32) -> Result<f32> {
    let v: f32 = t.or(key, default)?;
    if !(v > 0.0 && v.is_finite()) {
        return Err(t.err_at(key, format!("{key} must be positive")));
    }
    Ok(v)
}

/// Converts every material table; returns the materials and each name's index among them.
pub(super) fn materials(
    ctx: &Ctx,
    tables: &BTreeMap<String, Spanned<RawTable>>,
    textures: &BTreeMap<String, Spectrum>,
    images: &[ImageTexture],
) -> Result<(Vec<Material>, BTreeMap<String, usize>)> {
    let mut out = Vec::new();
    let mut index = BTreeMap::new();
    for (name, raw) in tables {
        let mut t = Table::new(ctx, format!("[materials.{name}]"), raw);
        let kind: String = t.require("type")?;
        let m = match kind.as_str() {
            "diffuse" => Material::Diffuse {
                albedo: albedo(&mut t, "albedo", textures)?,
            },
            "mirror" => Material::Mirror {
                reflectance: rgb(&mut t, "reflectance", Vec3::ONE)?,
            },
            "dielectric" => Material::Dielectric {
                ior: positive(&mut t, "ior", 1.5)?,
            },
            "roughconductor" => Material::RoughConductor {
                alpha: positive(&mut t, "alpha", 0.1)?,
                eta: rgb(&mut t, "eta", Vec3::ZERO)?,
                k: rgb(&mut t, "k", Vec3::ONE)?,
                specular_reflectance: match albedo(&mut t, "specular_reflectance", textures)? {
                    Spectrum::Solid(_) => {
                        return Err(t.err_at(
                            "specular_reflectance",
                            "a rough conductor's specular_reflectance is a colour or an image texture, not a solid",
                        ))
                    }
                    s if t.has("specular_reflectance") => s,
                    _ => Spectrum::Constant(Vec3::ONE),
                },
            },
            "roughplastic" => {
                let diffuse = albedo(&mut t, "diffuse_reflectance", textures)?;
                let d_mean = diffuse.mean(images).ok_or_else(|| {
                    t.err_at(
                        "diffuse_reflectance",
                        "a rough plastic's diffuse_reflectance is a colour or an image texture, not a solid",
                    )
                })?;
                let alpha = positive(&mut t, "alpha", 0.1)?;
                let int_ior = positive(&mut t, "int_ior", 1.49)?;
                let ext_ior = positive(&mut t, "ext_ior", 1.000277)?;
                let spec = rgb(&mut t, "specular_reflectance", Vec3::ONE)?;
                Material::RoughPlastic {
                    diffuse_reflectance: diffuse,
                    alpha,
                    int_ior,
                    ext_ior,
                    specular_reflectance: spec,
                    nonlinear: t.or("nonlinear", false)?,
                    specular_weight: crate::bsdf::rough_plastic::specular_weight(
                        spec.element_sum() / 3.0,
                        d_mean,
                    ),
                    lut: CoatingLut::shared(alpha, int_ior / ext_ior),
                }
            }
            "btf" => super::toml_btf::btf_material(&mut t)?,
            other => {
                return Err(t.err_at(
                    "type",
                    format!("unknown material type `{other}`, expected diffuse, mirror, dielectric, roughconductor, roughplastic or btf"),
                ))
            }
        };
        t.finish(&kind)?;
        index.insert(name.clone(), out.len());
        out.push(m);
    }
    Ok((out, index))
}

/// A reflectance that may be a texture: a number, `[r, g, b]` or a texture's name; 0.5 grey
/// when absent (callers with another default test [`Table::has`]).
fn albedo(t: &mut Table, key: &str, textures: &BTreeMap<String, Spectrum>) -> Result<Spectrum> {
    Ok(match t.get::<SpectrumT>(key)? {
        Some(SpectrumT::Name(n)) => *textures.get(&n).ok_or_else(|| {
            t.err_at(
                key,
                format!("{key} names texture `{n}`, which is not defined"),
            )
        })?,
        Some(SpectrumT::Rgb(c)) => Spectrum::Constant(finite(t, key, c.into())?),
        Some(SpectrumT::Gray(g)) => Spectrum::Constant(finite(t, key, Vec3::splat(g))?),
        None => Spectrum::Constant(Vec3::splat(0.5)),
    })
}

fn finite(t: &Table, key: &str, v: Vec3) -> Result<Vec3> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(t.err_at(key, format!("{key} must be finite, got {v}")))
    }
}
