//! weft's TOML scene format (documented in `scenes/README.md`). Unknown keys are errors that
//! name the key, its table, and the line and column.

use super::description::{CameraSpec, Description};
use super::toml_schema::*;
use super::transform::transform_mesh;
use super::{IntegratorKind, Material, PixelFilter, Sphere};
use crate::camera::FovAxis;
use crate::error::{Error, Result};
use crate::light::{ConstantLight, DirectionalLight, EnvMapLight, Light, PointLight};
use crate::shape::unit_quad;
use crate::texture::Image;
use glam::{Mat4, Vec3};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 16384;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;

/// Context for errors: the file, its text, and where relative paths start.
pub(crate) struct Ctx<'a> {
    pub(super) file: &'a Path,
    pub(super) src: &'a str,
    pub(super) dir: PathBuf,
}

impl Ctx<'_> {
    pub(super) fn at<T>(&self, s: &Spanned<T>, msg: impl Into<String>) -> Error {
        Error::at_offset(self.file, self.src, s.span().start, msg)
    }
    pub(super) fn resolve(&self, p: &str) -> PathBuf {
        self.dir.join(p)
    }
}

/// Rejects keys that are set but do not apply to this `type`.
pub(super) fn only(
    ctx: &Ctx,
    span: &Spanned<impl Sized>,
    table: &str,
    kind: &str,
    set: &[(&str, bool)],
    allowed: &[&str],
) -> Result<()> {
    for (key, present) in set {
        if *present && !allowed.contains(key) {
            return Err(ctx.at(
                span,
                format!("key `{key}` does not apply to {table} of type `{kind}`"),
            ));
        }
    }
    Ok(())
}

fn vec3_finite(ctx: &Ctx, span: &Spanned<impl Sized>, what: &str, v: [f32; 3]) -> Result<Vec3> {
    let v = Vec3::from(v);
    if !v.is_finite() {
        return Err(ctx.at(span, format!("{what} must be finite, got {v}")));
    }
    Ok(v)
}

pub(super) fn require<T: Copy>(
    ctx: &Ctx,
    span: &Spanned<impl Sized>,
    table: &str,
    key: &str,
    v: Option<T>,
) -> Result<T> {
    v.ok_or_else(|| ctx.at(span, format!("{table} needs key `{key}`")))
}

/// Parses the text of a scene file and converts it into a [`Description`].
pub fn parse(file: &Path, src: &str) -> Result<Description> {
    let de = toml::Deserializer::parse(src).map_err(|e| toml_error(file, src, e))?;
    let parsed: FileT = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().to_string();
        let table = table_of(&path);
        let msg = if table.is_empty() {
            msg
        } else {
            format!("{msg} (in {table})")
        };
        match inner.span() {
            Some(span) => Error::at_offset(file, src, span.start, msg),
            None => Error::file(file, msg),
        }
    })?;
    let dir = file.parent().map(Path::to_owned).unwrap_or_default();
    let ctx = Ctx { file, src, dir };
    convert(&ctx, parsed)
}

/// Loads and parses a scene file.
pub fn load(path: &Path) -> Result<Description> {
    let src = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("cannot read scene: {e}")))?;
    parse(path, &src)
}

fn toml_error(file: &Path, src: &str, e: toml::de::Error) -> Error {
    match e.span() {
        Some(span) => Error::at_offset(file, src, span.start, e.message()),
        None => Error::file(file, e.message()),
    }
}

/// The table a serde path points into: `shapes[1].foo` → `[[shapes]] #2`, `film.x` → `[film]`.
fn table_of(path: &str) -> String {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.len() <= 1 {
        return if path.is_empty() || path == "." {
            String::new()
        } else {
            "the top level".into()
        };
    }
    let head = parts[..parts.len() - 1].join(".");
    if let Some((name, idx)) = head.split_once('[') {
        let idx: usize = idx
            .trim_end_matches(']')
            .split(']')
            .next()
            .unwrap_or("0")
            .parse()
            .unwrap_or(0);
        return format!("[[{name}]] #{}", idx + 1);
    }
    format!("[{head}]")
}

fn convert(ctx: &Ctx, f: FileT) -> Result<Description> {
    let mut d = Description::new(ctx.file.to_owned());
    if let Some(film) = &f.film {
        let side = |s: &Option<Spanned<i64>>, key: &str, default: u32| -> Result<u32> {
            match s {
                None => Ok(default),
                Some(v) if *v.get_ref() >= 1 && *v.get_ref() <= MAX_SIDE as i64 => {
                    Ok(*v.get_ref() as u32)
                }
                Some(v) => Err(ctx.at(
                    v,
                    format!("film {key} must be in 1..={MAX_SIDE}, got {}", v.get_ref()),
                )),
            }
        };
        d.film.width = side(&film.width, "width", d.film.width)?;
        d.film.height = side(&film.height, "height", d.film.height)?;
        if let Some(spp) = &film.spp {
            let v = *spp.get_ref();
            if !(1..=MAX_SPP as i64).contains(&v) {
                return Err(ctx.at(spp, format!("film spp must be in 1..={MAX_SPP}, got {v}")));
            }
            d.film.spp = v as u32;
        }
        if let Some(pf) = &film.pixel_filter {
            d.film.pixel_filter = match pf.get_ref().as_str() {
                "box" => PixelFilter::Box,
                "gaussian" => PixelFilter::Gaussian,
                other => {
                    return Err(ctx.at(
                        pf,
                        format!("unknown pixel_filter `{other}`, expected box or gaussian"),
                    ))
                }
            };
        }
        if let Some(seed) = film.seed {
            d.film.seed = seed;
        }
    }
    if let Some(c) = &f.camera {
        if let Some(k) = &c.kind {
            if k.get_ref() != "perspective" {
                return Err(ctx.at(
                    k,
                    format!(
                        "unknown camera type `{}`, expected perspective",
                        k.get_ref()
                    ),
                ));
            }
        }
        let fov = match &c.fov {
            None => 60.0,
            Some(v) if *v.get_ref() > 0.0 && *v.get_ref() < 180.0 => *v.get_ref(),
            Some(v) => {
                return Err(ctx.at(
                    v,
                    format!(
                        "camera fov must be in (0, 180) degrees, got {}",
                        v.get_ref()
                    ),
                ))
            }
        };
        let fov_axis = match &c.fov_axis {
            None => FovAxis::X,
            Some(a) => match a.get_ref().as_str() {
                "x" => FovAxis::X,
                "y" => FovAxis::Y,
                other => {
                    return Err(ctx.at(a, format!("unknown fov_axis `{other}`, expected x or y")))
                }
            },
        };
        let (eye, target, up) = (
            Vec3::from(c.eye),
            Vec3::from(c.target),
            Vec3::from(c.up.unwrap_or([0.0, 1.0, 0.0])),
        );
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return Err(Error::file(
                ctx.file,
                "[camera] eye, target and up must be finite",
            ));
        }
        d.camera = Some(CameraSpec {
            eye,
            target,
            up,
            fov,
            fov_axis,
        });
    }
    if let Some(i) = &f.integrator {
        if let Some(k) = &i.kind {
            d.integrator.kind = match k.get_ref().as_str() {
                "albedo" => IntegratorKind::Albedo,
                "direct" => IntegratorKind::Direct,
                "path" => IntegratorKind::Path,
                other => {
                    return Err(ctx.at(
                        k,
                        format!(
                            "unknown integrator type `{other}`, expected albedo, direct or path"
                        ),
                    ))
                }
            };
        }
        if let Some(m) = &i.max_depth {
            let v = *m.get_ref();
            if v == 0 || !(-1..=1 << 16).contains(&v) {
                return Err(ctx.at(
                    m,
                    format!("max_depth must be -1 (unlimited) or in 1..=65536, got {v}"),
                ));
            }
            d.integrator.max_depth = v as i32;
        }
    }

    let texture_index = super::toml_texture::textures(ctx, &f.textures, &mut d)?;

    let (materials, material_index) =
        super::toml_material::materials(ctx, &f.materials, &texture_index, &d.textures)?;
    d.materials.extend(materials);
    // Index of the default material, added on demand for shapes that name none.
    let mut default_material = None;

    for (i, s) in f.shapes.iter().enumerate() {
        let st = s.get_ref();
        let table = format!("[[shapes]] #{}", i + 1);
        let set = [
            ("path", st.path.is_some()),
            ("center", st.center.is_some()),
            ("radius", st.radius.is_some()),
        ];
        let xf = match &st.transform {
            None => Mat4::IDENTITY,
            Some(t) => t
                .to_mat4()
                .map_err(|e| ctx.at(s, format!("{table}: {e}")))?,
        };
        let emission = st
            .emission
            .map(|e| vec3_finite(ctx, s, "emission", e))
            .transpose()?;
        // The named material, if any; quads and spheres without one share a default grey.
        let named = match &st.material {
            Some(n) => match material_index.get(n) {
                Some(&m) => Some(m),
                None => return Err(ctx.at(s, format!("{table}: material `{n}` is not defined"))),
            },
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
        match st.kind.as_str() {
            "quad" => {
                only(ctx, s, &table, "quad", &set, &[])?;
                let material = material_or_default(&mut d);
                let mut mesh = unit_quad(material, emission, table.clone());
                transform_mesh(&mut mesh, &xf);
                d.meshes.push(mesh);
            }
            "sphere" => {
                only(ctx, s, &table, "sphere", &set, &["center", "radius"])?;
                let material = material_or_default(&mut d);
                let radius = st.radius.unwrap_or(1.0);
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(ctx.at(s, format!("{table}: radius must be positive")));
                }
                let center = vec3_finite(ctx, s, "center", st.center.unwrap_or([0.0; 3]))?;
                let (scale, _, _) = xf.to_scale_rotation_translation();
                if (scale.x - scale.y).abs() > 1e-4 * scale.x.abs()
                    || (scale.x - scale.z).abs() > 1e-4 * scale.x.abs()
                {
                    return Err(ctx.at(
                        s,
                        format!("{table}: a sphere's transform must scale uniformly"),
                    ));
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
                only(ctx, s, &table, &st.kind, &set, &["path"])?;
                let path = ctx.resolve(require(ctx, s, &table, "path", st.path.as_deref())?);
                let material = named;
                let before = d.meshes.len();
                if st.kind == "obj" {
                    super::obj::load_into(&path, &mut d, material)?;
                } else {
                    super::gltf::load_into(&path, &mut d, material, false)?;
                }
                for m in &mut d.meshes[before..] {
                    transform_mesh(m, &xf);
                    if emission.is_some() {
                        m.emission = emission;
                    }
                }
            }
            other => {
                return Err(ctx.at(
                    s,
                    format!(
                        "{table}: unknown shape type `{other}`, expected obj, gltf, quad or sphere"
                    ),
                ))
            }
        }
    }

    for (i, l) in f.lights.iter().enumerate() {
        let lt = l.get_ref();
        let table = format!("[[lights]] #{}", i + 1);
        let set = [
            ("position", lt.position.is_some()),
            ("intensity", lt.intensity.is_some()),
            ("direction", lt.direction.is_some()),
            ("irradiance", lt.irradiance.is_some()),
            ("radiance", lt.radiance.is_some()),
            ("path", lt.path.is_some()),
            ("scale", lt.scale.is_some()),
        ];
        let light = match lt.kind.as_str() {
            "point" => {
                only(ctx, l, &table, "point", &set, &["position", "intensity"])?;
                Light::Point(PointLight {
                    position: vec3_finite(ctx, l, "position", require(ctx, l, &table, "position", lt.position)?)?,
                    intensity: vec3_finite(ctx, l, "intensity", lt.intensity.unwrap_or([1.0; 3]))?,
                })
            }
            "directional" => {
                only(ctx, l, &table, "directional", &set, &["direction", "irradiance"])?;
                let dir = vec3_finite(ctx, l, "direction", require(ctx, l, &table, "direction", lt.direction)?)?;
                if dir.length_squared() == 0.0 {
                    return Err(ctx.at(l, format!("{table}: direction must be non-zero")));
                }
                Light::Directional(DirectionalLight {
                    direction: dir.normalize(),
                    irradiance: vec3_finite(ctx, l, "irradiance", lt.irradiance.unwrap_or([1.0; 3]))?,
                })
            }
            "constant" => {
                only(ctx, l, &table, "constant", &set, &["radiance"])?;
                Light::Constant(ConstantLight { radiance: vec3_finite(ctx, l, "radiance", lt.radiance.unwrap_or([1.0; 3]))? })
            }
            "envmap" => {
                only(ctx, l, &table, "envmap", &set, &["path", "scale"])?;
                let path = ctx.resolve(require(ctx, l, &table, "path", lt.path.as_deref())?);
                let image = Image::load(&path, None)?;
                let scale = lt.scale.unwrap_or(1.0);
                if !(scale >= 0.0 && scale.is_finite()) {
                    return Err(ctx.at(l, format!("{table}: scale must be non-negative")));
                }
                Light::EnvMap(EnvMapLight::new(image, scale))
            }
            other => return Err(ctx.at(l, format!("{table}: unknown light type `{other}`, expected point, directional, constant or envmap"))),
        };
        d.lights.push(light);
    }
    Ok(d)
}
