//! The `[materials.NAME]` tables of a TOML scene. Each type reads its own keys with their
//! defaults where it builds its material (the defaults are Mitsuba 3's, so that exported
//! scenes mean the same); whatever no part read is an error at its line and column.
//!
//! | type | keys (default) |
//! |---|---|
//! | `diffuse` | `albedo` (0.5): a number, `[r, g, b]` or a texture's name |
//! | `mirror` | `reflectance` ([1, 1, 1]) |
//! | `dielectric` | `ior` (1.5) |
//! | `roughconductor` | `alpha` (0.1), `eta` ([0, 0, 0]), `k` ([1, 1, 1]), `specular_reflectance` ([1, 1, 1]) |

use super::params::{RawTable, Table};
use super::toml::Ctx;
use super::{Material, Spectrum};
use crate::error::Result;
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
) -> Result<(Vec<Material>, BTreeMap<String, usize>)> {
    let mut out = Vec::new();
    let mut index = BTreeMap::new();
    for (name, raw) in tables {
        let mut t = Table::new(ctx, format!("[materials.{name}]"), raw);
        let kind: String = t.require("type")?;
        let m = match kind.as_str() {
            "diffuse" => {
                let albedo = match t.get::<SpectrumT>("albedo")? {
                    Some(SpectrumT::Name(n)) => *textures.get(&n).ok_or_else(|| {
                        t.err_at(
                            "albedo",
                            format!("albedo names texture `{n}`, which is not defined"),
                        )
                    })?,
                    Some(SpectrumT::Rgb(c)) => Spectrum::Constant(finite(&t, "albedo", c.into())?),
                    Some(SpectrumT::Gray(g)) => Spectrum::Constant(finite(&t, "albedo", Vec3::splat(g))?),
                    None => Spectrum::Constant(Vec3::splat(0.5)),
                };
                Material::Diffuse { albedo }
            }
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
                specular_reflectance: rgb(&mut t, "specular_reflectance", Vec3::ONE)?,
            },
            other => {
                return Err(t.err_at(
                    "type",
                    format!("unknown material type `{other}`, expected diffuse, mirror, dielectric or roughconductor"),
                ))
            }
        };
        t.finish(&kind)?;
        index.insert(name.clone(), out.len());
        out.push(m);
    }
    Ok((out, index))
}

fn finite(t: &Table, key: &str, v: Vec3) -> Result<Vec3> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(t.err_at(key, format!("{key} must be finite, got {v}")))
    }
}
