//! The `[textures.NAME]` tables of a TOML scene: image files, level markers, and the textures
//! weft-synth makes (`synth`, `procedural`, and solid `procedural`), each turned into an image
//! texture or a solid texture, with the same key checks and line:column errors as the rest.

use super::description::Description;
use super::toml::{only, require, Ctx, MAX_SIDE};
use super::toml_schema::{TextureT, WrapT};
use super::Spectrum;
use crate::error::{Error, Result};
use crate::texture::{Image, ImageTexture, Wrap};
use std::collections::BTreeMap;
use toml::Spanned;

/// Converts every texture table into `d`; returns each name's reflectance source.
pub(super) fn textures(
    ctx: &Ctx,
    tables: &BTreeMap<String, Spanned<TextureT>>,
    d: &mut Description,
) -> Result<BTreeMap<String, Spectrum>> {
    let mut texture_index = BTreeMap::new();
    for (name, t) in tables {
        let tt = t.get_ref();
        let table = format!("[textures.{name}]");
        let max_anisotropy = tt.max_anisotropy.unwrap_or(16.0);
        if !(max_anisotropy >= 1.0 && max_anisotropy.is_finite()) {
            return Err(ctx.at(t, format!("{table}: max_anisotropy must be ≥ 1")));
        }
        let filter = tt.filter.unwrap_or_default();
        let set = [
            ("path", tt.path.is_some()),
            ("size", tt.size.is_some()),
            ("color_space", tt.color_space.is_some()),
            ("method", tt.method.is_some()),
            ("exemplar", tt.exemplar.is_some()),
            ("pattern", tt.pattern.is_some()),
            ("resolution", tt.resolution.is_some()),
            ("seed", tt.seed.is_some()),
            ("tileable", tt.tileable.is_some()),
            ("patch", tt.patch.is_some()),
            ("overlap", tt.overlap.is_some()),
            ("tolerance", tt.tolerance.is_some()),
            ("tile", tt.tile.is_some()),
            ("sharpness", tt.sharpness.is_some()),
            ("placement", tt.placement.is_some()),
            ("k", tt.k.is_some()),
            ("refine", tt.refine.is_some()),
            ("target", tt.target.is_some()),
            ("alpha", tt.alpha.is_some()),
            ("iterations", tt.iterations.is_some()),
            ("levels", tt.levels.is_some()),
            ("order", tt.order.is_some()),
            ("window", tt.window.is_some()),
            ("coherence", tt.coherence.is_some()),
            ("solid", tt.solid.is_some()),
            ("scale", tt.scale.is_some()),
            ("frequency", tt.frequency.is_some()),
            ("octaves", tt.octaves.is_some()),
            ("persistence", tt.persistence.is_some()),
            ("lacunarity", tt.lacunarity.is_some()),
        ];
        let wrap = match tt.wrap {
            None => Wrap::default(),
            Some(WrapT::Both(m)) => Wrap::both(m),
            Some(WrapT::PerAxis([u, v])) => Wrap { u, v },
        };
        let resolution = || -> Result<(usize, usize)> {
            let [w, h] = match tt.resolution.as_deref() {
                None => [512, 512],
                Some(&[w, h]) => [w, h],
                Some(_) => return Err(ctx.at(t, format!("{table}: resolution is [width, height]"))),
            };
            if !(1..=MAX_SIDE).contains(&w) || !(1..=MAX_SIDE).contains(&h) {
                return Err(ctx.at(
                    t,
                    format!("{table}: resolution sides must be in 1..={MAX_SIDE}"),
                ));
            }
            Ok((w as usize, h as usize))
        };
        // Errors from weft-synth name the table; give them this file's line and column too.
        let here = |e: Error| match e {
            Error::Usage(m) => ctx.at(t, m),
            e => e,
        };
        let texture = match tt.kind.as_deref().unwrap_or("image") {
            "image" => {
                only(ctx, t, &table, "image", &set, &["path", "color_space"])?;
                let path = require(ctx, t, &table, "path", tt.path.as_deref())?;
                let image = Image::load(&ctx.resolve(path), tt.color_space)?;
                ImageTexture::new(image, wrap, filter, max_anisotropy)
            }
            "synth" => {
                let name = tt.method.as_deref().unwrap_or("quilt");
                let common = [
                    "method",
                    "exemplar",
                    "resolution",
                    "seed",
                    "tileable",
                    "color_space",
                ];
                let own = super::synth_texture::method_keys(name).ok_or_else(|| {
                    ctx.at(
                        t,
                        format!(
                            "{table}: unknown synthesis method `{name}`, expected quilt, \
                             graphcut, transfer, tile-blend, optimize or pixel"
                        ),
                    )
                })?;
                let keys: Vec<&str> = common.iter().chain(own).copied().collect();
                only(
                    ctx,
                    t,
                    &table,
                    &format!("synth (method {name})"),
                    &set,
                    &keys,
                )?;
                let exemplar = require(ctx, t, &table, "exemplar", tt.exemplar.as_deref())?;
                let mk = super::synth_texture::MethodKeys {
                    patch: tt.patch.map(|v| v as usize),
                    overlap: tt.overlap.map(|v| v as usize),
                    tolerance: tt.tolerance,
                    tile: tt.tile.map(|v| v as usize),
                    sharpness: tt.sharpness,
                    placement: tt.placement.clone(),
                    k: tt.k,
                    refine: tt.refine.map(|v| v as usize),
                    target: tt.target.as_deref().map(|p| ctx.resolve(p)),
                    alpha: tt.alpha,
                    iterations: tt.iterations.map(|v| v as usize),
                    levels: tt.levels.map(|v| v as usize),
                    order: tt.order.clone(),
                    window: tt.window.map(|v| v as usize),
                    coherence: tt.coherence,
                };
                let (method, params) =
                    super::synth_texture::method(name, &mk, &table).map_err(here)?;
                let spec = super::synth_texture::SynthSpec {
                    exemplar: ctx.resolve(exemplar),
                    method,
                    params,
                    resolution: resolution()?,
                    seed: tt.seed.unwrap_or(0),
                    tileable: tt.tileable.unwrap_or(false),
                    color_space: tt.color_space,
                    cache: super::synth_texture::cache_dir(&ctx.dir),
                };
                let image = super::synth_texture::synthesized(&spec, &table).map_err(here)?;
                ImageTexture::new(image, wrap, filter, max_anisotropy)
            }
            "procedural" => {
                let keys = [
                    "pattern",
                    "resolution",
                    "seed",
                    "tileable",
                    "frequency",
                    "octaves",
                    "persistence",
                    "lacunarity",
                    "solid",
                    "scale",
                ];
                only(ctx, t, &table, "procedural", &set, &keys)?;
                let pattern = require(ctx, t, &table, "pattern", tt.pattern.as_deref())?;
                let kind = super::synth_texture::pattern(pattern, &table).map_err(here)?;
                let mut p = weft_synth::procedural::Procedural::new(kind, tt.seed.unwrap_or(0));
                p.tileable = tt.tileable.unwrap_or(false);
                p.frequency = tt.frequency.unwrap_or(p.frequency);
                p.octaves = tt.octaves.unwrap_or(p.octaves);
                p.persistence = tt.persistence.unwrap_or(p.persistence);
                p.lacunarity = tt.lacunarity.unwrap_or(p.lacunarity);
                if tt.solid == Some(true) {
                    if tt.resolution.is_some() || tt.tileable.is_some() {
                        return Err(ctx.at(
                            t,
                            format!("{table}: a solid texture has no resolution or tiling"),
                        ));
                    }
                    if kind == weft_synth::procedural::Kind::DiamondSquare {
                        return Err(
                            ctx.at(t, format!("{table}: diamond-square has no solid (3D) form"))
                        );
                    }
                    p.check().map_err(|e| ctx.at(t, format!("{table}: {e}")))?;
                    let scale = tt.scale.unwrap_or(1.0);
                    if !(scale > 0.0 && scale.is_finite()) {
                        return Err(ctx.at(t, format!("{table}: scale must be positive")));
                    }
                    texture_index.insert(name.clone(), Spectrum::Solid(d.solids.len()));
                    d.solids
                        .push(super::synth_texture::SolidTexture::new(p, scale));
                    continue;
                }
                if tt.scale.is_some() {
                    return Err(ctx.at(t, format!("{table}: scale applies to solid textures only")));
                }
                let image =
                    super::synth_texture::procedural(&p, resolution()?, &table).map_err(here)?;
                ImageTexture::new(image, wrap, filter, max_anisotropy)
            }
            "volume" => {
                let keys = [
                    "exemplar",
                    "path",
                    "resolution",
                    "seed",
                    "iterations",
                    "levels",
                    "scale",
                    "color_space",
                ];
                only(ctx, t, &table, "volume", &set, &keys)?;
                let scale = tt.scale.unwrap_or(1.0);
                if !(scale > 0.0 && scale.is_finite()) {
                    return Err(ctx.at(t, format!("{table}: scale must be positive")));
                }
                use super::volume_texture::VolumeSource;
                let source = match (tt.exemplar.as_deref(), tt.path.as_deref()) {
                    (Some(e), None) => {
                        let sides = weft_synth::solid::SIDES;
                        let size = match tt.resolution.as_deref() {
                            None => [64, 64, 64],
                            Some(&[x, y, z])
                                if [x, y, z].iter().all(|&v| sides.contains(&(v as usize))) =>
                            {
                                [x as usize, y as usize, z as usize]
                            }
                            Some(_) => {
                                return Err(ctx.at(
                                    t,
                                    format!(
                                        "{table}: resolution is [x, y, z], each in {}..={}",
                                        sides.start(),
                                        sides.end()
                                    ),
                                ))
                            }
                        };
                        let d = weft_synth::solid::Solid::default();
                        VolumeSource::Exemplar {
                            path: ctx.resolve(e),
                            size,
                            seed: tt.seed.unwrap_or(0),
                            solid: weft_synth::solid::Solid {
                                iterations: tt.iterations.map_or(d.iterations, |v| v as usize),
                                levels: tt.levels.map_or(d.levels, |v| v as usize),
                            },
                        }
                    }
                    (None, Some(p)) => {
                        let keys = ["path", "scale", "color_space"];
                        only(ctx, t, &table, "volume (from a file)", &set, &keys)?;
                        VolumeSource::File(ctx.resolve(p))
                    }
                    _ => {
                        return Err(ctx.at(
                            t,
                            format!("{table}: a volume needs `exemplar` (to synthesize) or `path` (a .wvol), not both"),
                        ))
                    }
                };
                let cache = super::synth_texture::cache_dir(&ctx.dir);
                let v = super::volume_texture::volume(&source, tt.color_space, &cache, &table)
                    .map_err(here)?;
                texture_index.insert(name.clone(), Spectrum::Solid(d.solids.len()));
                d.solids
                    .push(super::synth_texture::SolidTexture::volume(v, scale));
                continue;
            }
            "levels" => {
                only(ctx, t, &table, "levels", &set, &["size"])?;
                let size = tt.size.unwrap_or(1024);
                if !(1..=MAX_SIDE).contains(&size) {
                    return Err(ctx.at(t, format!("{table}: size must be in 1..={MAX_SIDE}")));
                }
                ImageTexture::level_markers(size as usize, filter, max_anisotropy)
            }
            k => {
                return Err(ctx.at(
                    t,
                    format!("{table}: unknown texture type `{k}`, expected image, levels, synth, procedural or volume"),
                ));
            }
        };
        texture_index.insert(name.clone(), Spectrum::Texture(d.textures.len()));
        d.textures.push(texture);
    }
    Ok(texture_index)
}
