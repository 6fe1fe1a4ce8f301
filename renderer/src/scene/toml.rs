//! weft's TOML scene format (documented in `scenes/README.md`). Unknown keys are errors that
//! name the key, its table, and the line and column.

use super::description::Description;
use super::toml_schema::*;
use super::{IntegratorKind, PixelFilter};
use crate::error::{Error, Result};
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

/// Parses the text of a scene file and converts it into a [`Description`].
pub fn parse(file: &Path, src: &str) -> Result<Description> {
    let parsed = deserialize(file, src)?;
    if let Some(b) = &parsed.btf {
        return Err(Error::at_offset(
            file,
            src,
            b.span().start,
            "a [btf] table makes this a BTF tile file, which `weft btf capture` reads, not a scene",
        ));
    }
    let dir = file.parent().map(Path::to_owned).unwrap_or_default();
    let ctx = Ctx { file, src, dir };
    convert(&ctx, parsed)
}

/// The file's tables, every key checked against the schema.
pub(super) fn deserialize(file: &Path, src: &str) -> Result<FileT> {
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
    Ok(parsed)
}

/// Loads and parses a scene file.
pub fn load(path: &Path) -> Result<Description> {
    let src = crate::io::read_text(path)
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

pub(super) fn convert(ctx: &Ctx, f: FileT) -> Result<Description> {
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
        if let Some(k) = &film.sampler {
            d.film.sampler = k.get_ref().parse().map_err(|m: String| ctx.at(k, m))?;
        }
    }
    if let Some(c) = &f.camera {
        super::toml_camera::camera(ctx, c, &mut d)?;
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

    let shapes = named_shapes(ctx, &f.shapes)?;
    let mut atlases = super::toml_surface::Atlases::new();
    let texture_index =
        super::toml_texture::textures(ctx, &f.textures, &mut d, &shapes, &mut atlases)?;

    let (materials, material_index) =
        super::toml_material::materials(ctx, &f.materials, &texture_index, &d.textures)?;
    d.materials.extend(materials);
    super::toml_shape::shapes(ctx, &f.shapes, &material_index, &mut d, &atlases)?;
    super::toml_shape::lights(ctx, &f.lights, &mut d)?;
    Ok(d)
}

/// The shapes given a `name`, for surface textures to refer to (names are unique).
fn named_shapes(
    ctx: &Ctx,
    shapes: &[Spanned<super::params::RawTable>],
) -> Result<super::toml_surface::NamedShapes> {
    let mut out = super::toml_surface::NamedShapes::new();
    for raw in shapes {
        let Some(name) = raw.get_ref().get("name") else {
            continue;
        };
        let Some(n) = name.get_ref().as_str() else {
            return Err(ctx.at(name, "`name`: a shape's name is a string"));
        };
        let kind = raw
            .get_ref()
            .get("type")
            .and_then(|t| t.get_ref().as_str())
            .unwrap_or("")
            .to_string();
        let file = raw
            .get_ref()
            .get("path")
            .and_then(|p| p.get_ref().as_str())
            .filter(|_| kind == "obj" || kind == "gltf")
            .map(|p| ctx.resolve(p));
        if out.insert(n.to_string(), (kind, file)).is_some() {
            return Err(ctx.at(name, format!("two shapes are named `{n}`")));
        }
    }
    Ok(out)
}
