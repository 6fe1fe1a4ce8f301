//! The `[textures.NAME]` tables of a TOML scene: image files, level markers, and the textures
//! weft-synth makes (`synth`, `procedural`, solid `procedural`, `volume`). Each type reads its
//! own keys where it uses them (a synthesis method reads its keys itself, through weft-synth's
//! registry); whatever no part read is an error at its line and column.

use super::description::Description;
use super::params::{RawTable, Table};
use super::synth_texture::{self, fnv1a, SolidTexture, SynthSpec};
use super::toml::{Ctx, MAX_SIDE};
use super::volume_texture::{self, VolumeSource};
use super::Spectrum;
use crate::error::Result;
use crate::texture::{ColorSpace, FilterKind, Image, ImageTexture, Wrap, WrapMode};
use std::collections::BTreeMap;
use toml::Spanned;
use weft_synth::procedural::{Kind, Procedural};

/// Default side of a synthesized or procedural image texture, in pixels.
const RESOLUTION: u32 = 512;
/// Default side of a `levels` texture.
const LEVELS_SIZE: u32 = 1024;
/// Default voxels per side of a synthesized `volume`.
const VOLUME_SIDE: u32 = 64;
/// Default cap on footprint eccentricity for anisotropic filters.
const MAX_ANISOTROPY: f32 = 16.0;
/// Default `lod_bias`: mip-based filters read the level their footprint calls for.
const LOD_BIAS: f32 = 0.0;
/// Largest |`lod_bias`| accepted (a pyramid of a 16384² image has 15 levels).
const MAX_LOD_BIAS: f32 = 16.0;
/// Default `ewa_alpha` (Heckbert's and pbrt-v4's α = 2).
const EWA_ALPHA: f32 = crate::texture::ewa::DEFAULT_ALPHA;

/// `wrap`: one mode for both axes, or `[u, v]`.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum WrapT {
    Both(WrapMode),
    PerAxis([WrapMode; 2]),
}

/// How an image texture is looked up: `wrap`, `filter`, `max_anisotropy`, `lod_bias`,
/// `ewa_alpha`.
pub(super) struct Sampling {
    wrap: Wrap,
    filter: FilterKind,
    max_anisotropy: f32,
    lod_bias: f32,
    ewa_alpha: f32,
}

impl Sampling {
    /// `image` as a texture looked up this way.
    pub(super) fn texture(&self, image: Image) -> ImageTexture {
        let mut tex = ImageTexture::new(image, self.wrap, self.filter, self.max_anisotropy);
        self.tune(&mut tex);
        tex
    }

    fn tune(&self, tex: &mut ImageTexture) {
        tex.lod_bias = self.lod_bias;
        tex.ewa_alpha = self.ewa_alpha;
    }
}

/// Reads the lookup keys of an image texture.
fn sampling(t: &mut Table) -> Result<Sampling> {
    sampling_or(t, Wrap::default())
}

/// Reads the lookup keys of an image texture whose `wrap` defaults to `default`.
pub(super) fn sampling_or(t: &mut Table, default: Wrap) -> Result<Sampling> {
    let wrap = match t.get::<WrapT>("wrap")? {
        None => default,
        Some(WrapT::Both(m)) => Wrap::both(m),
        Some(WrapT::PerAxis([u, v])) => Wrap { u, v },
    };
    let filter = t.or("filter", FilterKind::default())?;
    let (max_anisotropy, lod_bias, ewa_alpha) = lookup_tuning(t)?;
    Ok(Sampling {
        wrap,
        filter,
        max_anisotropy,
        lod_bias,
        ewa_alpha,
    })
}

/// `max_anisotropy` (≥ 1), `lod_bias` (|bias| ≤ 16 levels) and `ewa_alpha` (in (0, 64]).
pub(super) fn lookup_tuning(t: &mut Table) -> Result<(f32, f32, f32)> {
    let max_anisotropy = t.or("max_anisotropy", MAX_ANISOTROPY)?;
    if !(max_anisotropy >= 1.0 && max_anisotropy.is_finite()) {
        return Err(t.err_at("max_anisotropy", "max_anisotropy must be ≥ 1"));
    }
    let lod_bias: f32 = t.or("lod_bias", LOD_BIAS)?;
    if lod_bias.abs() > MAX_LOD_BIAS {
        return Err(t.err_at(
            "lod_bias",
            format!("lod_bias must be within ±{MAX_LOD_BIAS} levels"),
        ));
    }
    let ewa_alpha: f32 = t.or("ewa_alpha", EWA_ALPHA)?;
    if !(ewa_alpha > 0.0 && ewa_alpha <= 64.0) {
        return Err(t.err_at("ewa_alpha", "ewa_alpha must be in (0, 64]"));
    }
    Ok((max_anisotropy, lod_bias, ewa_alpha))
}

/// `resolution = [width, height]` of a synthesized or procedural image.
fn resolution(t: &mut Table) -> Result<(usize, usize)> {
    let r: Vec<u32> = t.or("resolution", vec![RESOLUTION, RESOLUTION])?;
    let &[w, h] = &r[..] else {
        return Err(t.err_at("resolution", "resolution is [width, height]"));
    };
    if !(1..=MAX_SIDE).contains(&w) || !(1..=MAX_SIDE).contains(&h) {
        return Err(t.err_at(
            "resolution",
            format!("resolution sides must be in 1..={MAX_SIDE}"),
        ));
    }
    let bytes = ImageTexture::memory_estimate(w as usize, h as usize, FilterKind::Ripmap);
    weft_synth::memory::check(&format!("a {w}×{h} texture"), bytes)
        .map_err(|m| t.err_at("resolution", m))?;
    Ok((w as usize, h as usize))
}

/// `scale` of a solid texture: object units to texture periods.
fn solid_scale(t: &mut Table) -> Result<f32> {
    let scale: f32 = t.or("scale", 1.0)?;
    let max = weft_synth::procedural::MAX_FREQUENCY as f32;
    if !(scale > 0.0 && scale <= max) {
        return Err(t.err_at(
            "scale",
            format!("scale must be positive and at most {max:e} periods per unit (got {scale})"),
        ));
    }
    Ok(scale)
}

pub(super) use super::toml_surface::{Atlases, NamedShapes};

/// What a texture table becomes.
enum Made {
    Image(ImageTexture),
    Solid(SolidTexture),
}

/// Converts every texture table into `d`; returns each name's reflectance source.
pub(super) fn textures(
    ctx: &Ctx,
    tables: &BTreeMap<String, Spanned<RawTable>>,
    d: &mut Description,
    shapes: &NamedShapes,
    atlases: &mut Atlases,
) -> Result<BTreeMap<String, Spectrum>> {
    let mut index = BTreeMap::new();
    for (name, raw) in tables {
        let mut t = Table::new(ctx, format!("[textures.{name}]"), raw);
        let kind: String = t.or("type", "image".to_string())?;
        let (made, described) = match kind.as_str() {
            "image" => (image(&mut t)?, kind.clone()),
            "synth" => synth(&mut t, shapes, atlases)?,
            "procedural" => (procedural(&mut t)?, kind.clone()),
            "volume" => volume(&mut t)?,
            "levels" => (levels(&mut t)?, kind.clone()),
            k => {
                return Err(t.err_at(
                    "type",
                    format!("unknown texture type `{k}`, expected image, levels, synth, procedural or volume"),
                ))
            }
        };
        t.finish(&described)?;
        let s = match made {
            Made::Image(tex) => {
                d.textures.push(tex);
                Spectrum::Texture(d.textures.len() - 1)
            }
            Made::Solid(s) => {
                d.solids.push(s);
                Spectrum::Solid(d.solids.len() - 1)
            }
        };
        index.insert(name.clone(), s);
    }
    Ok(index)
}

/// `type = "image"`: a file; `levels = "file"` uses a tiled EXR's own mip or rip levels,
/// `"build"` (the default) builds weft's.
fn image(t: &mut Table) -> Result<Made> {
    let path: String = t.require("path")?;
    let space: Option<ColorSpace> = t.get("color_space")?;
    let file = t.resolve(&path);
    let image = Image::load(&file, space)?;
    let levels: String = t.or("levels", "build".to_string())?;
    let mut tex = sampling(t)?.texture(image);
    match levels.as_str() {
        "build" => {}
        "file" => {
            let found = super::contain::read_file_levels(&file)
                .map_err(|e| t.err_at("levels", e.to_string()))?;
            tex.use_file_levels(found, tex.filter)
                .map_err(|e| t.err_at("levels", format!("{}: {e}", file.display())))?;
        }
        other => {
            return Err(t.err_at(
                "levels",
                format!("unknown levels `{other}`, expected file or build"),
            ))
        }
    }
    Ok(Made::Image(tex))
}

/// `type = "synth"`: an exemplar-based method from weft-synth's registry, cached; with
/// `surface`, synthesized on a named shape's surface ([`super::toml_surface`]).
fn synth(t: &mut Table, shapes: &NamedShapes, atlases: &mut Atlases) -> Result<(Made, String)> {
    if t.has("surface") {
        let (tex, described) = super::toml_surface::surface_synth(t, shapes, atlases)?;
        return Ok((Made::Image(tex), described));
    }
    let method: String = t.or("method", "quilt".to_string())?;
    let exemplar: String = t.require("exemplar")?;
    let resolution = resolution(t)?;
    let seed: u64 = t.or("seed", 0)?;
    let tileable: bool = t.or("tileable", false)?;
    let color_space: Option<ColorSpace> = t.get("color_space")?;
    let built = t.synth(|p| weft_synth::registry::build(&method, p))?;
    // The cache key: every given method value, and the bytes of every file they name.
    let mut params: Vec<String> = t.taken.iter().map(|(k, v)| format!("{k}={v}")).collect();
    for p in &t.paths {
        let bytes = crate::io::read_input(p).unwrap_or_default();
        params.push(format!("{}:{:016x}", p.display(), fnv1a(&[&bytes])));
    }
    let spec = SynthSpec {
        exemplar: t.resolve(&exemplar),
        method: built,
        params: params.join(" "),
        resolution,
        seed,
        tileable,
        color_space,
        cache: synth_texture::cache_dir(&t.resolve("")),
    };
    let image = synth_texture::synthesized(&spec).map_err(|e| t.synth_error(e))?;
    Ok((
        Made::Image(sampling(t)?.texture(image)),
        format!("synth (method {method})"),
    ))
}

/// `type = "procedural"`: a pattern, as an image or (`solid = true`) evaluated in 3D.
fn procedural(t: &mut Table) -> Result<Made> {
    let pattern: String = t.require("pattern")?;
    let kind = Kind::parse(&pattern).map_err(|e| t.synth_error(e))?;
    if t.or("solid", false)? {
        if t.has("resolution") || t.has("tileable") {
            return Err(t.err("a solid texture has no resolution or tiling"));
        }
        if kind == Kind::DiamondSquare {
            return Err(t.err_at("pattern", "diamond-square has no solid (3D) form"));
        }
        let p = t.synth(|p| Procedural::from_params(kind, p))?;
        let scale = solid_scale(t)?;
        return Ok(Made::Solid(SolidTexture::new(p, scale)));
    }
    if t.has("scale") {
        return Err(t.err_at("scale", "scale applies to solid textures only"));
    }
    let p = t.synth(|p| Procedural::from_params(kind, p))?;
    let image = synth_texture::procedural(&p, resolution(t)?).map_err(|e| t.synth_error(e))?;
    Ok(Made::Image(sampling(t)?.texture(image)))
}

/// `type = "volume"`: a solid synthesized from an exemplar (cached), or a `.wvol` file.
fn volume(t: &mut Table) -> Result<(Made, String)> {
    let (source, described) = match (t.has("exemplar"), t.has("path")) {
        (true, false) => {
            let exemplar: String = t.require("exemplar")?;
            let sides = weft_synth::solid::SIDES;
            let r: Vec<u32> = t.or("resolution", vec![VOLUME_SIDE; 3])?;
            let size = match r[..] {
                [x, y, z] if [x, y, z].iter().all(|&v| sides.contains(&(v as usize))) => {
                    [x as usize, y as usize, z as usize]
                }
                _ => {
                    return Err(t.err_at(
                        "resolution",
                        format!(
                            "resolution is [x, y, z], each in {}..={}",
                            sides.start(),
                            sides.end()
                        ),
                    ))
                }
            };
            let source = VolumeSource::Exemplar {
                path: t.resolve(&exemplar),
                size,
                seed: t.or("seed", 0)?,
                solid: t.synth(weft_synth::solid::Solid::from_params)?,
            };
            (source, "volume")
        }
        (false, true) => {
            let path: String = t.require("path")?;
            (VolumeSource::File(t.resolve(&path)), "volume (from a file)")
        }
        _ => {
            return Err(
                t.err("a volume needs `exemplar` (to synthesize) or `path` (a .wvol), not both")
            )
        }
    };
    let space: Option<ColorSpace> = t.get("color_space")?;
    let scale = solid_scale(t)?;
    let cache = synth_texture::cache_dir(&t.resolve(""));
    let v = volume_texture::volume(&source, space, &cache).map_err(|e| t.synth_error(e))?;
    Ok((
        Made::Solid(SolidTexture::volume(v, scale)),
        described.to_string(),
    ))
}

/// `type = "levels"`: a texture whose mip levels are flat colours, to see level selection.
fn levels(t: &mut Table) -> Result<Made> {
    let size: u32 = t.or("size", LEVELS_SIZE)?;
    if !(1..=MAX_SIDE).contains(&size) {
        return Err(t.err_at("size", format!("size must be in 1..={MAX_SIDE}")));
    }
    let filter = t.or("filter", FilterKind::default())?;
    // Level markers build both pyramids.
    let bytes = ImageTexture::memory_estimate(size as usize, size as usize, FilterKind::Ripmap);
    weft_synth::memory::check(&format!("a {size}×{size} level-marker texture"), bytes)
        .map_err(|m| t.err_at("size", m))?;
    let (aniso, lod_bias, ewa_alpha) = lookup_tuning(t)?;
    let mut tex = ImageTexture::level_markers(size as usize, filter, aniso);
    tex.lod_bias = lod_bias;
    tex.ewa_alpha = ewa_alpha;
    Ok(Made::Image(tex))
}
