//! The `[[shapes]]` and `[[lights]]` arrays of a TOML scene, each entry read key by key by its
//! type (what no part read is an error at its line:column).
//!
//! | shape `type` | keys (default) |
//! |---|---|
//! | `quad` | `material`, `emission`, `transform`: the unit square [−1, 1]² at z = 0 facing +z |
//! | `sphere` | `center` ([0, 0, 0]), `radius` (1), `material`, `emission`, `transform` (uniform scale only) |
//! | `obj`, `gltf` | `path` (required), `material` (overrides the file's), `emission`, `transform` |
//!
//! | light `type` | keys (default) |
//! |---|---|
//! | `point` | `position` (required), `intensity` ([1, 1, 1], W/sr) |
//! | `directional` | `direction` (required, the way light travels), `irradiance` ([1, 1, 1], W/m²) |
//! | `constant` | `radiance` ([1, 1, 1]) |
//! | `envmap` | `path` (required, equirectangular), `scale` (1) |

use super::description::Description;
use super::params::{RawTable, Table};
use super::toml::Ctx;
use super::transform::{transform_mesh, TransformSpec};
use super::{Material, Sphere};
use crate::error::Result;
use crate::light::{ConstantLight, DirectionalLight, EnvMapLight, Light, PointLight};
use crate::shape::unit_quad;
use crate::texture::Image;
use glam::{Mat4, Vec3};
use std::collections::BTreeMap;
use toml::Spanned;

/// `key` as a finite 3-vector, if given.
fn vec3(t: &mut Table, key: &str) -> Result<Option<Vec3>> {
    match t.get::<[f32; 3]>(key)? {
        None => Ok(None),
        Some(v) if Vec3::from(v).is_finite() => Ok(Some(Vec3::from(v))),
        Some(v) => Err(t.err_at(key, format!("{key} must be finite, got {v:?}"))),
    }
}

/// `key` as a finite 3-vector; an error when absent.
fn vec3_required(t: &mut Table, key: &str) -> Result<Vec3> {
    vec3(t, key)?.ok_or_else(|| t.err(format!("needs key `{key}`")))
}

/// Converts every shape into `d`, given the named materials.
pub(super) fn shapes(
    ctx: &Ctx,
    entries: &[Spanned<RawTable>],
    materials: &BTreeMap<String, usize>,
    d: &mut Description,
    atlases: &super::toml_surface::Atlases,
) -> Result<()> {
    // Index of the default material, added on demand for shapes that name none.
    let mut default_material = None;
    for (i, raw) in entries.iter().enumerate() {
        let mut t = Table::new(ctx, format!("[[shapes]] #{}", i + 1), raw);
        let kind: String = t.require("type")?;
        let xf = match t.get::<TransformSpec>("transform")? {
            None => Mat4::IDENTITY,
            Some(spec) => spec.to_mat4().map_err(|e| t.err_at("transform", e))?,
        };
        let emission = vec3(&mut t, "emission")?;
        // A name for surface textures to refer to (`named_shapes` checked it).
        let name: Option<String> = t.get("name")?;
        // The named material, if any; quads and spheres without one share a default grey.
        let named =
            match t.get::<String>("material")? {
                Some(n) => Some(*materials.get(&n).ok_or_else(|| {
                    t.err_at("material", format!("material `{n}` is not defined"))
                })?),
                None => None,
            };
        let mut material_or_default = |d: &mut Description| {
            named.unwrap_or_else(|| {
                *default_material.get_or_insert_with(|| {
                    d.materials.push(Material::default());
                    d.materials.len() - 1
                })
            })
        };
        match kind.as_str() {
            "quad" => {
                let material = material_or_default(d);
                let mut mesh = unit_quad(material, emission, t.name.clone());
                transform_mesh(&mut mesh, &xf);
                d.meshes.push(mesh);
            }
            "sphere" => {
                let material = material_or_default(d);
                let radius: f32 = t.or("radius", 1.0)?;
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(t.err_at("radius", "radius must be positive"));
                }
                let center = vec3(&mut t, "center")?.unwrap_or(Vec3::ZERO);
                let (scale, _, _) = xf.to_scale_rotation_translation();
                if (scale.x - scale.y).abs() > 1e-4 * scale.x.abs()
                    || (scale.x - scale.z).abs() > 1e-4 * scale.x.abs()
                {
                    return Err(t.err_at("transform", "a sphere's transform must scale uniformly"));
                }
                d.spheres.push(Sphere {
                    center: xf.transform_point3(center),
                    radius: radius * scale.x.abs(),
                    material,
                    emission,
                    world_to_object: Mat4::from_translation(-center) * xf.inverse(),
                });
            }
            "obj" | "gltf" => {
                let path: String = t.require("path")?;
                let path = t.resolve(&path);
                let before = d.meshes.len();
                if kind == "obj" {
                    super::obj::load_into(&path, d, named)?;
                } else {
                    super::gltf::load_into(&path, d, named, super::gltf::Cameras::Ignore)?;
                }
                if let Some((_, atlas)) = name.as_ref().and_then(|n| atlases.get(n)) {
                    super::surface_texture::replace_with_atlas(&mut d.meshes, before, atlas);
                }
                for m in &mut d.meshes[before..] {
                    transform_mesh(m, &xf);
                    if emission.is_some() {
                        m.emission = emission;
                    }
                }
            }
            other => {
                return Err(t.err_at(
                    "type",
                    format!("unknown shape type `{other}`, expected obj, gltf, quad or sphere"),
                ))
            }
        }
        t.finish(&kind)?;
    }
    Ok(())
}

/// Converts every light into `d`.
pub(super) fn lights(ctx: &Ctx, entries: &[Spanned<RawTable>], d: &mut Description) -> Result<()> {
    for (i, raw) in entries.iter().enumerate() {
        let mut t = Table::new(ctx, format!("[[lights]] #{}", i + 1), raw);
        let kind: String = t.require("type")?;
        let light = match kind.as_str() {
            "point" => Light::Point(PointLight {
                position: vec3_required(&mut t, "position")?,
                intensity: vec3(&mut t, "intensity")?.unwrap_or(Vec3::ONE),
            }),
            "directional" => {
                let dir = vec3_required(&mut t, "direction")?;
                if dir.length_squared() == 0.0 {
                    return Err(t.err_at("direction", "direction must be non-zero"));
                }
                Light::Directional(DirectionalLight {
                    direction: dir.normalize(),
                    irradiance: vec3(&mut t, "irradiance")?.unwrap_or(Vec3::ONE),
                })
            }
            "constant" => Light::Constant(ConstantLight {
                radiance: vec3(&mut t, "radiance")?.unwrap_or(Vec3::ONE),
            }),
            "envmap" => {
                let path: String = t.require("path")?;
                let image = Image::load(&t.resolve(&path), None)?;
                let scale: f32 = t.or("scale", 1.0)?;
                if !(scale >= 0.0 && scale.is_finite()) {
                    return Err(t.err_at("scale", "scale must be non-negative"));
                }
                Light::EnvMap(EnvMapLight::new(image, scale))
            }
            other => {
                return Err(t.err_at(
                    "type",
                    format!(
                    "unknown light type `{other}`, expected point, directional, constant or envmap"
                ),
                ))
            }
        };
        t.finish(&kind)?;
        d.lights.push(light);
    }
    Ok(())
}
